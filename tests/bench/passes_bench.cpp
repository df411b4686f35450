// The cost of render passes (issue 15, part 1): the ray tracer at 1920x1080,
// one sample, on the suite's glass scene (tests/scenes/raytrace_glass.json:
// a glass ball, reflections, shadows, max_depth 5), with no passes and with
// every pass. Target: all passes at most 30 % more time than none.
// Also the raster method's Gouraud passes (their corners' terms lit per
// vertex) on a 160k-triangle UV sphere and on the suite's Gouraud scene, at
// 1920x1080 with the visibility buffer kept (a material edit: the vertex
// colours, the image and the passes are shaded again), CPU time of all
// threads per frame in cpu_ms_all_threads.
// Each iteration is a fresh RayTracer (no kept primary hits) over the same
// Embree scene (built once, held here). Real time is the figure (workers do
// the work); compare the medians of the two in one run:
//
//   passes_bench --benchmark_repetitions=7 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <filesystem>
#include <memory>

#include "core/base/render_passes.h"
#include "core/geometry/scene_geometry.h"
#include "core/raster/raster_renderer.h"
#include "core/raytrace/ray_scene_registry.h"
#include "core/raytrace/ray_tracer.h"
#include "core/scene/primitives.h"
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

// The raster method, Gouraud shading: the suite's Gouraud scene (large
// triangles: long runs of samples on each), and the same camera, lights
// and materials on a sphere of 400 x 200 quads (about 2 pixels a triangle).
struct RasterFixture {
  Scene sphere, suite;
  SceneGeometry sphere_geometry, suite_geometry;

  RasterFixture() {
    suite = read_scene_file(std::filesystem::path(ILLUM_SOURCE_DIR) / "tests" / "scenes" / "raster_phong_gouraud.json");
    suite.camera.width = 1920;
    suite.camera.height = 1080;
    suite.render.shading = Shading::gouraud;
    suite.render.samples = 1;
    sphere = suite;
    Object o;
    o.materials = {1};
    o.mesh = make_uv_sphere(400, 200, 1.0f);
    sphere.objects = {std::move(o)};
    suite_geometry = build_scene_geometry(suite, suite.render.normal_weighting);
    sphere_geometry = build_scene_geometry(sphere, sphere.render.normal_weighting);
  }
};

double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * (static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec));
}

void raster_gouraud(benchmark::State& state, bool on_sphere, PassSet passes) {
  static RasterFixture f;
  const Scene& scene = on_sphere ? f.sphere : f.suite;
  const SceneGeometry& geometry = on_sphere ? f.sphere_geometry : f.suite_geometry;
  RasterRenderer renderer;
  PassBuffers buffers;
  Progress progress;
  renderer.render_passes(scene, geometry, {passes}, buffers, progress);  // the visibility buffer, once
  const double cpu_start = process_cpu_ms();
  for (auto _ : state) {
    renderer.invalidate(SceneChange::materials);
    const Image image = renderer.render_passes(scene, geometry, {passes}, buffers, progress);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  state.counters["cpu_ms_all_threads"] = (process_cpu_ms() - cpu_start) / static_cast<double>(state.iterations());
}

void BM_RasterGouraudSphereNoPasses(benchmark::State& state) { raster_gouraud(state, true, {}); }
void BM_RasterGouraudSphereAllPasses(benchmark::State& state) {
  raster_gouraud(state, true, method_passes(Method::raster));
}
void BM_RasterGouraudSuiteNoPasses(benchmark::State& state) { raster_gouraud(state, false, {}); }
void BM_RasterGouraudSuiteAllPasses(benchmark::State& state) {
  raster_gouraud(state, false, method_passes(Method::raster));
}

// Interleaved registration order does not interleave runs; repetitions of
// each are compared by their medians.
BENCHMARK(BM_RayTrace1080pNoPasses)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RayTrace1080pAllPasses)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RasterGouraudSphereNoPasses)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RasterGouraudSphereAllPasses)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RasterGouraudSuiteNoPasses)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RasterGouraudSuiteAllPasses)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace illum

BENCHMARK_MAIN();
