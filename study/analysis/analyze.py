#!/usr/bin/env python3
"""Analyse the depth-of-field study: python3 study/analysis/analyze.py RESULTS_DIR [-o REPORT_DIR]

Reads every participant's CSV in RESULTS_DIR (what the experiment saved), and writes
REPORT_DIR (default RESULTS_DIR/report): report.html, results.json (every test), figures/*.png
(Figs. 3.7-3.10), tables/*.csv. Prints the tests.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import _python  # noqa: E402

_python.ensure(("numpy", "scipy", "pandas", "matplotlib", "statsmodels", "pingouin"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dofstats  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", help="folder of participants' CSV files")
    ap.add_argument("-o", "--out", help="report folder (default RESULTS/report)")
    ap.add_argument("--alpha", type=float, default=0.05, help="significance level (0.05)")
    ap.add_argument("--rt-correct-only", action="store_true", help="response times of correct answers only")
    ap.add_argument("--rt-max-ms", type=float, help="leave out response times above this (ms)")
    a = ap.parse_args(argv)
    out = a.out or os.path.join(a.results, "report")
    res = dofstats.analyse(a.results, out, a.alpha, a.rt_correct_only, a.rt_max_ms)
    for n in res["notes"]:
        print("note:", n)
    for t in res["tests"]:
        print(f"{t['test']}: {dofstats.format_test(t)}")
    print(f"report: {os.path.join(out, 'report.html')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
