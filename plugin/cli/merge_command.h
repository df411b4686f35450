#pragma once
#include <CLI/CLI.hpp>

namespace illum::cli {

// `illum merge TILE... -o OUT`: puts the tiles written by `illum render
// --tile I/N` (or --region) back into the full image. Each tile file carries
// its place (the EXR data window inside the display window) and what render
// it belongs to; the merge fails, naming the file and pixels, when the tiles
// are of different images or renders, overlap, or leave pixels uncovered
// (a missing tile I/N is named with its rectangle).
void add_merge_command(CLI::App& app);

}  // namespace illum::cli
