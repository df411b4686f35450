// The raster method on a 1M-triangle UV sphere (1000 x 500) at 1920 x 1080
// with two point lights: one full frame per shading method, and a re-shade
// after a material edit (visibility buffer kept). Target (issue 2): Phong
// shading <= 100 ms per frame on the 2-core machine.
//   raster_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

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
  for (auto _ : state) {
    renderer.invalidate(SceneChange::camera);
    Image image = renderer.render(scene, f.geometry, progress);
    benchmark::DoNotOptimize(image.pixels.data());
  }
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
  for (auto _ : state) {
    scene.materials[0].kd = Rgb(0.3f + 0.1f * static_cast<float>(frame++ % 5), 0.4f, 0.3f);
    renderer.invalidate(SceneChange::materials);
    Image image = renderer.render(scene, f.geometry, progress);
    benchmark::DoNotOptimize(image.pixels.data());
    if (!renderer.last_render_reshaded_only()) state.SkipWithError("the visibility buffer was not re-used");
  }
}

BENCHMARK(BM_RasterPhong)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RasterGouraud)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RasterFlat)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RasterReshadePhong)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace illum

BENCHMARK_MAIN();
