// Whitted ray tracing throughput (issue 4): a 1-million-triangle scene with a
// mirror and a glass object, 1920x1080, max_depth 5, one sample per pixel.
// Reports rays per second over all rays traced (primary, shadow, reflection,
// transmission) and the time per render; target >= 10 M rays/s on 2 cores.
//
//   raytrace_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <ctime>
#include <memory>
#include <string>
#include <utility>

#include "core/geometry/scene_geometry.h"
#include "core/raytrace/ray_scene.h"
#include "core/raytrace/ray_tracer.h"
#include "core/scene/look_at.h"
#include "core/scene/primitives.h"

namespace illum {
namespace {

Object make_object(const char* name, Mesh mesh, std::uint32_t material, const glm::mat4& world_from_object) {
  Object o;
  o.name = name;
  o.materials = {material};
  o.mesh = std::move(mesh);
  o.world_from_object = world_from_object;
  return o;
}

glm::mat4 translate_scale(glm::vec3 t, float s) {
  glm::mat4 m(s);
  m[3] = glm::vec4(t, 1.0f);
  return m;
}

// A finely tessellated diffuse sphere (about 1 M triangles) and a glass
// sphere in front of a large mirror, on a floor, under a point light and a
// directional light.
Scene bench_scene() {
  Scene s;
  s.ambient = Rgb(0.1f);
  s.background = Rgb(0.1f, 0.15f, 0.3f);
  Material matte;
  matte.name = "matte";
  matte.kd = Rgb(0.7f, 0.5f, 0.3f);
  matte.ks = Rgb(0.3f);
  matte.n = 20.0f;
  Material mirror;
  mirror.name = "mirror";
  mirror.kd = Rgb(0.05f);
  mirror.reflect = Rgb(0.9f);
  Material glass;
  glass.name = "glass";
  glass.kd = Rgb(0.0f);
  glass.ks = Rgb(0.5f);
  glass.n = 80.0f;
  glass.reflect = Rgb(0.0f);  // Fresnel glass reflects F (issue 14: reflect + F transmit)
  glass.transmit = 1.0f;
  glass.ior = 1.5f;
  glass.tint = Rgb(0.95f, 1.0f, 0.95f);
  glass.fresnel = true;
  Material floor;
  floor.name = "floor";
  floor.kd = Rgb(0.6f);
  s.materials = {matte, mirror, glass, floor};

  // 1000 x 500: 2 * 1000 * 499 = 998,000 triangles.
  s.objects.push_back(make_object("dense", make_uv_sphere(1000, 500, 1.0f), 0, translate_scale({0, 0, 1}, 1.0f)));
  s.objects.push_back(make_object("glass", make_uv_sphere(64, 32, 1.0f), 2, translate_scale({1.6f, -1.8f, 0.8f}, 0.8f)));
  s.objects.push_back(make_object("mirror", make_grid(1, 1, 6.0f, 3.0f), 1,
                                  glm::mat4(glm::vec4(0, 1, 0, 0), glm::vec4(0, 0, 1, 0), glm::vec4(1, 0, 0, 0),
                                            glm::vec4(-2.5f, 0.0f, 1.5f, 1.0f))));
  s.objects.push_back(make_object("floor", make_grid(1, 1, 20.0f, 20.0f), 3, glm::mat4(1.0f)));

  Light sun;
  sun.kind = DirectionalLight{glm::normalize(glm::vec3(-0.3f, 0.4f, -1.0f))};
  sun.color = Rgb(0.5f);
  Light lamp;
  lamp.kind = PointLight{{4.0f, -3.0f, 5.0f}};
  lamp.color = Rgb(0.6f);
  s.lights = {sun, lamp};

  s.camera.world_from_camera = look_at_matrix({7.0f, -6.0f, 3.5f}, {0.0f, 0.0f, 1.0f}, {0, 0, 1});
  s.camera.fov_y = 40.0f;
  s.camera.width = 1920;
  s.camera.height = 1080;
  s.render.method = Method::raytrace;
  s.render.max_depth = 5;
  s.render.samples = 1;
  s.render.threads = 0;
  return s;
}

// Issue 17's instanced case: 12 x 8 instances of one torus (about 9,200
// triangles) standing on a floor, a third of them Fresnel glass, a third
// mirror-like, under the same two lights, 960x540: every hit on an instance
// needs its triangle in world space (and every feeler crossing the glass).
Scene instanced_scene() {
  Scene s = bench_scene();
  // The floor only (the spheres and the mirror go), then the instances.
  s.objects = {make_object("floor", make_grid(1, 1, 20.0f, 20.0f), 3, glm::mat4(1.0f))};
  s.meshes.push_back({"torus", make_torus(96, 48, 0.35f, 0.12f)});
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 12; ++i) {
      Object o;
      o.name = "torus." + std::to_string(j * 12 + i);
      o.materials = {static_cast<std::uint32_t>((i + j) % 3)};  // matte, mirror, glass
      o.instance_of = 0;
      const float turn = 0.4f * static_cast<float>(i - j);
      glm::mat4 m(1.0f);
      m[0] = glm::vec4(std::cos(turn), std::sin(turn), 0.0f, 0.0f);
      m[1] = glm::vec4(0.0f, 0.0f, 1.0f, 0.0f);
      m[2] = glm::vec4(std::sin(turn), -std::cos(turn), 0.0f, 0.0f);
      m[3] = glm::vec4(-4.4f + 0.8f * static_cast<float>(i), -2.8f + 0.8f * static_cast<float>(j), 0.47f, 1.0f);
      o.world_from_object = m;
      s.objects.push_back(std::move(o));
    }
  s.camera.world_from_camera = look_at_matrix({0.0f, -9.0f, 5.0f}, {0.0f, 0.0f, 0.3f}, {0, 0, 1});
  s.camera.width = 960;
  s.camera.height = 540;
  return s;
}

struct Fixture {
  explicit Fixture(Scene s) : scene(std::move(s)), geometry(build_scene_geometry(scene, NormalWeighting::equal)) {}
  Scene scene;
  SceneGeometry geometry;
};

// CPU seconds used by the whole process (all threads): on a shared machine
// rays per CPU-second times the core count estimates the unloaded rate.
double process_cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Fixture& fixture() {
  static Fixture f(bench_scene());
  return f;
}

Fixture& instanced_fixture() {
  static Fixture f(instanced_scene());
  return f;
}

// One render with the Embree scene already built (the interactive case).
// Every iteration traces every ray: the kept primary hits are dropped first
// (SceneChange::camera), or iterations after the first would skip the
// primary rays. Run with --benchmark_enable_random_interleaving=true
// --benchmark_repetitions=N to interleave the two paths below on a noisy
// machine; compare their medians.
void render_bench(benchmark::State& state, Fixture& f, RayQueries queries) {
  RayTracer tracer(queries);
  Progress progress;
  tracer.ray_scene(f.geometry);
  std::uint64_t rays = 0;
  RayCounts last;
  double cpu = 0.0;
  for (auto _ : state) {
    tracer.invalidate(SceneChange::camera);
    const double c0 = process_cpu_seconds();
    Image image = tracer.render(f.scene, f.geometry, progress);
    cpu += process_cpu_seconds() - c0;
    benchmark::DoNotOptimize(image.pixels.data());
    last = tracer.last_counts();
    rays += last.total();
  }
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["rays/cpu_s"] = static_cast<double>(rays) / cpu;
  state.counters["rays"] = static_cast<double>(last.total());
  state.counters["primary"] = static_cast<double>(last.primary);
  state.counters["shadow"] = static_cast<double>(last.shadow);
  state.counters["reflection"] = static_cast<double>(last.reflection);
  state.counters["transmission"] = static_cast<double>(last.transmission);
  state.counters["triangles"] = static_cast<double>(f.geometry.triangles.size());
  state.counters["packet_width"] = static_cast<double>(tracer.ray_scene(f.geometry)->packet_width());
}

// The packet queries (the default) and the stream queries they replaced
// (issue 17: the target is twice the streams' rays/s, same run). Both share
// everything outside Embree (hit set-up, lighting, feeler and secondary ray
// bookkeeping, primary rays, the kept hits): that part bounds what packets
// can gain. perf of three renders each (2026-12-18, samples outside the
// fixture and BVH build): packets 746 in Embree + 872 elsewhere, streams
// 1038 + 818, so even packets costing nothing in Embree would give 2.1x.
void BM_RaytraceRender(benchmark::State& state) { render_bench(state, fixture(), RayQueries::packets); }
BENCHMARK(BM_RaytraceRender)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
void BM_RaytraceRenderStreams(benchmark::State& state) { render_bench(state, fixture(), RayQueries::streams); }
BENCHMARK(BM_RaytraceRenderStreams)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// The instanced scene (the cost of a hit on an instance: its triangle put in
// world space).
void BM_RaytraceRenderInstanced(benchmark::State& state) {
  render_bench(state, instanced_fixture(), RayQueries::packets);
}
BENCHMARK(BM_RaytraceRenderInstanced)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// Building the Embree scene of the 1 M triangles.
void BM_RaytraceSceneBuild(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    RayScene scene(f.geometry);
    benchmark::DoNotOptimize(&scene);
  }
}
BENCHMARK(BM_RaytraceSceneBuild)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// Everything from the scene description: world-space geometry, the Embree
// scene and the render.
void BM_RaytraceTotal(benchmark::State& state) {
  Fixture& f = fixture();
  std::uint64_t rays = 0;
  for (auto _ : state) {
    SceneGeometry geometry = build_scene_geometry(f.scene, NormalWeighting::equal);
    RayTracer tracer;
    Progress progress;
    Image image = tracer.render(f.scene, geometry, progress);
    benchmark::DoNotOptimize(image.pixels.data());
    rays += tracer.last_counts().total();
  }
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RaytraceTotal)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace
}  // namespace illum

BENCHMARK_MAIN();
