// Cancellation latency: the time from setting the cancel flag (from another
// thread, as Blender's Esc and the C ABI's cancel_flag do) to the render
// throwing Error(cancelled), for every method, with the flag set at points
// spread over the whole render so each stage is hit: geometry, BVH build and
// tiles; radiosity's meshing, form factors, lamps, solve and image. The target
// is 100 ms (the preamble); tests/hardening asserts a generous 1 s bound.
//
// Arguments: method (0 raster, 1 raytrace, 2 radiosity), probe point k of
// 0..7 (k / 8 of the median uncancelled render time). The reported time is
// the latency (manual time); counters: progress (the fraction reported when
// the flag was set, which names the stage) and delay_s. A point the render
// sometimes finishes before is reported as skipped, not as zero latency.
#include <algorithm>
#include <map>

#include <benchmark/benchmark.h>

#include "tests/hardening/cancel_probe.h"

namespace {

using illum::Method;

constexpr int points = 8;

const illum::Scene& scene_for(Method m) {
  static std::map<Method, illum::Scene> scenes;
  auto it = scenes.find(m);
  if (it == scenes.end()) it = scenes.emplace(m, illum::hardening::probe_scene(m, 2)).first;
  return it->second;
}

// The median of three uncancelled renders (the first is slower: page faults).
double uncancelled_seconds(Method m) {
  static std::map<Method, double> seconds;
  auto it = seconds.find(m);
  if (it == seconds.end()) {
    double t[3];
    for (double& x : t) x = illum::hardening::render_seconds(scene_for(m));
    std::sort(t, t + 3);
    it = seconds.emplace(m, t[1]).first;
  }
  return it->second;
}

void BM_CancelLatency(benchmark::State& state) {
  const Method method = static_cast<Method>(state.range(0));
  const int k = static_cast<int>(state.range(1));
  const double total = uncancelled_seconds(method);
  const double delay = total * k / points;
  double fraction = 0.0;
  for (auto _ : state) {
    const illum::hardening::CancelProbe p = illum::hardening::cancel_after(scene_for(method), delay);
    if (!p.cancelled) {
      state.SkipWithError("the render finished before the flag was set");
      break;
    }
    fraction = p.fraction;
    state.SetIterationTime(p.latency_s);
  }
  state.counters["progress"] = fraction;
  state.counters["delay_s"] = delay;
  state.counters["uncancelled_s"] = total;
  state.SetLabel(illum::method_name(method));
}

// The flag set as a stage begins (progress fraction range(1) / 100): for
// radiosity's lamps (70), solve (85) and image (95), which are too short to
// hit reliably by time.
void BM_CancelLatencyAtStage(benchmark::State& state) {
  const Method method = static_cast<Method>(state.range(0));
  const double fraction = static_cast<double>(state.range(1)) / 100.0;
  double reported = 0.0;
  for (auto _ : state) {
    const illum::hardening::CancelProbe p = illum::hardening::cancel_at_fraction(scene_for(method), fraction);
    if (!p.cancelled) {
      state.SkipWithError("no progress report reached the stage");
      break;
    }
    reported = p.fraction;
    state.SetIterationTime(p.latency_s);
  }
  state.counters["progress"] = reported;
  state.SetLabel(illum::method_name(method));
}

BENCHMARK(BM_CancelLatencyAtStage)
    ->Args({0, 5})
    ->Args({1, 5})
    ->Args({2, 5})
    ->Args({2, 70})
    ->Args({2, 85})
    ->Args({2, 95})
    ->UseManualTime()
    ->Iterations(1)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond);

void probe_points(benchmark::internal::Benchmark* b) {
  for (int m = 0; m < 3; ++m)
    for (int k = 0; k < points; ++k) b->Args({m, k});
}

BENCHMARK(BM_CancelLatency)
    ->Apply(probe_points)
    ->UseManualTime()
    ->Iterations(1)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
