#include "povray_compare/thresholds.h"

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/util/error.h"
#include "povray_compare/pov_text.h"

namespace illum::pov {
namespace {

using nlohmann::json;

double number_in(const json& v, const std::string& where, double lo, double hi) {
  if (!v.is_number()) throw Error(Status::parse_error, where, "must be a number");
  const double x = v.get<double>();
  if (!(x >= lo && x <= hi))
    throw Error(Status::parse_error, where, "must be in [" + number(lo) + ", " + number(hi) + "]");
  return x;
}

void apply(const json& entry, const std::string& where, Thresholds& t) {
  if (!entry.is_object()) throw Error(Status::parse_error, where, "must be an object");
  for (const auto& [key, v] : entry.items()) {
    const std::string at = where + "." + key;
    if (key == "kind") {
      if (!v.is_string() || (v != "exact" && v != "approximate"))
        throw Error(Status::parse_error, at, "must be \"exact\" or \"approximate\"");
      t.kind = v.get<std::string>();
    } else if (key == "tolerance_255") {
      t.tolerance_255 = number_in(v, at, 0.0, 255.0);
    } else if (key == "max_fraction_over_tolerance") {
      t.max_fraction_over_tolerance = number_in(v, at, 0.0, 1.0);
    } else if (key == "hard_limit_255") {
      t.hard_limit_255 = number_in(v, at, 0.0, 255.0);
    } else if (key == "max_pixels_over_hard_limit") {
      if (!v.is_number_unsigned()) throw Error(Status::parse_error, at, "must be a whole number >= 0");
      t.max_pixels_over_hard_limit = v.get<std::size_t>();
    } else if (key == "max_mean_abs_diff") {
      t.max_mean_abs_diff = number_in(v, at, 0.0, 1.0);
    } else if (key == "why") {
      if (!v.is_string()) throw Error(Status::parse_error, at, "must be a string");
      t.why = v.get<std::string>();
    } else {
      throw Error(Status::parse_error, at, "unknown key");
    }
  }
  if (t.hard_limit_255 < t.tolerance_255)
    throw Error(Status::parse_error, where + ".hard_limit_255", "must not be below tolerance_255");
}

}  // namespace

Thresholds read_thresholds(const std::filesystem::path& file, const std::string& scene_stem) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(Status::io_error, file.string(), "cannot read the thresholds file");
  std::stringstream text;
  text << in.rdbuf();
  json root;
  try {
    root = json::parse(text.str());
  } catch (const json::parse_error& e) {
    throw Error(Status::parse_error, file.string(), std::string("not valid JSON: ") + e.what());
  }
  const std::string name = file.filename().string();
  if (!root.is_object()) throw Error(Status::parse_error, name, "must be a JSON object");
  for (const auto& [key, v] : root.items())
    if (key != "default" && key != "scenes" && key.rfind("x_", 0) != 0)
      throw Error(Status::parse_error, name + ": " + key, "unknown key (expected \"default\" and \"scenes\")");
  Thresholds t;
  if (root.contains("default")) apply(root["default"], name + ": default", t);
  if (root.contains("scenes")) {
    const json& scenes = root["scenes"];
    if (!scenes.is_object()) throw Error(Status::parse_error, name + ": scenes", "must be an object");
    if (scenes.contains(scene_stem)) apply(scenes[scene_stem], name + ": scenes." + scene_stem, t);
  }
  return t;
}

Verdict judge(const ComparisonMetrics& m, const Thresholds& t, std::size_t approximations) {
  Verdict v;
  auto check = [&](std::string name, double value, double limit) {
    const bool pass = value <= limit;
    v.checks.push_back({std::move(name), value, limit, pass});
    v.pass = v.pass && pass;
  };
  check("fraction of pixels over " + number(t.tolerance_255) + "/255", m.fraction_over_tolerance,
        t.max_fraction_over_tolerance);
  check("pixels over " + number(t.hard_limit_255) + "/255", static_cast<double>(m.over_hard_limit),
        static_cast<double>(t.max_pixels_over_hard_limit));
  if (t.max_mean_abs_diff) check("mean difference", m.mean_abs_diff, *t.max_mean_abs_diff);
  if (t.kind == "exact") check("approximations in the export", static_cast<double>(approximations), 0.0);
  return v;
}

}  // namespace illum::pov
