#pragma once
#include <CLI/CLI.hpp>

namespace illum::cli {

// `illum render [SCENE] -o OUT [flags]`: renders a scene file, or the default
// scene, to an image file.
void add_render_command(CLI::App& app);

// The exit status of a render whose radiosity solve stopped before its
// tolerance (after the core statuses 0-7): the image is written.
inline constexpr int kExitNotConverged = 8;

}  // namespace illum::cli
