#pragma once
// How close POV-Ray's image must be to ours, per reference scene. The file
// (tests/scenes/thresholds.json) is a JSON object:
//   { "default": { ...limits... },
//     "scenes": { "<scene file stem>": { ...limits overriding the default... } } }
// with these limits (differences are per pixel, the largest channel
// difference, counted away from silhouettes):
//   "kind"                        "exact" or "approximate", for people
//   "tolerance_255"               a pixel differs when its difference exceeds this many 1/255ths (1)
//   "max_fraction_over_tolerance" at most this fraction of pixels differ (0.001)
//   "hard_limit_255"              no pixel may differ by more than this many 1/255ths ... (5)
//   "max_pixels_over_hard_limit"  ... except this many pixels (0)
//   "max_mean_abs_diff"           optional: bound on the mean difference, linear units
//   "why"                         optional: the reason for a looser limit
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "povray_compare/image_compare.h"

namespace illum::pov {

struct Thresholds {
  std::string kind = "exact";
  double tolerance_255 = 1.0;
  double max_fraction_over_tolerance = 0.001;
  double hard_limit_255 = 5.0;
  std::size_t max_pixels_over_hard_limit = 0;
  std::optional<double> max_mean_abs_diff;
  std::string why;
};

// The limits for `scene_stem`: "default" overridden by "scenes"[stem].
// Throws Error(parse_error, "<file>: scenes.<stem>.<key>", ...) for
// malformed files, unknown keys or values out of range.
Thresholds read_thresholds(const std::filesystem::path& file, const std::string& scene_stem);

struct Check {
  std::string name;  // e.g. "pixels over 1/255"
  double value = 0.0, limit = 0.0;
  bool pass = true;
};

struct Verdict {
  bool pass = true;
  std::vector<Check> checks;
};

// The metrics must have been computed with the thresholds' tolerance and
// hard limit (compare_images(..., tolerance_255/255, hard_limit_255/255)).
// An "exact" scene also fails when its export needed approximations.
Verdict judge(const ComparisonMetrics& metrics, const Thresholds& thresholds, std::size_t approximations);

}  // namespace illum::pov
