#!/usr/bin/env bash
# Whole-process benchmark of the CLI (issue 2): a 1-million-triangle sphere
# from binary buffers at 1920x1080, Phong shading, two lights. Prints the
# median wall time of `illum info` (load + validate) and of `illum render`
# (load + render + write) over RUNS runs, and the ratio between them.
# Usage: tests/bench/cli_whole_process.sh BUILD_DIR [RUNS] [TRIANGLES]
set -euo pipefail
build=${1:?usage: cli_whole_process.sh BUILD_DIR [RUNS] [TRIANGLES]}
runs=${2:-5}
triangles=${3:-1000000}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 "$here/make_sphere_scene.py" "$work/sphere.json" "$triangles"
illum="$build/plugin/illum"

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
time_runs() {
  for _ in $(seq "$runs"); do
    local t0=$EPOCHREALTIME
    "$@" > /dev/null 2>&1
    awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN {print b - a}'
  done | median
}
info=$(time_runs "$illum" info "$work/sphere.json")
render_png=$(time_runs "$illum" render "$work/sphere.json" -o "$work/out.png" --quiet)
render_exr=$(time_runs "$illum" render "$work/sphere.json" -o "$work/out.exr" --quiet)
printf 'illum info   (load + validate):          median %.3f s\n' "$info"
printf 'illum render (load + render + PNG write): median %.3f s\n' "$render_png"
printf 'illum render (load + render + EXR write): median %.3f s\n' "$render_exr"
