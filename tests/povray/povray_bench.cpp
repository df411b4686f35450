// Illum against POV-Ray 3.7 on a large mesh: the time from the scene file to
// the finished image for each, scene parsing included. Illum: read_scene_file
// + Session::render. POV-Ray: read_scene_file + the SDL export + the POV-Ray
// process (which parses the SDL mesh2 and renders). Not run by ctest:
//   povray_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "core/scene/primitives.h"
#include "core/geometry/scene_geometry.h"
#include "core/render/session.h"
#include "core/scene/look_at.h"
#include "core/scene/scene_io.h"
#include "povray_compare/pov_runner.h"
#include "povray_compare/sdl_writer.h"

namespace {

namespace fs = std::filesystem;
using namespace illum;

// A sphere of segments x segments/2 quads (about segments^2 triangles) on a
// floor, one point light, 640x480; written once as a scene file with its
// arrays in a binary buffer, as the Blender add-on writes large meshes.
const fs::path& large_mesh_scene(int segments, illum::Method method) {
  static std::map<std::pair<int, int>, fs::path> files;
  auto& path = files[{segments, static_cast<int>(method)}];
  if (!path.empty()) return path;
  const fs::path dir = fs::temp_directory_path() / ("illum_povray_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  path = dir / ("sphere_" + std::to_string(segments) + "_" + method_name(method) + ".json");
  Scene scene;
  scene.camera.world_from_camera = look_at_matrix({0.0f, -4.0f, 1.5f}, {0.0f, 0.0f, 0.3f}, {0.0f, 0.0f, 1.0f});
  scene.camera.width = 640;
  scene.camera.height = 480;
  scene.ambient = Rgb(0.1f);
  Material m;
  m.name = "plastic";
  m.kd = {0.7f, 0.2f, 0.2f};
  m.ks = Rgb(0.5f);
  m.n = 30.0f;
  scene.materials = {m};
  Light l;
  l.kind = PointLight{{2.0f, -3.0f, 4.0f}};
  scene.lights = {l};
  Object sphere;
  sphere.name = "sphere";
  sphere.materials = {0};
  sphere.mesh = make_uv_sphere(segments, segments / 2, 1.0f);
  scene.objects = {sphere};
  scene.render.method = method;
  scene.render.shading = Shading::phong;
  SceneWriteOptions options;
  options.binary_buffers = true;
  write_scene_file(scene, path, options);
  return path;
}

void BM_Illum(benchmark::State& state, Method method) {
  const fs::path& file = large_mesh_scene(static_cast<int>(state.range(0)), method);
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    Session session(read_scene_file(file));
    Progress progress;
    benchmark::DoNotOptimize(session.render({}, progress));
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  state.counters["triangles"] = static_cast<double>(state.range(0) * state.range(0));
}

void BM_PovRay(benchmark::State& state, Method method) {
  const fs::path& file = large_mesh_scene(static_cast<int>(state.range(0)), method);
  const fs::path dir = file.parent_path() / (file.stem().string() + "_pov");
  fs::create_directories(dir);
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const Scene scene = read_scene_file(file);
    const SceneGeometry geometry = build_scene_geometry(scene, scene.render.normal_weighting);
    const pov::SdlExport e = pov::export_scene(scene, geometry);
    std::ofstream(dir / "scene.pov", std::ios::binary) << e.sdl;
    std::ofstream(dir / "scene.ini", std::ios::binary) << e.ini;
    pov::RunOptions run;
    run.working_dir = dir;
    const pov::RunResult r = pov::run_povray(run);
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    state.counters["povray_parse_s"] = r.parse_seconds;
    state.counters["povray_trace_s"] = r.trace_seconds;
  }
  state.counters["triangles"] = static_cast<double>(state.range(0) * state.range(0));
}

// 1000 segments: about a million triangles.
BENCHMARK_CAPTURE(BM_Illum, raytrace, Method::raytrace)->Arg(1000)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_PovRay, raytrace, Method::raytrace)->Arg(1000)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_Illum, raster, Method::raster)->Arg(1000)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
