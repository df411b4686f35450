#pragma once
// The regular supersampling grid shared by the rasterizer and the ray tracer.
#include <cmath>

namespace illum {

// `samples` per pixel as an nx x ny grid with nx * ny == samples exactly: ny
// is the largest divisor of samples not above its square root (4 -> 2x2,
// 8 -> 4x2, 2 -> 2x1, 9 -> 3x3). Sample (i, j) of pixel (x, y) sits at
// (x + (i + 0.5)/nx, y + (j + 0.5)/ny).
struct SampleGrid {
  int nx = 1, ny = 1;

  explicit SampleGrid(int samples) {
    int best = 1;
    for (int d = 1; d * d <= samples; ++d)
      if (samples % d == 0) best = d;
    ny = best;
    nx = samples / best;
  }
  int count() const { return nx * ny; }
  float offset_x(int i) const { return (static_cast<float>(i) + 0.5f) / static_cast<float>(nx); }
  float offset_y(int j) const { return (static_cast<float>(j) + 0.5f) / static_cast<float>(ny); }
};

}  // namespace illum
