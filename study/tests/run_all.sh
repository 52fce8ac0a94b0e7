#!/usr/bin/env bash
# study/tests/run_all.sh — the study kit's three tests; exits non-zero if any fails.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
rc=0
for t in "python3 $here/test_stimuli.py" "python3 $here/test_analysis.py" "node $here/browser_test.mjs"; do
  echo "== $t"
  start=$(date +%s)
  $t || rc=1
  echo "   ($(( $(date +%s) - start )) s)"
done
exit $rc
