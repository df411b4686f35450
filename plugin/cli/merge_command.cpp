#include "merge_command.h"

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>


#include "cli_common.h"
#include "tile_split.h"
#include "core/image/image.h"
#include "core/util/error.h"

namespace illum::cli {
namespace {

struct MergeArgs {
  std::vector<std::string> tiles;
  std::string output;
  bool quiet = false;
};

// One tile file: where it lies and what it says it is.
struct TileFile {
  std::string path;
  PixelRegion region;
  int full_width = 0, full_height = 0;
  std::optional<TileIndex> tile;  // from illum:tile
  std::string render;             // illum:render
  Image pixels;                   // region.width x region.height
};

std::string quoted(const std::string& path) { return "'" + path + "'"; }

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw Error(Status::invalid_argument, quoted(path), what);
}

std::string attribute(const ImageFileInfo& info, const std::string& name) {
  for (const auto& [key, value] : info.attributes)
    if (key == name) return value;
  return {};
}

TileFile read_tile(const std::string& path) {
  ImageFileInfo info;
  TileFile t;
  t.path = path;
  t.pixels = read_image(path, {}, &info);
  t.region = PixelRegion{info.window.x, info.window.y, t.pixels.width, t.pixels.height};
  t.full_width = info.window.full_width;
  t.full_height = info.window.full_height;
  t.render = attribute(info, "illum:render");
  const std::string tile = attribute(info, "illum:tile");
  if (!tile.empty()) t.tile = parse_tile_index(tile, quoted(path) + " illum:tile");
  const std::size_t channels = info.channel_names.size();
  if (channels != 4 || info.channel_names[3] != "A")
    fail(path, "is not an RGBA image written by `illum render` (it has " + std::to_string(channels) + " channels)");
  if (t.region.x < 0 || t.region.y < 0 || t.region.x + t.region.width > t.full_width ||
      t.region.y + t.region.height > t.full_height)
    fail(path, "its pixels (" + describe_region(t.region) + ") lie outside its " + std::to_string(t.full_width) +
                   " x " + std::to_string(t.full_height) + " image");
  return t;
}

// Every tile belongs to the same image of the same render, and a tile I/N
// lies where the split puts it.
void check_consistent(const std::vector<TileFile>& tiles) {
  const TileFile& first = tiles.front();
  for (const TileFile& t : tiles) {
    if (t.full_width != first.full_width || t.full_height != first.full_height)
      fail(t.path, "belongs to a " + std::to_string(t.full_width) + " x " + std::to_string(t.full_height) +
                       " image, " + quoted(first.path) + " to a " + std::to_string(first.full_width) + " x " +
                       std::to_string(first.full_height) + " one");
    if (t.render != first.render)
      fail(t.path, "is of another render (" + (t.render.empty() ? "unknown" : t.render) + ") than " +
                       quoted(first.path) + " (" + (first.render.empty() ? "unknown" : first.render) + ")");
    if (t.tile.has_value() != first.tile.has_value() || (t.tile && t.tile->count != first.tile->count))
      fail(t.path, "is of another split (" + (t.tile ? "tile of " + std::to_string(t.tile->count) : "no tile") +
                       ") than " + quoted(first.path) +
                       " (" + (first.tile ? "tile of " + std::to_string(first.tile->count) : "no tile") + ")");
    if (t.tile && !(tile_region(t.full_width, t.full_height, *t.tile, t.path) == t.region))
      fail(t.path, "says it is tile " + std::to_string(t.tile->index) + "/" + std::to_string(t.tile->count) +
                       " but holds " + describe_region(t.region));
  }
}

// Names the first missing tile (by I/N when the tiles carry it, else by the
// first uncovered pixel).
[[noreturn]] void fail_missing(const std::vector<TileFile>& tiles, const std::vector<int>& owner, int width) {
  const TileFile& first = tiles.front();
  if (first.tile) {
    std::vector<bool> present(static_cast<std::size_t>(first.tile->count) + 1, false);
    for (const TileFile& t : tiles) present[static_cast<std::size_t>(t.tile->index)] = true;
    std::string missing;
    int count = 0;
    for (int i = 1; i <= first.tile->count; ++i)
      if (!present[static_cast<std::size_t>(i)]) {
        ++count;
        missing += (missing.empty() ? "" : "; ") + std::to_string(i) + "/" + std::to_string(first.tile->count) + " (" +
                   describe_region(tile_region(first.full_width, first.full_height, {i, first.tile->count}, "")) + ")";
      }
    throw Error(Status::invalid_argument, "tiles",
                std::string(count == 1 ? "tile " : "tiles ") + missing + (count == 1 ? " is" : " are") + " missing");
  }
  std::size_t i = 0;
  while (owner[i] >= 0) ++i;
  throw Error(Status::invalid_argument, "tiles",
              "pixel (" + std::to_string(i % width) + ", " + std::to_string(i / width) + ") of the " +
                  std::to_string(width) + " x " + std::to_string(first.full_height) + " image is in no tile");
}

// Copies the tiles into one image; overlap and gaps are errors.
Image assemble(const std::vector<TileFile>& tiles) {
  const int width = tiles.front().full_width, height = tiles.front().full_height;
  Image full(width, height, Image::Uninitialized{});
  std::vector<int> owner(static_cast<std::size_t>(width) * height, -1);
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    const TileFile& t = tiles[k];
    for (int y = 0; y < t.region.height; ++y)
      for (int x = 0; x < t.region.width; ++x) {
        const std::size_t i = static_cast<std::size_t>(t.region.y + y) * width + (t.region.x + x);
        if (owner[i] >= 0)
          fail(t.path, "overlaps " + quoted(tiles[static_cast<std::size_t>(owner[i])].path) + " at pixel (" +
                           std::to_string(t.region.x + x) + ", " + std::to_string(t.region.y + y) + ")");
        owner[i] = static_cast<int>(k);
        full.pixels[i] = t.pixels.at(x, y);
      }
  }
  for (int o : owner)
    if (o < 0) fail_missing(tiles, owner, width);
  return full;
}

void run_merge(const MergeArgs& a) {
  output().quiet = a.quiet;
  check_image_path(a.output);
  std::vector<TileFile> tiles;
  tiles.reserve(a.tiles.size());
  for (const std::string& path : a.tiles) tiles.push_back(read_tile(path));
  check_consistent(tiles);
  const Image full = assemble(tiles);
  write_image(a.output, full);
  if (!a.quiet)
    std::fprintf(stderr, "illum: wrote %s (%d x %d, from %zu tiles)\n", a.output.c_str(), full.width, full.height,
                 tiles.size());
}

}  // namespace

void add_merge_command(CLI::App& app) {
  auto args = std::make_shared<MergeArgs>();
  CLI::App* cmd = app.add_subcommand("merge", "Put the tiles of `illum render --tile I/N` back into one image");
  cmd->add_option("tiles", args->tiles, "Tile files (.exr), in any order")->required();
  cmd->add_option("-o,--output", args->output, "Output image: .exr (linear float) or .png (16-bit)")->required();
  cmd->add_flag("-q,--quiet", args->quiet, "No summary line");
  cmd->callback([args] { run_merge(*args); });
}

}  // namespace illum::cli
