// The cost of render passes (issue 15, part 1): the ray tracer at 1920x1080,
// one sample, on the suite's glass scene (tests/scenes/raytrace_glass.json:
// a glass ball, reflections, shadows, max_depth 5), with no passes and with
// every pass. Target: all passes at most 30 % more time than none.
// Each iteration is a fresh RayTracer (no kept primary hits) over the same
// Embree scene (built once, held here). Real time is the figure (workers do
// the work); compare the medians of the two in one run:
//
//   passes_bench --benchmark_repetitions=7 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "core/base/render_passes.h"
#include "core/geometry/scene_geometry.h"
#include "core/raytrace/ray_scene_registry.h"
#include "core/raytrace/ray_tracer.h"
#include "core/scene/scene_io.h"

namespace illum {
namespace {

struct Fixture {
  Scene scene;
  SceneGeometry geometry;
  std::shared_ptr<const RayScene> rays;  // keeps the Embree scene between iterations

  Fixture() {
    scene = read_scene_file(std::filesystem::path(ILLUM_SOURCE_DIR) / "tests" / "scenes" / "raytrace_glass.json");
    scene.camera.width = 1920;
    scene.camera.height = 1080;
    scene.render.samples = 1;
    geometry = build_scene_geometry(scene, scene.render.normal_weighting);
    rays = shared_ray_scene(geometry);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void run(benchmark::State& state, PassSet passes) {
  Fixture& f = fixture();
  for (auto _ : state) {
    RayTracer tracer;
    PassBuffers buffers;
    Progress progress;
    const Image image = tracer.render_passes(f.scene, f.geometry, {passes}, buffers, progress);
    benchmark::DoNotOptimize(image.pixels.data());
    state.counters["rays"] = static_cast<double>(tracer.last_counts().total());
  }
}

void BM_RayTrace1080pNoPasses(benchmark::State& state) { run(state, {}); }
void BM_RayTrace1080pAllPasses(benchmark::State& state) { run(state, method_passes(Method::raytrace)); }

// Interleaved registration order does not interleave runs; repetitions of
// each are compared by their medians.
BENCHMARK(BM_RayTrace1080pNoPasses)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RayTrace1080pAllPasses)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace illum

BENCHMARK_MAIN();
