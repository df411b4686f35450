#pragma once
// One comparison: a scene file rendered by this project (through Session)
// and by POV-Ray (through the SDL export), the images compared away from
// silhouettes, everything written to a report folder:
//   ours.png, povray.png   both renders for display (sRGB-encoded PNG)
//   ours_linear.png        ours with linear values (PngEncoding::linear)
//   povray_linear.png      POV-Ray's own output (linear, 16-bit)
//   diff.png               heat map of the differences (heat_map)
//   scene.pov, scene.ini   what POV-Ray rendered; scene_id.* its id pass
//   povray.log             POV-Ray's console output
// report.html and report.json are written by write_report (report_writer.h).
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/render/session.h"
#include "povray_compare/image_compare.h"
#include "povray_compare/sdl_writer.h"
#include "povray_compare/thresholds.h"

namespace illum::pov {

struct CompareOptions {
  RenderOverrides overrides;
  bool strict = false;        // refuse scenes POV-Ray cannot represent exactly
  std::string povray_binary;  // RunOptions::binary
  // Judge the result against this file's limits for the scene (by its file
  // stem); empty: report the figures without a verdict.
  std::filesystem::path thresholds_file;
  double timeout_seconds = 3600.0;
  // Compare this render pass alone (issue 15): ours from the pass buffer
  // (clamped to [0, 1] as the image is), POV-Ray's with every other term
  // switched off (ExportOptions::only). check_isolable refuses, before any
  // rendering, a pass POV-Ray cannot draw alone.
  std::optional<illum::Pass> pass;
};

// Seconds. Ours: reading the scene file, and Session::render (world-space
// geometry, acceleration structures and the render). POV-Ray's: writing
// the SDL, and the POV-Ray process from start to exit (its own parsing and
// start-up included), with the parse/trace split POV-Ray prints.
struct Timings {
  double ours_parse = 0.0, ours_render = 0.0;
  double sdl_export = 0.0, povray_process = 0.0;
  double povray_parse = -1.0, povray_bounding = -1.0, povray_radiosity = -1.0, povray_trace = -1.0;
  double ours_total() const { return ours_parse + ours_render; }
  double povray_total() const { return ours_parse + sdl_export + povray_process; }
};

struct ComparisonResult {
  std::string scene_name;  // the scene file's stem
  std::string scene_file;
  std::string method, model, shading;
  std::string pass;  // the pass compared alone; empty: the whole image
  int width = 0, height = 0, samples = 1, max_depth = 0;
  std::size_t objects = 0, triangles = 0, lights = 0;
  ComparisonMetrics metrics;
  Timings timings;
  std::vector<Approximation> approximations;
  std::vector<std::string> notes;
  std::optional<Thresholds> thresholds;
  Verdict verdict;  // pass when there are no thresholds
  std::string povray_version;
  // The difference diff.png shows at full brightness: 8/255, or 1.5 times
  // the scene's tolerance when that is larger (radiosity).
  double heat_full_scale = 8.0 / 255.0;
};

// Renders and compares; writes the images and POV-Ray files to `out_dir`
// (created if needed), not the report. Throws Error: the scene's own errors
// (JSON path) and the overrides' (as export_scene_file), unsupported under
// `strict`, POV-Ray's failure with its message.
ComparisonResult compare_scene(const std::filesystem::path& scene_file, const std::filesystem::path& out_dir,
                               const CompareOptions& options);

// The scene file with overrides applied, the SDL and ini for it: what
// `illum pov` writes. The file is validated once, by the reader, and the
// overrides by Session::adopt_overrides (Error names the override, or the
// scene's JSON path it makes invalid: "render.region").
SdlExport export_scene_file(const std::filesystem::path& scene_file, const RenderOverrides& overrides,
                            const ExportOptions& options);

}  // namespace illum::pov
