#include "info_command.h"

#include <cstdio>
#include <memory>
#include <string>

#include "cli_common.h"
#include "core/render/session.h"
#include "core/scene/scene_io.h"

namespace illum::cli {
namespace {

struct InfoArgs {
  std::string scene;
  bool quiet = false;
};

void run_info(const InfoArgs& a) {
  output().quiet = a.quiet;
  // read_scene_file validates everything a render would.
  Session session(read_scene_file(a.scene));
  std::fputs(format_summary(summarize_scene(session.scene())).c_str(), stdout);
  // Degenerate triangles are only found by building the world-space geometry.
  Progress progress({}, interrupt_flag());
  const std::size_t degenerate = session.geometry(&progress).degenerate_triangles;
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
