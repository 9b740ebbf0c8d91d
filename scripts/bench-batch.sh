#!/bin/sh
# The batch benchmark of BENCHMARKS.md ("Batch rendering"): a folder of COUNT small
# binary STL meshes (about 5,000 triangles each) rendered at 256x256, by one batch
# process at each --jobs, and by one process per file (the baseline).
#
#   scripts/bench-batch.sh [DIR] [COUNT]
#
# DIR (default target/batch-bench) gets meshes/ (made once by
# scripts/make-batch-meshes.py) and the outputs. Build first: cargo build --release.
set -eu
cd "$(dirname "$0")/.."
dir=${1:-target/batch-bench}
count=${2:-1000}
bin=$PWD/target/release/polyshade
if [ ! -d "$dir/meshes" ] || [ "$(ls "$dir/meshes" | wc -l)" -ne "$count" ]; then
  rm -rf "$dir/meshes"
  python3 scripts/make-batch-meshes.py "$dir/meshes" "$count" 5000
fi
cd "$dir"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for jobs in 1 2 3 4; do
  rm -rf out
  start=$(date +%s.%N)
  "$bin" render meshes -o 'out/{stem}.png' --size 256x256 --jobs "$jobs" 2>/dev/null
  end=$(date +%s.%N)
  echo "batch --jobs $jobs: $(awk "BEGIN { print $end - $start }") s"
done
rm -rf single && mkdir single
start=$(date +%s.%N)
for f in meshes/*.stl; do
  n=${f##*/}
  "$bin" render "$f" -o "single/${n%.stl}.png" --size 256x256
done
end=$(date +%s.%N)
echo "one process per file: $(awk "BEGIN { print $end - $start }") s"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
