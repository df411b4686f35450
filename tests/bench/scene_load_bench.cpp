// Scene loading from binary buffers. Target (issue 2): at least 10 million
// triangles per second. Each size writes one grid mesh (positions, triangles
// and per-vertex normals in a .bin beside the JSON) to a temporary folder and
// times read_scene_file on it; the `triangles/s` counter is the figure.
//   scene_load_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include "core/render/session.h"
#include "core/scene/scene_io.h"

namespace {

namespace fs = std::filesystem;

// A (k+1) x (k+1) vertex grid in the z = 0 plane: 2 k^2 triangles.
illum::Scene grid_scene(int k) {
  illum::Scene s;
  illum::Material m;
  m.name = "grey";
  s.materials = {m};
  illum::Object o;
  o.name = "grid";
  o.materials = {0};
  const int n = k + 1;
  o.mesh.positions.reserve(static_cast<std::size_t>(n) * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) o.mesh.positions.emplace_back(float(x) / float(k), float(y) / float(k), 0.0f);
  o.mesh.normals.assign(o.mesh.positions.size(), glm::vec3(0.0f, 0.0f, 1.0f));
  o.mesh.triangles.reserve(2ull * k * k);
  for (int y = 0; y < k; ++y)
    for (int x = 0; x < k; ++x) {
      const unsigned v = static_cast<unsigned>(y * n + x);
      o.mesh.triangles.emplace_back(v, v + 1, v + n);
      o.mesh.triangles.emplace_back(v + 1, v + n + 1, v + n);
    }
  s.objects.push_back(std::move(o));
  return s;
}

class BenchFolder {
 public:
  BenchFolder() : path_(fs::temp_directory_path() / ("illum_scene_load_bench_" + std::to_string(::getpid()))) {
    fs::create_directories(path_);
  }
  ~BenchFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  // The scene file of a k-grid, written on first use.
  const fs::path& scene(int k) {
    auto it = files_.find(k);
    if (it == files_.end()) {
      const fs::path file = path_ / ("grid" + std::to_string(k) + ".json");
      illum::write_scene_file(grid_scene(k), file, {.binary_buffers = true});
      it = files_.emplace(k, file).first;
    }
    return it->second;
  }

 private:
  fs::path path_;
  std::map<int, fs::path> files_;
};

BenchFolder& folder() {
  static BenchFolder f;
  return f;
}

void BM_ReadSceneFileBinary(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const fs::path& file = folder().scene(k);
  std::size_t triangles = 0;
  for (auto _ : state) {
    illum::Scene s = illum::read_scene_file(file);
    triangles = s.objects[0].mesh.triangles.size();
    benchmark::DoNotOptimize(s.objects[0].mesh.positions.data());
  }
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["triangles/s"] =
      benchmark::Counter(static_cast<double>(triangles), benchmark::Counter::kIsIterationInvariantRate);
}
// k = 708: 1,002,528 triangles; k = 2237: 10,008,338 triangles.
BENCHMARK(BM_ReadSceneFileBinary)->Arg(708)->Arg(2237)->Unit(benchmark::kMillisecond)->UseRealTime();

// What illum_load_scene and `illum render` do with a file: read it and hand
// it to a Session. /adopt:1 is today's path (the reader validates, the
// Session adopts the ValidScene); /adopt:0 turns it into a plain Scene first,
// so the Session validates it a second time, as every load did before
// issue 16's single validation. The difference is that second pass.
void BM_LoadSceneIntoSession(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const bool adopt = state.range(1) != 0;
  const fs::path& file = folder().scene(k);
  for (auto _ : state) {
    illum::ValidScene read = illum::read_scene_file(file);
    if (adopt) {
      illum::Session session(std::move(read));
      benchmark::DoNotOptimize(session.scene().objects.data());
    } else {
      illum::Session session(illum::Scene(std::move(read)));
      benchmark::DoNotOptimize(session.scene().objects.data());
    }
  }
  state.counters["triangles"] = 2.0 * k * k;
}
BENCHMARK(BM_LoadSceneIntoSession)
    ->ArgsProduct({{708}, {0, 1}})
    ->ArgNames({"k", "adopt"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_ParseSceneInline(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const std::string text = illum::scene_to_json(grid_scene(k));
  std::size_t triangles = 0;
  for (auto _ : state) {
    illum::Scene s = illum::parse_scene(text, ".");
    triangles = s.objects[0].mesh.triangles.size();
  }
  state.counters["triangles/s"] =
      benchmark::Counter(static_cast<double>(triangles), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MB/s"] = benchmark::Counter(static_cast<double>(text.size()) / 1e6,
                                              benchmark::Counter::kIsIterationInvariantRate);
}
// k = 224: 100,352 triangles as inline JSON arrays.
BENCHMARK(BM_ParseSceneInline)->Arg(224)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
