#pragma once
// How `illum render --tile I/N` splits an image and how `illum merge` checks
// that tiles fit back together.
//
// The split is a grid of `columns x rows` = N cells, rows being the largest
// divisor of N not above sqrt(N) (4 -> 2 x 2, 6 -> 3 x 2, 8 -> 4 x 2, a prime
// N -> N columns x 1 row). Column c covers pixels [c W / columns,
// (c + 1) W / columns) (integer division), rows likewise; tiles are numbered
// 1..N row by row from the top-left. The rectangles depend only on the image
// size and N, so every process of a farm job computes the same ones.
#include <string>

#include "core/scene/scene.h"

namespace illum::cli {

struct TileIndex {
  int index = 1;  // 1-based
  int count = 1;
};

// "I/N" with 1 <= I <= N; Error names `flag`.
TileIndex parse_tile_index(const std::string& text, const std::string& flag);

struct TileGrid {
  int columns = 1, rows = 1;
};
TileGrid tile_grid(int count);

// The pixels of tile `tile` of a width x height image; Error (naming `flag`)
// when the image has fewer columns or rows of pixels than the grid.
PixelRegion tile_region(int width, int height, TileIndex tile, const std::string& flag);

// "X,Y,W,H" (pixels, top-left origin); Error names `flag`.
PixelRegion parse_region(const std::string& text, const std::string& flag);

// "columns 0-159, rows 0-119" for messages.
std::string describe_region(const PixelRegion& r);

}  // namespace illum::cli
