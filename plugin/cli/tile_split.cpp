#include "tile_split.h"

#include <vector>

#include "cli_values.h"
#include "core/util/error.h"

namespace illum::cli {

TileIndex parse_tile_index(const std::string& text, const std::string& flag) {
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos)
    throw Error(Status::invalid_argument, flag, "'" + text + "' is not of the form I/N (tile I of N, from 1)");
  TileIndex t;
  t.count = static_cast<int>(parse_integer(text.substr(slash + 1), flag + " (N)", 1, 1 << 16));
  t.index = static_cast<int>(parse_integer(text.substr(0, slash), flag + " (I)", 1, t.count));
  return t;
}

TileGrid tile_grid(int count) {
  TileGrid g;
  for (int r = 1; static_cast<long long>(r) * r <= count; ++r)
    if (count % r == 0) g.rows = r;
  g.columns = count / g.rows;
  return g;
}

PixelRegion tile_region(int width, int height, TileIndex tile, const std::string& flag) {
  const TileGrid g = tile_grid(tile.count);
  if (width < g.columns || height < g.rows)
    throw Error(Status::invalid_argument, flag,
                std::to_string(tile.count) + " tiles (" + std::to_string(g.columns) + " x " + std::to_string(g.rows) +
                    ") do not fit a " + std::to_string(width) + " x " + std::to_string(height) + " image");
  const int c = (tile.index - 1) % g.columns, r = (tile.index - 1) / g.columns;
  const auto edge = [](int size, int k, int n) { return static_cast<int>(static_cast<long long>(size) * k / n); };
  PixelRegion region;
  region.x = edge(width, c, g.columns);
  region.y = edge(height, r, g.rows);
  region.width = edge(width, c + 1, g.columns) - region.x;
  region.height = edge(height, r + 1, g.rows) - region.y;
  return region;
}

PixelRegion parse_region(const std::string& text, const std::string& flag) {
  std::vector<std::string> parts(1);
  for (char ch : text) {
    if (ch == ',')
      parts.emplace_back();
    else
      parts.back() += ch;
  }
  if (parts.size() != 4)
    throw Error(Status::invalid_argument, flag, "'" + text + "' is not X,Y,WIDTH,HEIGHT (pixels, from the top-left)");
  PixelRegion r;
  r.x = static_cast<int>(parse_integer(parts[0], flag + " (X)", 0, 1 << 20));
  r.y = static_cast<int>(parse_integer(parts[1], flag + " (Y)", 0, 1 << 20));
  r.width = static_cast<int>(parse_integer(parts[2], flag + " (WIDTH)", 1, 1 << 20));
  r.height = static_cast<int>(parse_integer(parts[3], flag + " (HEIGHT)", 1, 1 << 20));
  return r;
}

std::string describe_region(const PixelRegion& r) {
  return "columns " + std::to_string(r.x) + "-" + std::to_string(r.x + r.width - 1) + ", rows " +
         std::to_string(r.y) + "-" + std::to_string(r.y + r.height - 1);
}

}  // namespace illum::cli
