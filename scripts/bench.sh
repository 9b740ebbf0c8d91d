#!/usr/bin/env bash
# Reproduces the tables of BENCHMARKS.md on this machine.
#
#   scripts/bench.sh [FRAMES]        (default 10 frames per measurement)
#   ROUNDS=5 scripts/bench.sh 10     (bench cases: the median of 5 alternating runs)
#
# Needs: a release build (cargo build --release), and for the Mesa columns
# `apt-get install -y libosmesa6 && pip install PyOpenGL numpy pillow`.
# Mesa and polyshade are run alternately, case by case, so that they share the
# machine's state; compare only figures from the same run.
set -euo pipefail
cd "$(dirname "$0")/.."
FRAMES="${1:-10}"
ROUNDS="${ROUNDS:-1}"
BIN=target/release/polyshade
# The bench cases and Mesa's tools are the workplace's shared folder (not in the
# repository: the 1080p cases' meshes are large); from a clone elsewhere, point
# SHARED at it (SHARED=/work/shared scripts/bench.sh).
SHARED="${SHARED:-../shared}"
if [ ! -d "$SHARED/bench/cases" ]; then
  echo "bench.sh: no bench cases in $SHARED/bench/cases (set SHARED to the shared folder)" >&2
  exit 2
fi
BENCH="$SHARED/bench/cases"
GLREF="$SHARED/conformance/tools/glref.py"
[ -x "$BIN" ] || cargo build --release
have_mesa=1
python3 -c "import OpenGL, numpy, PIL" 2>/dev/null || have_mesa=0
[ -f "$GLREF" ] || have_mesa=0

median() { grep -o 'median_ms: [0-9.]*' | awk '{print $2}'; }
ours() { "$BIN" bench "$1" --frames "$FRAMES" ${2:+--threads "$2"} | median; }
mesa() { if [ "$have_mesa" = 1 ]; then python3 "$GLREF" "$1" --bench "$FRAMES" 2>/dev/null | median; else echo "-"; fi; }
mid() { python3 -c "import sys, statistics; v=sys.argv[1:]; print('-' if '-' in v else f'{statistics.median(map(float, v)):.2f}')" "$@"; }
ratio() { python3 -c "import sys; a,b=sys.argv[1:]; print('-' if b=='-' else f'{float(a)/float(b):.2f}')" "$1" "$2"; }

echo "## Bench cases ($FRAMES frames each, median ms per frame)"
echo
echo "| case | polyshade | llvmpipe | ratio |"
echo "| --- | --- | --- | --- |"
for f in "$BENCH"/*.json; do
  # ROUNDS alternating runs of each; the table shows the median of their medians
  as=(); bs=()
  for _ in $(seq "$ROUNDS"); do
    as+=("$(ours "$f")"); bs+=("$(mesa "$f")")
  done
  a=$(mid "${as[@]}"); b=$(mid "${bs[@]}")
  echo "| $(basename "$f" .json) | $a | $b | $(ratio "$a" "$b") |"
  [ "$ROUNDS" = 1 ] || echo "  (runs: polyshade ${as[*]}; llvmpipe ${bs[*]})" >&2
done
echo

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# a variant of a bench case: python edits of the JSON
variant() { # SRC OUT PYTHON-EXPR-ON-c
  python3 - "$1" "$2" "$3" <<'PY'
import json, sys
src, out, expr = sys.argv[1:]
c = json.load(open(src))
exec(expr)
json.dump(c, open(out, "w"))
PY
}

echo "## Frame time against triangle count (uv sphere, gouraud, 1080p)"
echo
echo "| triangles | polyshade ms | llvmpipe ms |"
echo "| --- | --- | --- |"
for s in 100:51 316:159 1000:501 2048:1025; do
  sl=${s%:*}; st=${s#*:}
  mkdir -p "$tmp/tri/cases"
  v="$tmp/tri/cases/s$sl.json"
  variant "$BENCH/sphere_1m_gouraud_1080p.json" "$v" "c['mesh']={'generate':{'uv_sphere':{'slices':$sl,'stacks':$st}}}"
  echo "| $((2 * sl * (st - 1))) | $(ours "$v") | $(mesa "$v") |"
done
echo

echo "## Frame time against resolution (grid, phong, 4 point lights)"
echo
echo "| size | polyshade ms | llvmpipe ms |"
echo "| --- | --- | --- |"
for wh in 1280x720 1920x1080 2560x1440 3840x2160; do
  w=${wh%x*}; h=${wh#*x}
  mkdir -p "$tmp/res/cases"
  v="$tmp/res/cases/g$w.json"
  variant "$BENCH/grid_phong_4point_1080p.json" "$v" "c['size']=[$w,$h]"
  echo "| $wh | $(ours "$v") | $(mesa "$v") |"
done
echo

echo "## Big triangles (the grid at n x n quads, 1080p, 4 point lights)"
echo
echo "| quads | shading | polyshade ms | llvmpipe ms |"
echo "| --- | --- | --- | --- |"
for n in 1 8 64; do
  for shading in flat gouraud phong; do
    mkdir -p "$tmp/big/cases"
    v="$tmp/big/cases/g${n}_$shading.json"
    variant "$BENCH/grid_phong_4point_1080p.json" "$v" \
      "c['mesh']={'generate':{'plane_grid':{'n':$n}}}; c['shading']='$shading'"
    echo "| ${n}x$n | $shading | $(ours "$v") | $(mesa "$v") |"
  done
done
echo

echo "## Threads (polyshade, median ms)"
echo
echo "| case | 1 thread | 2 threads | speed-up |"
echo "| --- | --- | --- | --- |"
for f in "$BENCH"/*.json; do
  as=(); bs=()
  for _ in $(seq "$ROUNDS"); do
    as+=("$(ours "$f" 1)"); bs+=("$(ours "$f" 2)")
  done
  a=$(mid "${as[@]}"); b=$(mid "${bs[@]}")
  echo "| $(basename "$f" .json) | $a | $b | $(python3 -c "print(f'{$a/$b:.2f}')") |"
done
echo

echo "## End to end: load, normals, render, PNG, write"
echo
if [ -f "$SHARED/meshes/stanford-bunny.obj" ]; then
  for i in 1 2 3; do
    /usr/bin/time -f "%e s, %M KiB peak" "$BIN" render "$SHARED/meshes/stanford-bunny.obj" --size 1280x720 -o "$tmp/bunny.png" 2>&1 | tail -1
  done
fi
