#pragma once
#include <CLI/CLI.hpp>

namespace illum::cli {

// `illum render [SCENE] -o OUT [flags]`: renders a scene file, or the default
// scene, to an image file.
void add_render_command(CLI::App& app);

}  // namespace illum::cli
