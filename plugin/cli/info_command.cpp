#include "info_command.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "cli_common.h"
#include "core/geometry/normals.h"
#include "core/scene/scene_io.h"
#include "core/util/parallel.h"

namespace illum::cli {
namespace {

struct InfoArgs {
  std::string scene;
  bool quiet = false;
};

// The triangles a render skips: the same test build_scene_geometry makes
// (is_degenerate on the object-space positions), without building the
// world-space geometry that `info` does not need (issue 17: that was most of
// its time). Chunks are counted in parallel and summed in order.
std::size_t count_degenerate_triangles(const Scene& scene, Progress& progress) {
  constexpr std::size_t kChunk = 1 << 16;
  struct Chunk {
    const Mesh* mesh;
    std::size_t begin, end;
    std::size_t uses;  // objects that show the mesh (a shared mesh's instances)
  };
  std::vector<Chunk> chunks;
  const auto add = [&](const Mesh& mesh, std::size_t uses) {
    for (std::size_t t = 0; t < mesh.triangles.size() && uses > 0; t += kChunk)
      chunks.push_back({&mesh, t, std::min(t + kChunk, mesh.triangles.size()), uses});
  };
  std::vector<std::size_t> instances(scene.meshes.size(), 0);
  for (const Object& object : scene.objects) {
    if (object.instance_of)
      ++instances[*object.instance_of];
    else
      add(object.mesh, 1);
  }
  // A shared mesh is read once and counted for each of its instances.
  for (std::size_t k = 0; k < scene.meshes.size(); ++k) add(scene.meshes[k].mesh, instances[k]);
  std::vector<std::size_t> counts(chunks.size(), 0);
  parallel_for(chunks.size(), 0, progress, [&](std::size_t i) {
    const Mesh& mesh = *chunks[i].mesh;
    std::size_t n = 0;
    for (std::size_t t = chunks[i].begin; t < chunks[i].end; ++t) {
      const glm::uvec3& tri = mesh.triangles[t];
      n += is_degenerate(mesh.positions[tri.x], mesh.positions[tri.y], mesh.positions[tri.z]) ? 1 : 0;
    }
    counts[i] = n * chunks[i].uses;
  });
  return std::accumulate(counts.begin(), counts.end(), std::size_t{0});
}

void run_info(const InfoArgs& a) {
  output().quiet = a.quiet;
  // read_scene_file validates everything a render would.
  const Scene scene = read_scene_file(a.scene);
  std::fputs(format_summary(summarize_scene(scene)).c_str(), stdout);
  Progress progress({}, interrupt_flag());
  const std::size_t degenerate = count_degenerate_triangles(scene, progress);
  if (degenerate > 0)
    print_warning(std::to_string(degenerate) + " degenerate (zero-area) triangle" + (degenerate == 1 ? "" : "s") +
                  " will be skipped when rendering");
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand("info", "Validate a scene file and print its summary");
  cmd->add_option("scene", args->scene, "Scene file (format version 1)")->required();
  cmd->add_flag("-q,--quiet", args->quiet, "No warnings");
  cmd->callback([args] { run_info(*args); });
}

}  // namespace illum::cli
