#pragma once
// The report of a comparison: report.json (every figure, for scripts and
// tests) and report.html (both images side by side, the difference heat map,
// the metrics, the timings, the approximations) in the comparison's folder;
// and the index page of a suite.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "povray_compare/comparison.h"

namespace illum::pov {

// Writes report.json and report.html into `dir` (where compare_scene put the
// images). Throws Error(io_error).
void write_report(const ComparisonResult& result, const std::filesystem::path& dir);

// The JSON text of report.json.
std::string report_json(const ComparisonResult& result);

// One scene of a suite: its result, or the error that stopped it.
struct SuiteEntry {
  std::string name;     // the scene file's stem; its report is in <name>/
  std::optional<ComparisonResult> result;
  std::string error;    // set when result is empty
};

// Writes index.html and index.json into `dir`: one row per scene with its
// verdict, key figures and thumbnails, linking to <name>/report.html.
void write_suite_index(const std::vector<SuiteEntry>& entries, const std::filesystem::path& dir);

// Text made safe for HTML element content and attribute values.
std::string html_escape(const std::string& text);

}  // namespace illum::pov
