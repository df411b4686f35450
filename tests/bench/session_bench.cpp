// Interactive edits through a Session (issue 8), each against a fresh render
// of the same scene in the same run. The scene: a UV sphere of 99,856
// triangles (316 x 158) on a 12 x 12 ground grid (288 triangles), two point
// lights, 1280 x 720. Targets on the 2-core machine:
//   kd/ks/n edit, Phong shading, re-shaded        <= 10 ms
//   kd/ks/n edit, Gouraud shading                 <= 10 ms
//   first ray-traced image after an edit          <= 50 ms
//   radiosity re-solve, tests/scenes/cornell_box  <= 5 ms
// Wall time is what Google Benchmark reports (UseRealTime); the counter
// cpu_ms_all_threads is the process CPU time per iteration, which says what
// an edit costs when other load on the machine inflates the wall time.
//   session_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>

#include "core/geometry/scene_geometry.h"
#include "core/raster/raster_renderer.h"
#include "core/radiosity/radiosity_renderer.h"
#include "core/raytrace/ray_tracer.h"
#include "core/render/session.h"
#include "core/scene/look_at.h"
#include "core/scene/primitives.h"
#include "core/scene/scene_io.h"
#include "core/shading/illumination.h"
#include "core/util/error.h"

namespace illum {
namespace {

Scene sphere_scene(Method method, Shading shading) {
  Scene scene;
  scene.camera.width = 1280;
  scene.camera.height = 720;
  scene.camera.fov_y = 40.0f;
  scene.camera.world_from_camera = look_at_matrix({3.2f, 0.6f, 1.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f});
  Material sphere, ground;
  sphere.name = "sphere";
  sphere.kd = Rgb(0.7f, 0.4f, 0.3f);
  sphere.ks = Rgb(0.5f);
  sphere.n = 30.0f;
  ground.name = "ground";
  ground.kd = Rgb(0.6f);
  scene.materials = {sphere, ground};
  Light a, b;
  a.kind = PointLight{{5.0f, 3.0f, 4.0f}};
  b.kind = PointLight{{2.0f, -4.0f, 1.0f}};
  b.color = Rgb(0.4f, 0.4f, 0.6f);
  scene.lights = {a, b};
  scene.ambient = Rgb(0.1f);
  Object s;
  s.name = "sphere";
  s.materials = {0};
  s.mesh = make_uv_sphere(316, 158, 1.0f);
  Object g;
  g.name = "ground";
  g.materials = {1};
  g.mesh = make_grid(12, 12, 8.0f, 8.0f);
  g.world_from_object = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, -1.0f));
  scene.objects.push_back(std::move(s));
  scene.objects.push_back(std::move(g));
  scene.render.method = method;
  scene.render.shading = shading;
  return scene;
}

const Scene& cornell_box() {
  static const Scene s = [] {
    Scene c = read_scene_file(ILLUM_SOURCE_DIR "/tests/scenes/cornell_box.json");
    c.render.method = Method::radiosity;
    return c;
  }();
  return s;
}

// CPU time of the whole process (all threads), in ms.
double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * (static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec));
}

void report(benchmark::State& state, double cpu_start, const Scene& scene) {
  state.counters["cpu_ms_all_threads"] =
      benchmark::Counter((process_cpu_ms() - cpu_start) / static_cast<double>(state.iterations()));
  std::size_t triangles = 0;
  for (const Object& o : scene.objects) triangles += o.mesh.triangles.size();
  state.counters["triangles"] = static_cast<double>(triangles);
}

// The next of a cycle of kd/ks/n values, all different from the last.
Material edited(Material m, int frame) {
  const float f = static_cast<float>(frame % 5);
  m.kd = Rgb(0.3f + 0.1f * f, 0.4f, 0.3f);
  m.ks = Rgb(0.4f + 0.05f * f);
  m.n = 20.0f + f;
  return m;
}

// A fresh render: a new Session (geometry, Embree scene, radiosity solution
// all built), as a one-shot render_scene does.
void fresh(benchmark::State& state, const Scene& scene, const RenderOverrides& overrides = {}) {
  Progress progress;
  const double cpu_start = process_cpu_ms();
  for (auto _ : state) {
    Session session(scene);
    Image image = session.render(overrides, progress);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  report(state, cpu_start, scene);
}

// A material edit then a render in a warm session.
template <typename Check>
void edit_material(benchmark::State& state, const Scene& scene, std::size_t material,
                   const RenderOverrides& overrides, Check check) {
  Session session(scene);
  Progress progress;
  session.render(overrides, progress);  // the caches are built once, as in a viewport
  int frame = 0;
  const double cpu_start = process_cpu_ms();
  for (auto _ : state) {
    session.set_material(material, edited(session.scene().materials[material], ++frame));
    Image image = session.render(overrides, progress);
    benchmark::DoNotOptimize(image.pixels.data());
    if (!check(session)) {
      state.SkipWithError("the edit did not take the cached path");
      break;
    }
  }
  report(state, cpu_start, scene);
}

bool raster_reshaded(const Session& s) {
  const auto* r = dynamic_cast<const RasterRenderer*>(s.kept_renderer(Method::raster));
  return r && r->last_render_reshaded_only();
}
bool hits_reused(const Session& s) {
  const auto* r = dynamic_cast<const RayTracer*>(s.kept_renderer(Method::raytrace));
  return r && r->last_render_reused_primary_hits();
}

void BM_FreshPhong(benchmark::State& state) { fresh(state, sphere_scene(Method::raster, Shading::phong)); }
void BM_FreshGouraud(benchmark::State& state) { fresh(state, sphere_scene(Method::raster, Shading::gouraud)); }
void BM_FreshRaytrace(benchmark::State& state) { fresh(state, sphere_scene(Method::raytrace, Shading::phong)); }
void BM_FreshRaytracePreview(benchmark::State& state) {
  RenderOverrides o;
  o.preview_divisor = static_cast<int>(state.range(0));
  fresh(state, sphere_scene(Method::raytrace, Shading::phong), o);
}
void BM_FreshRadiosityCornell(benchmark::State& state) { fresh(state, cornell_box()); }

// After the first edit (which stores the per-sample light factors) every
// Phong re-shade must read them.
auto phong_from_kept_factors() {
  return [first = true](const Session& s) mutable {
    const auto* r = dynamic_cast<const RasterRenderer*>(s.kept_renderer(Method::raster));
    const bool ok = r && r->last_render_reshaded_only() && (first || r->last_render_used_kept_factors());
    first = false;
    return ok;
  };
}

void BM_EditPhong(benchmark::State& state) {
  edit_material(state, sphere_scene(Method::raster, Shading::phong), 0, {}, phong_from_kept_factors());
}
void BM_EditPhongOpenGLModel(benchmark::State& state) {
  Scene scene = sphere_scene(Method::raster, Shading::phong);
  scene.render.model = Model::opengl;
  edit_material(state, scene, 0, {}, phong_from_kept_factors());
}
// A light dragged: every frame computes the light factors again (a re-shade
// from the visibility buffer), for comparison with a material edit.
void BM_LightEditPhong(benchmark::State& state) {
  const Scene scene = sphere_scene(Method::raster, Shading::phong);
  Session session(scene);
  Progress progress;
  session.render({}, progress);
  int frame = 0;
  const double cpu_start = process_cpu_ms();
  for (auto _ : state) {
    Light light = session.scene().lights[0];
    light.kind = PointLight{{5.0f, 3.0f - 0.01f * static_cast<float>(++frame % 100), 4.0f}};
    session.set_light(0, light);
    Image image = session.render({}, progress);
    benchmark::DoNotOptimize(image.pixels.data());
    if (!raster_reshaded(session)) {
      state.SkipWithError("the light edit did not re-shade");
      break;
    }
  }
  report(state, cpu_start, scene);
}
void BM_EditGouraud(benchmark::State& state) {
  edit_material(state, sphere_scene(Method::raster, Shading::gouraud), 0, {}, raster_reshaded);
}
// The first image after an edit: the quick preview at 1/divisor of the
// resolution (1 sample), from the kept Embree scene and primary hits.
// Divisor 1 is the full-resolution refinement.
void BM_EditRaytrace(benchmark::State& state) {
  RenderOverrides o;
  o.preview_divisor = static_cast<int>(state.range(0));
  edit_material(state, sphere_scene(Method::raytrace, Shading::phong), 0, o, hits_reused);
}
// The viewport's case: the full-resolution refinement is in flight on
// another thread when the edit arrives. Timed from the edit call to the
// quick 320 x 180 image: the edit interrupts the refinement, waits for it to
// stop, applies, and the preview renders from the kept hits.
void BM_EditDuringRefinementRaytrace(benchmark::State& state) {
  const Scene scene = sphere_scene(Method::raytrace, Shading::phong);
  Session session(scene);
  Progress warm;
  RenderOverrides quick;
  quick.preview_divisor = 4;
  session.render(quick, warm);
  session.render({}, warm);
  int frame = 0;
  for (auto _ : state) {
    std::atomic<bool> started{false};
    Progress refining([&](double) { started = true; return true; }, nullptr);
    std::thread refinement([&] {
      try {
        session.render({}, refining);
      } catch (const Error&) {  // cancelled by the edit, as intended
      }
    });
    while (!started) std::this_thread::sleep_for(std::chrono::microseconds(200));
    const auto t0 = std::chrono::steady_clock::now();
    session.set_material(0, edited(session.scene().materials[0], ++frame));
    Progress progress;
    Image image = session.render(quick, progress);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(image.pixels.data());
    refinement.join();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
  }
}

// The same full-resolution ray trace in a warm session but with the primary
// hits dropped (a camera "move" to the same place): what the kept hits save.
void BM_WarmRaytraceWithoutKeptHits(benchmark::State& state) {
  const Scene scene = sphere_scene(Method::raytrace, Shading::phong);
  Session session(scene);
  Progress progress;
  session.render({}, progress);
  const double cpu_start = process_cpu_ms();
  for (auto _ : state) {
    session.set_camera(session.scene().camera);
    Image image = session.render({}, progress);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  report(state, cpu_start, scene);
}

// The rasterizer's re-shade called directly, without the Session around it:
// the difference to BM_EditPhong is the session's own cost per edit.
void BM_RendererOnlyReshadePhong(benchmark::State& state) {
  Scene scene = sphere_scene(Method::raster, Shading::phong);
  const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
  RasterRenderer renderer;
  Progress progress;
  renderer.render(scene, geometry, progress);
  int frame = 0;
  const double cpu_start = process_cpu_ms();
  for (auto _ : state) {
    scene.materials[0] = edited(scene.materials[0], ++frame);
    renderer.invalidate(SceneChange::materials);
    Image image = renderer.render(scene, geometry, progress);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  report(state, cpu_start, scene);
}

void BM_EditRadiosityCornell(benchmark::State& state) {
  Scene scene = cornell_box();
  std::size_t red = 0;
  for (std::size_t i = 0; i < scene.materials.size(); ++i)
    if (scene.materials[i].name == "red") red = i;
  double solve_s = 0.0, render_s = 0.0;
  std::uint64_t rays = 0, sweeps = 0;
  int iterations = 0;
  edit_material(state, scene, red, {}, [&](const Session& s) {
    const auto* r = dynamic_cast<const RadiosityRenderer*>(s.kept_renderer(Method::radiosity));
    if (!r || r->stats().remeshed || !r->stats().resolved) return false;
    solve_s += r->stats().solve_seconds;
    render_s += r->stats().render_seconds;
    rays += r->stats().render_rays;
    sweeps += static_cast<std::uint64_t>(r->stats().solve.iterations);
    ++iterations;
    return true;
  });
  // The solve alone (the re-solve from the previous solution) and the
  // pixels of the 256 x 256 view after it (shaded from the kept primary
  // hits: render_rays stays 0); the session's own work is the rest.
  if (iterations > 0) {
    state.counters["solve_ms_wall"] = 1e3 * solve_s / iterations;
    state.counters["render_ms_wall"] = 1e3 * render_s / iterations;
    state.counters["render_rays"] = static_cast<double>(rays) / iterations;
    state.counters["solve_sweeps"] = static_cast<double>(sweeps) / iterations;
  }
}

// The radiosity image alone, called on the renderer without an edit: the
// solution is up to date, so this is the shading of the kept primary hits
// (and the image around it), the render_ms_wall part of an edit.
void BM_RendererOnlyRadiosityFromKeptHits(benchmark::State& state) {
  const Scene& scene = cornell_box();
  const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
  RadiosityRenderer renderer;
  Progress progress;
  renderer.render(scene, geometry, progress);
  const double cpu_start = process_cpu_ms();
  for (auto _ : state) {
    Image image = renderer.render(scene, geometry, progress);
    benchmark::DoNotOptimize(image.pixels.data());
    if (renderer.stats().render_rays != 0 || renderer.stats().resolved) {
      state.SkipWithError("the render did not take the kept hits");
      break;
    }
  }
  report(state, cpu_start, scene);
}

// Profile of the pieces of a re-shade outside the renderer's shading pass.
void BM_ProfileImageAllocation(benchmark::State& state) {
  for (auto _ : state) {
    Image image(1280, 720);
    benchmark::DoNotOptimize(image.pixels.data());
  }
}
void BM_ProfileValidateWholeScene(benchmark::State& state) {
  const Scene scene = sphere_scene(Method::raster, Shading::phong);
  for (auto _ : state) validate_scene(scene);
}
void BM_ProfileIlluminationSetup(benchmark::State& state) {
  const Scene scene = sphere_scene(Method::raster, Shading::phong);
  for (auto _ : state) {
    Illumination illumination(scene);
    benchmark::DoNotOptimize(&illumination);
  }
}

BENCHMARK(BM_FreshPhong)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EditPhong)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_EditPhongOpenGLModel)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_LightEditPhong)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_FreshGouraud)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EditGouraud)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_FreshRaytrace)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FreshRaytracePreview)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EditRaytrace)->Arg(4)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_EditDuringRefinementRaytrace)->Unit(benchmark::kMillisecond)->UseManualTime()->MinTime(1.0);
BENCHMARK(BM_WarmRaytraceWithoutKeptHits)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RendererOnlyReshadePhong)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_FreshRadiosityCornell)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EditRadiosityCornell)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_RendererOnlyRadiosityFromKeptHits)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_ProfileImageAllocation)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ProfileValidateWholeScene)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ProfileIlluminationSetup)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace illum

BENCHMARK_MAIN();
