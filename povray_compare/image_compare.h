#pragma once
// Comparing our image with POV-Ray's: per-pixel differences (the largest of
// the three channel differences, in [0,1] linear units), counted away from
// silhouettes, and a heat map of them.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/image/image.h"

namespace illum::pov {

// POV-Ray's output with File_Gamma=1.0: the stored 16-bit values / 65535,
// no transfer function (read_image would decode a PNG without colour-space
// metadata as sRGB). Alpha is 1. Throws Error(io_error) naming the file.
Image read_povray_png(const std::filesystem::path& path);

// The mean of each nx x ny block: POV-Ray's supersampled image brought to
// our resolution (SdlExport::samples_x/y).
Image box_downsample(const Image& image, int nx, int ny);

// 1 where a pixel's 3x3 neighbourhood sees a discontinuity, else 0: our
// coverage (alpha) changes or is fractional, or the id pass (flat colours per
// object and material, see Pass::id) changes by more than 1/256. Such pixels
// depend on which side of an edge a sample falls, where two correct
// renderers differ. Both images must have the same size.
std::vector<std::uint8_t> silhouette_mask(const Image& ours, const Image& id_pass);

struct ComparisonMetrics {
  int width = 0, height = 0;
  std::size_t pixels = 0;
  std::size_t silhouette_pixels = 0;  // excluded from the counts below
  std::size_t compared_pixels = 0;
  // Away from silhouettes; the difference of a pixel is max_c |a_c - b_c|.
  std::size_t over_1 = 0, over_5 = 0;  // pixels differing by > 1/255, > 5/255
  double fraction_over_1 = 0.0, fraction_over_5 = 0.0;  // of compared_pixels
  double tolerance = 1.0 / 255.0;      // the scene's own levels (thresholds)
  double hard_limit = 5.0 / 255.0;
  std::size_t over_tolerance = 0, over_hard_limit = 0;
  double fraction_over_tolerance = 0.0;
  double max_diff = 0.0;  // largest difference away from silhouettes
  int max_x = -1, max_y = -1;
  double mean_abs_diff = 0.0;  // mean of the per-pixel differences, away from silhouettes
  double mean_signed_diff = 0.0;  // mean of (ours - POV-Ray) over channels: a bias shows here
  // The whole image, silhouettes included (OpenImageIO's ImageBufAlgo::compare
  // over RGB): mean and RMS channel error, PSNR in dB, pixels over 1/255 and 5/255.
  double all_mean_error = 0.0, all_rms_error = 0.0, all_psnr = 0.0, all_max_error = 0.0;
  std::size_t all_over_1 = 0, all_over_5 = 0;
};

// `mask` from silhouette_mask (empty: nothing excluded); `tolerance` and
// `hard_limit` in linear units for over_tolerance and over_hard_limit.
// Throws Error(invalid_argument) when the sizes differ.
ComparisonMetrics compare_images(const Image& ours, const Image& theirs, const std::vector<std::uint8_t>& mask,
                                 double tolerance = 1.0 / 255.0, double hard_limit = 5.0 / 255.0);

// The differences as colours, for people: black below 1/255 through purple
// and red to yellow at `full_scale` and above; silhouette pixels greyed out.
// Display values (write it with PngEncoding::linear).
Image heat_map(const Image& ours, const Image& theirs, const std::vector<std::uint8_t>& mask,
               double full_scale = 8.0 / 255.0);

// The colour heat_map gives a difference (for the report's legend).
glm::vec3 heat_colour(double diff, double full_scale = 8.0 / 255.0);

}  // namespace illum::pov
