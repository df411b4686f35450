// Radiosity (issues 5 and 13): the Cornell box end to end (target <= 0.3 s),
// a re-solve after a kd change (target <= 5 ms, no rays), a bunny-sized
// object (69,192 triangles) in a room lit by a point lamp and a spotlight
// (target <= 20 s), a 100,000-triangle scene and a 1,000,000-triangle one
// (target <= 10 min; memory reported). Every case reports elements, links,
// rays and memory, and the wall seconds of each stage of the last run
// (mesh_s: patches, links; lamp_s: the leaves' direct light; solve_s;
// render_s: the image). ILLUM_BENCH_IMAGES=<folder> writes each case's
// image there as PNG, to look at, and EXR, to compare builds bit for bit
// (radiosity_bench.sh runs two builds interleaved).
//
// Measured 2026-12-18 on the 2 shared cores at load 7-20 (CPU time of all
// threads, medians of interleaved rounds of radiosity_bench.sh; wall time
// was 3-7x CPU under that load and is not a figure here):
//   where the time goes (perf, cd9c2fc): Cornell box ~88 % link
//     refinement (point_polygon_form_factor and its atan2 ~50 %), leaves'
//     light ~4 %, the display's emitter feelers ~3 %, image ~1 %; bunny
//     room ~90 % the cluster kernel of the link refinement;
//   the builder's bit-identical speed-ups (kernel memo per receiver point,
//     base polygons with their normal, facing sums in bvh order, and the
//     kernel zones not yet in the tree), same EXRs: Cornell box 2.04-2.08 ->
//     1.73-1.76 s, bunny room 29.8 -> 21.6 s, kd re-solve 7.7-8.8 ms
//     either way (the solver is untouched);
//   cd9c2fc -> 2e4fdf4 (those speed-ups without the zones, plus the
//     refinement along the emitters' shadows: 14.9k -> 24.2k leaves):
//     Cornell box 2.06 -> 2.36 s, kd re-solve 7.7 -> 10.1 ms, bunny room
//     (no emitters: the same EXR) 28.5 -> 22.4 s (wall 83 -> 64 s at load 7).
//   1,000,000 triangles (990,032; cd9c2fc + the memo, base polygons and
//     facing sums, one run under /usr/bin/time -v at load 12-20): 976 s CPU,
//     3702 s wall (26 % of a core on average), peak RSS 852 MiB (stats'
//     memory_MB 331), 1.13M elements, 568k leaves, 4.43M links, 101M rays.
// Measured 2026-12-25, the same way at load 11-16 (5d1a986 against the
// point-polygon factor of 25f7cb3 and the solver of 6086b39; the tree also
// held 3655ab0, which builds the same mesh; then ee5c031's float gather):
//   point_polygon_form_factor 113 -> 51.5 ns per point factor (libm's atan2,
//     which saves and restores the rounding mode per call, replaced by a
//     branchless arctangent two edges at a time; the same sums);
//   Cornell box 1641 -> 1095 ms (0.668x), bunny room 13979 -> 12209 ms
//     (0.873x), both the same EXR bit for bit; kd re-solve 5.60 -> 5.61 ms
//     (6086b39, within the noise), then 5.74 -> 5.40 ms (ee5c031, a later
//     tree: 67fc833's mesh, 183.8k links);
//   where the Cornell box's time goes now (callgrind, instructions of one
//     run, both threads, 11.9 G): push_scale (the leaves' own factors,
//     Builder::scale_pushes) 55 %, the link refinement 25 %, the leaves'
//     light 12 %, the image 6 %; 8.5 M point-polygon factors per render.
// Measured 2026-12-25 later, the same way at load 7-10 (57d7396 against
// 57d7396 + radiosity_mesh.cpp's interpolated push_scale: most leaves take
// their ancestors' kernels from a quadratic interpolant over the ancestor
// instead of integrating their own; the same mesh: 33,007 elements, 24,229
// leaves, 199,718 links, 2.64 M rays, 6.1 MB):
//   Cornell box 1097 -> 929 ms CPU (0.847x, 5 rounds), wall 2198 -> 1924
//     ms; the EXR moves by at most 2.7e-4 (RMS 1.3e-5); kd re-solve 5.29 ->
//     5.33 ms (untouched, the noise); bunny room 10626 -> 10527 ms CPU
//     (0.991x, 2 rounds of 1: its time is the refinement's cluster kernel);
//   callgrind of the Cornell box: 11.93 -> 10.29 G instructions, push_scale
//     6.53 -> 4.89 G (leaves integrating their own kernel 2.5 M -> 0.6 M of
//     2.9 M leaf-link pairs), link refinement 2.99 G, leaves' light 1.40 G
//     (EmitterLight::polygon_irradiance 1.37 G), image 0.66 G;
//   1,000,000 triangles (990,032; one run of each build under
//     /usr/bin/time -v at load 8-10, not interleaved): 57d7396 89.7 s CPU,
//     156 s wall, peak RSS 943 MiB; with the change (before its leaf means
//     took closed form: the same sums) 82.0 s CPU, 271 s wall (a busier
//     spell), peak RSS 916 MiB; both 1.15 M elements, 582k leaves, 3.81 M
//     links, 64.2 M rays, stats' memory_MB 329, 44 sweeps and an error
//     bound of inf (||M||_inf >= 1 on this scene: the same before and
//     after, worth its own look).
// Targets: the bunny room's 20 s is met (10.5 s CPU), and the 1M scene's
// 10 min (82-90 s CPU, 2.6-4.5 min wall); the Cornell box's 0.3 s is not
// (0.93 s CPU), nor quite the re-solve's 5 ms at this load (5.3 ms CPU).
//
//   radiosity_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
//   radiosity_bench --benchmark_filter=Million   (one run, slow)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include "core/geometry/scene_geometry.h"
#include "core/radiosity/radiosity_renderer.h"
#include "core/scene/look_at.h"
#include "core/scene/primitives.h"
#include "core/scene/scene_io.h"
#include "core/image/image.h"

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
  // Wall seconds of each stage of the last run (RadiosityStats): where the
  // time goes without a profiler.
  state.counters["mesh_s"] = st.mesh_seconds;
  state.counters["lamp_s"] = st.lamp_seconds;
  state.counters["solve_s"] = st.solve_seconds;
  state.counters["render_s"] = st.render_seconds;
  state.counters["render_feelers"] = static_cast<double>(st.render_feelers);
}

void save(const char* name, const Image& image) {
  const char* dir = std::getenv("ILLUM_BENCH_IMAGES");
  if (!dir || !*dir) return;
  write_image(std::string(dir) + "/" + name + ".png", image);
  write_image(std::string(dir) + "/" + name + ".exr", image);  // linear float: to compare two builds bit for bit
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
    save("cornell_box", image);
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

// A bunny-sized stand-in for the Stanford bunny (which is not shipped): a
// lumpy closed surface of 186 x 187 UV cells, 69,192 triangles as the
// bunny's 69,451, about 0.6 m tall, on the floor of a 4 x 3 x 4 m room
// with a point lamp under the ceiling and a spotlight on the object.
Scene bunny_room() {
  Scene s;
  s.camera.world_from_camera = look_at_matrix({2.0f, 1.5f, 3.8f}, {2.0f, 0.5f, 1.6f}, {0, 1, 0});
  s.camera.fov_y = 50.0f;
  s.camera.width = 512;
  s.camera.height = 384;
  s.render.method = Method::radiosity;
  Material wall, floor, bunny;
  wall.kd = Rgb(0.7f);
  floor.kd = Rgb(0.55f, 0.5f, 0.45f);
  bunny.kd = Rgb(0.8f, 0.75f, 0.6f);
  s.materials = {wall, floor, bunny};
  // Members named, not aggregate-initialized: Light has more fields than its
  // kind (-Wmissing-field-initializers).
  Light lamp;
  lamp.kind = PointLight{{2.0f, 2.8f, 2.0f}};
  lamp.color = Rgb(0.3f);
  Light spot;
  spot.kind = SpotLight{{0.6f, 2.6f, 3.0f}, glm::normalize(glm::vec3(1.4f, -2.4f, -1.4f)), 25.0f, 2.0f};
  spot.color = Rgb(0.6f);
  s.lights = {lamp, spot};
  // The room: six inward-facing quads.
  const glm::vec3 hi(4.0f, 3.0f, 4.0f);
  const auto quad = [&](const char* name, std::uint32_t material, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
    Object o;
    o.name = name;
    o.materials = {material};
    o.mesh.positions = {a, b, c, d};
    o.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    s.objects.push_back(std::move(o));
  };
  quad("floor", 1, {0, 0, 0}, {0, 0, hi.z}, {hi.x, 0, hi.z}, {hi.x, 0, 0});
  quad("ceiling", 0, {0, hi.y, 0}, {hi.x, hi.y, 0}, {hi.x, hi.y, hi.z}, {0, hi.y, hi.z});
  quad("back", 0, {0, 0, 0}, {hi.x, 0, 0}, {hi.x, hi.y, 0}, {0, hi.y, 0});
  quad("front", 0, {0, 0, hi.z}, {0, hi.y, hi.z}, {hi.x, hi.y, hi.z}, {hi.x, 0, hi.z});
  quad("left", 0, {0, 0, 0}, {0, hi.y, 0}, {0, hi.y, hi.z}, {0, 0, hi.z});
  quad("right", 0, {hi.x, 0, 0}, {hi.x, 0, hi.z}, {hi.x, hi.y, hi.z}, {hi.x, hi.y, 0});
  Object b;
  b.name = "bunny";
  b.materials = {2};
  b.mesh = make_uv_sphere(186, 187, 1.0f);
  for (glm::vec3& p : b.mesh.positions) {
    const float theta = std::acos(std::clamp(p.z, -1.0f, 1.0f)), phi = std::atan2(p.y, p.x);
    const float r = 0.3f * (1.0f + 0.25f * std::sin(3.0f * theta) * std::cos(2.0f * phi) +
                            0.08f * std::sin(7.0f * phi) * std::sin(5.0f * theta));
    p = glm::vec3(r * p.x, r * p.z, -r * p.y);  // a rotation taking z up to y up: the winding stays outward
  }
  b.mesh.normals.clear();
  b.world_from_object = glm::mat4(1.0f);
  b.world_from_object[3] = glm::vec4(2.0f, 0.3f, 1.6f, 1.0f);
  s.objects.push_back(std::move(b));
  return s;
}

// A large scene end to end, once: geometry, meshing, links, solve, image.
void run_scene(benchmark::State& state, const Scene& scene, const char* image_name) {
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
    save(image_name, image);
  }
  report(state, last);
  state.counters["triangles"] = static_cast<double>(triangles);
}

void BM_BunnyRoomEndToEnd(benchmark::State& state) { run_scene(state, bunny_room(), "bunny_room"); }
BENCHMARK(BM_BunnyRoomEndToEnd)->Unit(benchmark::kSecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(1);

void run_big(benchmark::State& state, int segments, int rings) {
  run_scene(state, spheres_in_the_box(segments, rings), ("spheres_" + std::to_string(segments)).c_str());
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
