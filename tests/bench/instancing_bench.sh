#!/usr/bin/env bash
# Whole-process benchmark of instancing (issue 15): `illum render` (ray
# tracing, 1920x1080) of one instance of a ~70,000-triangle mesh, then of
# 1,000 instances of it (70M triangles in the picture), each RUNS times.
# Prints each figure's median: wall time, CPU time (user + sys) and peak
# memory (max RSS); the ratio of the peaks (target: 1,000 instances <= 2 x
# one instance plus the image, which the one-instance run includes); and the
# load average. With a third argument N > 0 it also renders N instances
# written as copies of the mesh (no instancing) for comparison.
# Usage: tests/bench/instancing_bench.sh BUILD_DIR [RUNS] [COPIES]
set -euo pipefail
build=${1:?usage: instancing_bench.sh BUILD_DIR [RUNS] [COPIES]}
runs=${2:-3}
copies=${3:-0}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
illum="$build/plugin/illum"
/usr/bin/python3 "$here/make_instanced_scene.py" "$work/one.json" 1
/usr/bin/python3 "$here/make_instanced_scene.py" "$work/many.json" 1000
if [ "$copies" -gt 0 ]; then /usr/bin/python3 "$here/make_instanced_scene.py" "$work/copies.json" "$copies" --copies; fi

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
# One line per run: wall seconds, CPU seconds, max RSS in KB.
measure() {
  for _ in $(seq "$runs"); do
    /usr/bin/time -f "%e %U %S %M" -o "$work/time" "$illum" render "$1" -o "$work/out.png" --quiet
    awk '{print $1, $2 + $3, $4}' "$work/time"
  done > "$work/runs"
  local wall cpu rss
  wall=$(cut -d' ' -f1 "$work/runs" | median)
  cpu=$(cut -d' ' -f2 "$work/runs" | median)
  rss=$(cut -d' ' -f3 "$work/runs" | median)
  echo "$wall $cpu $rss"
}
report() {
  printf '%-28s wall %6.2f s  CPU %6.2f s  max RSS %7.1f MB\n' "$1" "$2" "$3" "$(awk -v k="$4" 'BEGIN {print k / 1024}')"
}
read -r w1 c1 r1 < <(measure "$work/one.json")
read -r wk ck rk < <(measure "$work/many.json")
report "1 instance:" "$w1" "$c1" "$r1"
report "1000 instances:" "$wk" "$ck" "$rk"
if [ "$copies" -gt 0 ]; then
  read -r wc cc rc < <(measure "$work/copies.json")
  report "$copies copies (no instancing):" "$wc" "$cc" "$rc"
fi
awk -v a="$rk" -v b="$r1" 'BEGIN {printf "peak memory, 1000 instances / 1 instance: %.3f (target <= 2)\n", a / b}'
echo "medians of $runs runs; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
