#!/usr/bin/env bash
# Whole-process benchmark of the rasterizer on instances (issue 15): `illum
# render --method raster` (1920x1080) of INSTANCES instances of the
# ~70,000-triangle mesh of make_instanced_scene.py (default 1,000: 70M
# triangles in the picture), per shading method, RUNS times each. Prints the
# medians of wall time, CPU time (user + sys) and peak memory (max RSS, from
# /usr/bin/time). With a second build directory (or a directory holding an
# `illum` binary) it also runs that one, interleaved round by round, and
# checks both write the same image: a before/after comparison of one run.
# Usage: tests/bench/raster_instancing_bench.sh BUILD_DIR [OTHER_BUILD_DIR|-] [RUNS] [INSTANCES]
set -euo pipefail
build=${1:?usage: raster_instancing_bench.sh BUILD_DIR [OTHER_BUILD_DIR|-] [RUNS] [INSTANCES]}
other=${2:--}
runs=${3:-3}
instances=${4:-1000}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
binary() { if [ -x "$1/plugin/illum" ]; then echo "$1/plugin/illum"; else echo "$1/illum"; fi; }
binaries=("$(binary "$build")")
if [ "$other" != "-" ]; then binaries+=("$(binary "$other")"); fi
/usr/bin/python3 "$here/make_instanced_scene.py" "$work/many.json" "$instances" > /dev/null

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
for shading in gouraud phong flat; do
  for _ in $(seq "$runs"); do
    for b in "${!binaries[@]}"; do
      /usr/bin/time -f "%e %U %S %M" -o "$work/time" "${binaries[$b]}" render "$work/many.json" --method raster \
        --shading "$shading" -o "$work/out$b.png" --quiet
      awk '{print $1, $2 + $3, $4}' "$work/time" >> "$work/runs$b"
    done
    if [ "${#binaries[@]}" -gt 1 ] && ! cmp -s "$work/out0.png" "$work/out1.png"; then
      echo "$shading: the two builds wrote different images" >&2
      exit 1
    fi
  done
  for b in "${!binaries[@]}"; do
    wall=$(cut -d' ' -f1 "$work/runs$b" | median)
    cpu=$(cut -d' ' -f2 "$work/runs$b" | median)
    rss=$(cut -d' ' -f3 "$work/runs$b" | median)
    printf '%-8s %-40s wall %6.2f s  CPU %6.2f s  max RSS %7.1f MB\n' "$shading" "${binaries[$b]}" "$wall" "$cpu" \
      "$(awk -v k="$rss" 'BEGIN {print k / 1024}')"
    rm "$work/runs$b"
  done
done
if [ "${#binaries[@]}" -gt 1 ]; then echo "same image from both builds, every shading"; fi
echo "$instances instances, medians of $runs runs; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
