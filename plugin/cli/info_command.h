#pragma once
#include <CLI/CLI.hpp>

namespace illum::cli {

// `illum info SCENE`: validates a scene file and prints its summary (objects,
// materials, lights, vertices, triangles, bounds) on stdout.
void add_info_command(CLI::App& app);

}  // namespace illum::cli
