#!/usr/bin/env bash
# Benchmark of the Rendered viewport (issue 5's slider latency): runs
# tests/blender/test_viewport.py RUNS times in a real Blender window under
# Xvfb (a 100,352-triangle ball, Phong, about 1280x720) and prints, per run,
# the median time from a kd edit to the redrawn viewport over its 8 edits,
# then the median over the runs against the 50 ms target. The test itself
# checks the drawn colours; the latency is a figure, reported here.
# Usage: tests/bench/viewport_latency.sh BUILD_DIR [RUNS]
set -euo pipefail
build=$(cd "${1:?usage: viewport_latency.sh BUILD_DIR [RUNS]}" && pwd)
runs=${2:-3}
here=$(cd "$(dirname "$0")" && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export ILLUM_ADDON_SCRIPTS="$build/blender_addon/scripts"
export ILLUM_LIBRARY="$build/plugin/libillum.so"
export ILLUM_CLI="$build/plugin/illum"
export ILLUM_GENERATED_INCLUDE="$build/include"
export ILLUM_TEST_OUT="$out"
export PYTHONDONTWRITEBYTECODE=1
medians=()
for run in $(seq "$runs"); do
  xvfb-run -a -s "-screen 0 1600x900x24" blender --factory-startup --window-geometry 0 0 1559 861 \
    --python-exit-code 1 --python "$here/../blender/test_viewport.py" > "$out/run$run.log" 2>&1 ||
    { echo "run $run failed:"; tail -20 "$out/run$run.log"; exit 1; }
  m=$(/usr/bin/python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); print("%.1f region %s, all %s; colour ratio %s for kd ratio %s over %d pixels" % (r["latency_ms_median"], "x".join(map(str, r["region"])), r["latency_ms"], r["ratio_measured"], r["ratio_expected"], r["ratio_pixels"]))' "$out/viewport/viewport.json")
  echo "run $run: kd edit -> redrawn median ${m%% *} ms (${m#* })"
  medians+=("${m%% *}")
done
printf '%s\n' "${medians[@]}" | sort -g |
  awk -v n="$runs" -v load="$(cut -d' ' -f1-3 /proc/loadavg)" '{a[NR]=$1} END {
    m = (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2;
    printf "median over %d runs: %.1f ms (target <= 50 ms at 1280x720), load average %s\n", n, m, load}'
