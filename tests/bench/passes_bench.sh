#!/bin/sh
# The cost of render passes, interleaved so that the load of a shared
# machine falls on both alike: ROUNDS rounds, each running passes_bench's
# no-passes and all-passes benchmarks (3 repetitions each, 1080p ray
# tracing of tests/scenes/raytrace_glass.json), alternating which goes
# first; prints every round's medians (real time), the median over rounds
# and the ratio all / none (target <= 1.30), with the load average.
#   tests/bench/passes_bench.sh build/tests/bench/passes_bench [ROUNDS]
set -eu
bench=${1:?usage: passes_bench.sh PATH/TO/passes_bench [ROUNDS]}
rounds=${2:-6}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
median() { sort -n | awk '{v[NR]=$1} END {print (NR % 2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'; }
run() {  # $1: benchmark name; prints its median real time in ms
  "$bench" --benchmark_filter="^$1/" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
    --benchmark_format=csv 2>/dev/null | awk -F, '/_median"/ {print $3}'
}
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
i=0
while [ "$i" -lt "$rounds" ]; do
  if [ $((i % 2)) -eq 0 ]; then
    none=$(run BM_RayTrace1080pNoPasses); all=$(run BM_RayTrace1080pAllPasses)
  else
    all=$(run BM_RayTrace1080pAllPasses); none=$(run BM_RayTrace1080pNoPasses)
  fi
  echo "$none" >> "$out/none"; echo "$all" >> "$out/all"
  echo "round $((i + 1)): none ${none} ms, all passes ${all} ms, ratio $(echo "$all $none" | awk '{printf "%.3f", $1 / $2}')"
  i=$((i + 1))
done
m_none=$(median < "$out/none"); m_all=$(median < "$out/all")
echo "median over $rounds rounds: none ${m_none} ms, all passes ${m_all} ms, ratio $(echo "$m_all $m_none" | awk '{printf "%.3f", $1 / $2}') (target <= 1.30)"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
