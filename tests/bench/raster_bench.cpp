// The raster method on a 1M-triangle UV sphere (1000 x 500) at 1920 x 1080
// with two point lights: one full frame per shading method, and a re-shade
// after a material edit (visibility buffer kept). Target (issue 2): Phong
// shading <= 100 ms per frame on the 2-core machine.
//   raster_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <memory>

#include "core/geometry/scene_geometry.h"
#include "core/raster/raster_renderer.h"
#include "core/scene/look_at.h"
#include "core/scene/primitives.h"

namespace illum {
namespace {

struct Fixture {
  Scene scene;
  SceneGeometry geometry;

  Fixture() {
    scene.camera.width = 1920;
    scene.camera.height = 1080;
    scene.camera.fov_y = 40.0f;
    scene.camera.world_from_camera = look_at_matrix({3.0f, 0.4f, 0.5f}, {0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f});
    Material m;
    m.kd = Rgb(0.7f, 0.4f, 0.3f);
    m.ks = Rgb(0.5f);
    m.n = 30.0f;
    scene.materials.push_back(m);
    Light a, b;
    a.kind = PointLight{{5.0f, 3.0f, 4.0f}};
    b.kind = PointLight{{2.0f, -4.0f, 1.0f}};
    b.color = Rgb(0.4f, 0.4f, 0.6f);
    scene.lights = {a, b};
    scene.ambient = Rgb(0.1f);
    Object o;
    o.name = "sphere";
    o.materials = {0};
    o.mesh = make_uv_sphere(1000, 500, 1.0f);
    scene.objects.push_back(std::move(o));
    geometry = build_scene_geometry(scene, NormalWeighting::equal);
  }
};

// CPU time of the whole process (all threads), in ms: on a shared machine
// this says what the frame costs when wall time is inflated by other load.
double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * (static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec));
}

void report_cpu(benchmark::State& state, double start_ms) {
  state.counters["cpu_ms_all_threads"] =
      benchmark::Counter((process_cpu_ms() - start_ms) / static_cast<double>(state.iterations()));
}

Fixture& fixture() {
  static Fixture f;
  return f;
}

void full_frame(benchmark::State& state, Shading shading) {
  Fixture& f = fixture();
  Scene scene = f.scene;
  scene.render.shading = shading;
  RasterRenderer renderer;
  Progress progress;
  // One frame first: the renderer's buffers are allocated once and kept, as
  // in interactive use; the loop measures steady-state frames.
  renderer.render(scene, f.geometry, progress);
  const double cpu_start = process_cpu_ms();
  for (auto _ : state) {
    renderer.invalidate(SceneChange::camera);
    Image image = renderer.render(scene, f.geometry, progress);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  report_cpu(state, cpu_start);
  state.counters["triangles"] = static_cast<double>(f.geometry.triangles.size());
}

void BM_RasterPhong(benchmark::State& state) { full_frame(state, Shading::phong); }
void BM_RasterGouraud(benchmark::State& state) { full_frame(state, Shading::gouraud); }
void BM_RasterFlat(benchmark::State& state) { full_frame(state, Shading::flat); }

// A material edit: the visibility buffer is kept, only the shading pass runs.
void BM_RasterReshadePhong(benchmark::State& state) {
  Fixture& f = fixture();
  Scene scene = f.scene;
  scene.render.shading = Shading::phong;
  RasterRenderer renderer;
  Progress progress;
  renderer.render(scene, f.geometry, progress);
  int frame = 0;
  const double cpu_start = process_cpu_ms();
  for (auto _ : state) {
    scene.materials[0].kd = Rgb(0.3f + 0.1f * static_cast<float>(frame++ % 5), 0.4f, 0.3f);
    renderer.invalidate(SceneChange::materials);
    Image image = renderer.render(scene, f.geometry, progress);
    benchmark::DoNotOptimize(image.pixels.data());
    if (!renderer.last_render_reshaded_only()) state.SkipWithError("the visibility buffer was not re-used");
  }
  report_cpu(state, cpu_start);
}

BENCHMARK(BM_RasterPhong)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_RasterGouraud)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_RasterFlat)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_RasterReshadePhong)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace
}  // namespace illum

BENCHMARK_MAIN();
