#!/bin/sh
# Two builds of radiosity_bench against each other (a baseline and a
# change), interleaved so that the load of a shared machine falls on both
# alike: ROUNDS rounds, each running both binaries on the benchmarks that
# FILTER selects (REPS repetitions per round, default 3, their medians; use
# REPS=1 for the bunny room), alternating which goes first.
# Prints per benchmark the median over rounds of CPU time (all threads) and
# wall time for each binary and the ratios change / baseline, with the load
# average. With IMAGES=<folder> each binary writes its images there
# (baseline/ and change/; EXR is linear float) and the script says whether
# they are the same bit for bit.
#   tests/bench/radiosity_bench.sh BASE/radiosity_bench NEW/radiosity_bench [ROUNDS] [FILTER]
#   FILTER defaults to 'CornellBoxEndToEnd|CornellBoxResolveAfterKdChange'; add '|BunnyRoom' for the
#   bunny room (about 20 s CPU per run).
#   REPS=1 IMAGES=/tmp/img tests/bench/radiosity_bench.sh base/radiosity_bench new/radiosity_bench 2 BunnyRoom
# The 1,000,000-triangle scene is one run, outside this script (wall, CPU and
# peak RSS from time):
#   /usr/bin/time -v radiosity_bench --benchmark_filter=Million
# measured 2026-12-25 at load 8-10: 82-90 s CPU, 156-271 s wall, peak RSS
# 916-943 MiB (stats' memory_MB 329), 3.81 M links, 64.2 M rays
# (radiosity_bench.cpp's header has the details).
set -eu
base=${1:?usage: radiosity_bench.sh BASE_BENCH NEW_BENCH [ROUNDS] [FILTER]}
new=${2:?usage: radiosity_bench.sh BASE_BENCH NEW_BENCH [ROUNDS] [FILTER]}
rounds=${3:-3}
filter=${4:-CornellBoxEndToEnd|CornellBoxResolveAfterKdChange}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
median() { sort -g | awk '{v[NR]=$1} END {print (NR % 2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'; }
run() {  # $1: binary, $2: tag; appends "name cpu_ms real_ms" lines to $out/$2
  dir=""
  if [ -n "${IMAGES:-}" ]; then dir="$IMAGES/$2"; mkdir -p "$dir"; fi
  ILLUM_BENCH_IMAGES="$dir" "$1" --benchmark_filter="$filter" --benchmark_repetitions="${REPS:-3}" \
    --benchmark_report_aggregates_only=true --benchmark_format=csv 2>/dev/null |
    awk -F, 'function ms(v, unit) { return unit == "\"s\"" || unit == "s" ? v * 1000 : unit == "us" ? v / 1000 : v }
             /^"BM_/ && ($1 ~ /_median"$/ || $1 !~ /_(mean|stddev|cv)"$/) {
               name = $1; gsub(/"|\/process_time|\/real_time|_median|\/iterations:1/, "", name)
               print name, ms($4, $5), ms($3, $5) }' >> "$out/$2"
}
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
i=0
while [ "$i" -lt "$rounds" ]; do
  if [ $((i % 2)) -eq 0 ]; then run "$base" baseline; run "$new" change
  else run "$new" change; run "$base" baseline; fi
  i=$((i + 1))
  echo "round $i done (load $(cut -d' ' -f1 /proc/loadavg))"
done
for name in $(awk '{print $1}' "$out/baseline" | sort -u); do
  bc=$(awk -v n="$name" '$1 == n {print $2}' "$out/baseline" | median)
  br=$(awk -v n="$name" '$1 == n {print $3}' "$out/baseline" | median)
  nc=$(awk -v n="$name" '$1 == n {print $2}' "$out/change" | median)
  nr=$(awk -v n="$name" '$1 == n {print $3}' "$out/change" | median)
  echo "$name: CPU ${bc} -> ${nc} ms ($(echo "$nc $bc" | awk '{printf "%.3f", $1 / $2}')x), wall ${br} -> ${nr} ms ($(echo "$nr $br" | awk '{printf "%.3f", $1 / $2}')x), medians of $rounds rounds"
done
if [ -n "${IMAGES:-}" ]; then
  for f in "$IMAGES"/baseline/*.exr; do
    g="$IMAGES/change/$(basename "$f")"
    if cmp -s "$f" "$g"; then echo "$(basename "$f"): the same bit for bit"; else echo "$(basename "$f"): DIFFERS"; fi
  done
fi
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
