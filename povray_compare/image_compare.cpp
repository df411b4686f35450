#include "povray_compare/image_compare.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/util/error.h"

namespace illum::pov {
namespace {

float pixel_diff(const glm::vec4& a, const glm::vec4& b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

void check_same_size(const Image& a, const Image& b, const char* what) {
  if (a.width != b.width || a.height != b.height)
    throw Error(Status::invalid_argument, what,
                "images differ in size: " + std::to_string(a.width) + "x" + std::to_string(a.height) + " and " +
                    std::to_string(b.width) + "x" + std::to_string(b.height));
}

}  // namespace

Image read_povray_png(const std::filesystem::path& path) {
  ImageReadOptions raw;
  raw.decode_srgb = false;
  Image image = read_image(path, raw);
  for (glm::vec4& p : image.pixels) p.a = 1.0f;
  return image;
}

Image box_downsample(const Image& image, int nx, int ny) {
  if (nx == 1 && ny == 1) return image;
  Image out(image.width / nx, image.height / ny);
  const float inv = 1.0f / static_cast<float>(nx * ny);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      glm::vec4 sum(0.0f);
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) sum += image.at(x * nx + i, y * ny + j);
      out.at(x, y) = sum * inv;
    }
  return out;
}

std::vector<std::uint8_t> silhouette_mask(const Image& ours, const Image& id_pass) {
  check_same_size(ours, id_pass, "silhouette mask");
  const int w = ours.width, h = ours.height;
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h, 0);
  constexpr float kIdStep = 1.0f / 256.0f, kAlphaStep = 1e-3f;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float a = ours.at(x, y).a;
      bool edge = a > kAlphaStep && a < 1.0f - kAlphaStep;
      for (int dy = -1; dy <= 1 && !edge; ++dy)
        for (int dx = -1; dx <= 1 && !edge; ++dx) {
          const int qx = x + dx, qy = y + dy;
          if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
          edge = std::abs(ours.at(qx, qy).a - a) > kAlphaStep ||
                 pixel_diff(id_pass.at(qx, qy), id_pass.at(x, y)) > kIdStep;
        }
      mask[static_cast<std::size_t>(y) * w + x] = edge ? 1 : 0;
    }
  return mask;
}

ComparisonMetrics compare_images(const Image& ours, const Image& theirs, const std::vector<std::uint8_t>& mask,
                                 double tolerance, double hard_limit) {
  check_same_size(ours, theirs, "compare");
  ComparisonMetrics m;
  m.width = ours.width;
  m.height = ours.height;
  m.pixels = ours.pixels.size();
  m.tolerance = tolerance;
  m.hard_limit = hard_limit;
  double sum = 0.0, signed_sum = 0.0;
  for (std::size_t i = 0; i < m.pixels; ++i) {
    const double d = pixel_diff(ours.pixels[i], theirs.pixels[i]);
    if (d > 1.0 / 255.0) ++m.all_over_1;
    if (d > 5.0 / 255.0) ++m.all_over_5;
    if (!mask.empty() && mask[i]) {
      ++m.silhouette_pixels;
      continue;
    }
    ++m.compared_pixels;
    sum += d;
    const glm::vec4 s = ours.pixels[i] - theirs.pixels[i];
    signed_sum += (s.r + s.g + s.b) / 3.0;
    if (d > 1.0 / 255.0) ++m.over_1;
    if (d > 5.0 / 255.0) ++m.over_5;
    if (d > tolerance) ++m.over_tolerance;
    if (d > hard_limit) ++m.over_hard_limit;
    if (d > m.max_diff) {
      m.max_diff = d;
      m.max_x = static_cast<int>(i % ours.width);
      m.max_y = static_cast<int>(i / ours.width);
    }
  }
  if (m.compared_pixels > 0) {
    const double n = static_cast<double>(m.compared_pixels);
    m.mean_abs_diff = sum / n;
    m.mean_signed_diff = signed_sum / n;
    m.fraction_over_1 = static_cast<double>(m.over_1) / n;
    m.fraction_over_5 = static_cast<double>(m.over_5) / n;
    m.fraction_over_tolerance = static_cast<double>(m.over_tolerance) / n;
  }
  const ImageDifference all = image_difference(ours, theirs, "comparison");
  m.all_mean_error = all.mean_error;
  m.all_rms_error = all.rms_error;
  m.all_psnr = all.psnr;
  m.all_max_error = all.max_error;
  return m;
}

glm::vec3 heat_colour(double diff, double full_scale) {
  struct Stop {
    double at;
    glm::vec3 colour;
  };
  // Positions in units of full_scale / 8 so that the default puts 1/255 and
  // 5/255 (the thresholds of exact scenes) at visible steps.
  static const Stop stops[] = {{0.0, {0.02f, 0.02f, 0.05f}}, {1.0, {0.22f, 0.06f, 0.45f}},
                               {3.0, {0.78f, 0.16f, 0.32f}}, {5.0, {1.0f, 0.55f, 0.05f}},
                               {8.0, {1.0f, 1.0f, 0.7f}}};
  const double t = std::clamp(diff / full_scale * 8.0, 0.0, 8.0);
  for (std::size_t i = 1; i < std::size(stops); ++i)
    if (t <= stops[i].at) {
      const float f = static_cast<float>((t - stops[i - 1].at) / (stops[i].at - stops[i - 1].at));
      return glm::mix(stops[i - 1].colour, stops[i].colour, f);
    }
  return stops[std::size(stops) - 1].colour;
}

Image heat_map(const Image& ours, const Image& theirs, const std::vector<std::uint8_t>& mask, double full_scale) {
  check_same_size(ours, theirs, "heat map");
  Image out(ours.width, ours.height);
  const glm::vec3 slate(0.32f, 0.38f, 0.45f);
  for (std::size_t i = 0; i < out.pixels.size(); ++i) {
    glm::vec3 c = heat_colour(pixel_diff(ours.pixels[i], theirs.pixels[i]), full_scale);
    if (!mask.empty() && mask[i]) c = glm::mix(c, slate, 0.75f);
    out.pixels[i] = glm::vec4(c, 1.0f);
  }
  return out;
}

}  // namespace illum::pov
