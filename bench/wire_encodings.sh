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
