#!/usr/bin/env bash
# bench/wire_encodings.sh [--out DIR] [--force] — every compositor with each wire encoding (P = 4, 8;
# real renders and brick), then TOD-Tree and radix-k with f16, lz4 and zstd (BENCHMARKS.md, "Wire
# encodings"). What it prints goes into output.txt of a new bench/results/<date>_wire-encodings/
# with its manifest.md, or of --out DIR (an existing one only with --force).
set -eu
cd "$(dirname "$0")/.."
folder_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) folder_args+=(--out "$2"); shift 2 ;;
    --force) folder_args+=(--force); shift ;;
    *) echo "bench/wire_encodings.sh: error: unknown option '$1'; the options are --out DIR and --force" >&2; exit 2 ;;
  esac
done
dir=$(/usr/bin/python3 bench/run_folder.py new wire-encodings "${folder_args[@]}" -- bench/wire_encodings.sh "${folder_args[@]}")
/usr/bin/python3 bench/run_folder.py add "$dir" output.txt "what the script printed: composite-bench's table for every case (dense, sparse, auto), then TOD-Tree and radix-k with f16, lz4 and zstd"
exec > >(tee "$dir/output.txt") 2>&1
set +e  # a case that fails leaves its message in the output, and the others still run

export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
C=binary-swap,radix-k,tod-tree,dsrb,icet:sequential-radixkr,icet:direct,icet:sequential-bswap-folding
for P in 4 8; do
for src in render:data/neghip/neghip.nhdr render:synthetic:combustion brick; do
  echo "== P=$P source=$src"
  timeout 400 mpirun --oversubscribe --bind-to none -np $P build/bin/scrim composite-bench --size 1024x1024 --source $src --frames 7 --encodings dense,sparse,auto --compositors $C 2>&1 | tail -n +2
done
done
echo "== P=4 neghip tod-tree f16 / lz4 / zstd"
for opt in "--pixel-format f16" "--compress lz4" "--compress zstd" "--pixel-format f16 --compress zstd"; do
  echo "-- $opt"
  timeout 300 mpirun --oversubscribe --bind-to none -np 4 build/bin/scrim composite-bench --size 1024x1024 --source render:data/neghip/neghip.nhdr --frames 7 --encodings dense,sparse --compositors tod-tree,radix-k $opt 2>&1 | tail -n 4
done
