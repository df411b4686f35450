// Radiosity (issue 5): the Cornell box end to end (target <= 0.3 s), a
// re-solve after a kd change (target <= 5 ms, no rays), a 100,000-triangle
// scene (target <= 30 s) and a 1,000,000-triangle one (completes; time and
// memory reported). Every case reports elements, links, rays and memory.
//
//   radiosity_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
//   radiosity_bench --benchmark_filter=Million   (one run, slow)
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "core/geometry/scene_geometry.h"
#include "core/radiosity/radiosity_renderer.h"
#include "core/scene/look_at.h"
#include "core/scene/primitives.h"
#include "core/scene/scene_io.h"

namespace illum {
namespace {

Scene cornell_box() { return read_scene_file(std::string(ILLUM_SOURCE_DIR) + "/tests/scenes/cornell_box.json"); }

void report(benchmark::State& state, const RadiosityStats& st) {
  state.counters["elements"] = static_cast<double>(st.mesh.elements);
  state.counters["leaves"] = static_cast<double>(st.mesh.leaves);
  state.counters["links"] = static_cast<double>(st.mesh.links);
  state.counters["rays"] = static_cast<double>(st.mesh.rays + st.lamp_rays + st.render_rays);
  state.counters["memory_MB"] = static_cast<double>(st.memory_bytes) / (1024.0 * 1024.0);
  state.counters["iterations"] = st.solve.iterations;
  state.counters["error_bound"] = st.solve.error_bound;
}

// Scene file to image: geometry, meshing, links, solve and a 256 x 256 render.
void BM_CornellBoxEndToEnd(benchmark::State& state) {
  const Scene scene = cornell_box();
  RadiosityStats last;
  for (auto _ : state) {
    const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
    RadiosityRenderer renderer;
    Progress progress;
    Image image = renderer.render(scene, geometry, progress);
    benchmark::DoNotOptimize(image.pixels.data());
    last = renderer.stats();
  }
  report(state, last);
}
BENCHMARK(BM_CornellBoxEndToEnd)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

// An artist's kd edit: the links stay, the solve restarts from the last
// solution; no ray is cast.
void BM_CornellBoxResolveAfterKdChange(benchmark::State& state) {
  Scene scene = cornell_box();
  const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
  RadiosityRenderer renderer;
  Progress progress;
  renderer.solve(scene, geometry, progress);
  const std::uint64_t rays = renderer.stats().mesh.rays + renderer.stats().lamp_rays;
  int k = 0;
  for (auto _ : state) {
    scene.materials[0].kd = (++k & 1) ? Rgb(0.6f) : Rgb(0.73f);
    renderer.invalidate(SceneChange::materials);
    renderer.solve(scene, geometry, progress);
  }
  if (renderer.stats().remeshed || renderer.stats().relit ||
      renderer.stats().mesh.rays + renderer.stats().lamp_rays != rays)
    state.SkipWithError("the re-solve cast rays");
  report(state, renderer.stats());
  state.counters["rays"] = 0;
}
BENCHMARK(BM_CornellBoxResolveAfterKdChange)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

// The Cornell box with a 5 x 5 grid of tessellated spheres on its floor.
Scene spheres_in_the_box(int segments, int rings) {
  Scene s = cornell_box();
  const Mesh sphere = make_uv_sphere(segments, rings, 30.0f);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) {
      Object o;
      o.name = "sphere_" + std::to_string(i) + "_" + std::to_string(j);
      o.materials = {0};
      o.mesh = sphere;
      o.world_from_object = glm::mat4(1.0f);
      o.world_from_object[3] = glm::vec4(90.0f + 95.0f * i, 30.0f, 80.0f + 95.0f * j, 1.0f);
      s.objects.push_back(std::move(o));
    }
  return s;
}

void run_big(benchmark::State& state, int segments, int rings) {
  const Scene scene = spheres_in_the_box(segments, rings);
  RadiosityStats last;
  std::size_t triangles = 0;
  for (auto _ : state) {
    const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
    triangles = geometry.triangles.size();
    RadiosityRenderer renderer;
    Progress progress;
    Image image = renderer.render(scene, geometry, progress);
    benchmark::DoNotOptimize(image.pixels.data());
    last = renderer.stats();
  }
  report(state, last);
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["mesh_s"] = last.mesh_seconds;
  state.counters["solve_s"] = last.solve_seconds;
}

// 25 spheres of 64 x 32 (about 100,000 triangles in all).
void BM_HundredThousandTriangles(benchmark::State& state) { run_big(state, 64, 32); }
BENCHMARK(BM_HundredThousandTriangles)->Unit(benchmark::kSecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(1);

// 25 spheres of 200 x 100 (about 1,000,000 triangles).
void BM_MillionTriangles(benchmark::State& state) { run_big(state, 200, 100); }
BENCHMARK(BM_MillionTriangles)->Unit(benchmark::kSecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(1);

}  // namespace
}  // namespace illum

BENCHMARK_MAIN();
