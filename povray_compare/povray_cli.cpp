#include "povray_compare/povray_cli.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "core/render/session.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"
#include "povray_compare/comparison.h"
#include "povray_compare/pov_runner.h"
#include "povray_compare/report_writer.h"

namespace {

namespace fs = std::filesystem;
using namespace illum;
using namespace illum::pov;

// Flags shared by both subcommands, kept as typed so messages name the flag.
struct CommonArgs {
  std::string method, model, shading;
  int samples = 0, width = 0, height = 0, threads = -1;
  bool strict = false, quiet = false;
};

void add_common(CLI::App* cmd, CommonArgs& a) {
  cmd->add_option("--method", a.method, "raster | raytrace | radiosity (default: the scene's)");
  cmd->add_option("--model", a.model, "phong | opengl (default: the scene's)");
  cmd->add_option("--shading", a.shading, "flat | gouraud | phong (default: the scene's)");
  // The limits of `illum render`'s flags; CLI11's message names the flag.
  cmd->add_option("--samples", a.samples, "Samples per pixel, >= 1 (default: the scene's)")
      ->check(CLI::Range(1, 65536));
  cmd->add_option("--width", a.width, "Image width in pixels (default: the camera's)")->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--height", a.height, "Image height in pixels (default: the camera's)")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--threads", a.threads, "Illum's worker threads, 0 = all cores (default: the scene's)")
      ->check(CLI::Range(0, 4096));
  cmd->add_flag("--strict", a.strict, "Refuse scenes POV-Ray cannot represent exactly instead of approximating");
  cmd->add_flag("-q,--quiet", a.quiet, "Print nothing but errors");
}

RenderOverrides overrides_of(const CommonArgs& a) {
  RenderOverrides o;
  if (!a.method.empty()) {
    o.method = method_from_name(a.method);
    if (!o.method)
      throw Error(Status::invalid_argument, "--method", "'" + a.method + "' is not one of raster, raytrace, radiosity");
  }
  if (!a.model.empty()) {
    o.model = model_from_name(a.model);
    if (!o.model) throw Error(Status::invalid_argument, "--model", "'" + a.model + "' is not one of phong, opengl");
  }
  if (!a.shading.empty()) {
    o.shading = shading_from_name(a.shading);
    if (!o.shading)
      throw Error(Status::invalid_argument, "--shading", "'" + a.shading + "' is not one of flat, gouraud, phong");
  }
  // 0 and -1 (threads) are "not given": given, they fail the flags' checks.
  if (a.samples != 0) o.samples = a.samples;
  if (a.width != 0) o.width = a.width;
  if (a.height != 0) o.height = a.height;
  if (a.threads >= 0) o.threads = a.threads;
  return o;
}

void warn(const CommonArgs& a, const std::string& message) {
  if (!a.quiet) std::fprintf(stderr, "illum: warning: %s\n", message.c_str());
}

void write_text(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush()) throw Error(Status::io_error, path.string(), "cannot write");
  }
  fs::rename(tmp, path);
}

constexpr const char* kComparablePasses =
    "emission, ambient, diffuse, specular, background (ray tracing, raster with Phong shading)";

struct PovArgs {
  CommonArgs common;
  std::string scene, output;
};

void run_pov(const PovArgs& a) {
  const fs::path out(a.output);
  if (out.extension() != ".pov") throw Error(Status::invalid_argument, "-o", "must name a .pov file");
  ExportOptions options;
  options.strict = a.common.strict;
  options.sdl_file = out.filename().string();
  options.image_file = out.stem().string() + ".png";
  fs::path ini = out;
  ini.replace_extension(".ini");
  const SdlExport e = export_scene_file(a.scene, overrides_of(a.common), options);
  write_text(out, e.sdl);
  write_text(ini, e.ini);
  for (const SdlExport::File& f : e.files)
    fs::copy_file(f.source, out.parent_path() / f.name, fs::copy_options::overwrite_existing);
  for (const Approximation& ap : e.approximations) warn(a.common, "approximated " + ap.where + ": " + ap.what);
  if (!a.common.quiet)
    std::fprintf(stderr, "illum: wrote %s and %s (render with: cd %s && povray %s)\n", out.string().c_str(),
                 ini.string().c_str(), out.parent_path().empty() ? "." : out.parent_path().string().c_str(),
                 ini.filename().string().c_str());
}

struct CompareArgs {
  CommonArgs common;
  std::string scene, output, suite, thresholds, povray, pass;
  double timeout = 3600.0;
};

CompareOptions options_of(const CompareArgs& a) {
  CompareOptions o;
  o.overrides = overrides_of(a.common);
  o.strict = a.common.strict;
  o.povray_binary = a.povray;
  o.thresholds_file = a.thresholds;
  o.timeout_seconds = a.timeout;
  if (!a.pass.empty()) {
    o.pass = pass_from_name(a.pass);
    if (!o.pass)
      throw Error(Status::invalid_argument, "--pass",
                  "'" + a.pass + "' is not a render pass; POV-Ray can hold these alone: " + kComparablePasses);
    if (!a.suite.empty()) throw Error(Status::invalid_argument, "--pass", "compares one scene file, not a --suite");
  }
  return o;
}

std::string summary(const ComparisonResult& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s: %s  %.3f%% > 1/255, %zu > 5/255, max %.2f/255; Illum %.3f s, POV-Ray %.3f s",
                r.scene_name.c_str(), !r.thresholds ? "compared" : (r.verdict.pass ? "PASS" : "FAIL"),
                100.0 * r.metrics.fraction_over_1, r.metrics.over_5, 255.0 * r.metrics.max_diff,
                r.timings.ours_total(), r.timings.povray_total());
  return buf;
}

std::string failed_checks(const ComparisonResult& r) {
  std::string s;
  for (const Check& c : r.verdict.checks)
    if (!c.pass) s += (s.empty() ? "" : "; ") + c.name + " is " + std::to_string(c.value) + ", limit " +
                      std::to_string(c.limit);
  return s;
}

void run_compare(const CompareArgs& a) {
  CompareOptions options = options_of(a);
  // Without POV-Ray there is nothing to compare with: say so before rendering.
  find_povray(options.povray_binary);
  const fs::path out(a.output);
  if (a.suite.empty()) {
    if (a.scene.empty()) throw Error(Status::invalid_argument, "compare", "give a scene file or --suite DIR");
    const ComparisonResult r = compare_scene(a.scene, out, options);
    write_report(r, out);
    for (const Approximation& ap : r.approximations) warn(a.common, "approximated " + ap.where + ": " + ap.what);
    if (!a.common.quiet)
      std::printf("%s%s\n  report: %s\n", summary(r).c_str(), r.pass.empty() ? "" : (" (" + r.pass + " pass)").c_str(),
                  (out / "report.html").c_str());
    if (r.thresholds && !r.verdict.pass)
      throw CLI::RuntimeError(r.scene_name + " differs from POV-Ray beyond its thresholds: " + failed_checks(r), 1);
    return;
  }
  if (!a.scene.empty()) throw Error(Status::invalid_argument, "--suite", "give either a scene file or --suite, not both");
  const fs::path dir(a.suite);
  if (!fs::is_directory(dir)) throw Error(Status::io_error, "--suite", "'" + a.suite + "' is not a folder");
  if (options.thresholds_file.empty() && fs::exists(dir / "thresholds.json"))
    options.thresholds_file = dir / "thresholds.json";
  std::vector<fs::path> scenes;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".json" && entry.path().filename() != "thresholds.json")
      scenes.push_back(entry.path());
  std::sort(scenes.begin(), scenes.end());
  if (scenes.empty()) throw Error(Status::invalid_argument, "--suite", "no *.json scene files in '" + a.suite + "'");
  fs::create_directories(out);
  std::vector<SuiteEntry> entries;
  std::size_t bad = 0;
  for (const fs::path& scene : scenes) {
    SuiteEntry entry;
    entry.name = scene.stem().string();
    // One scene's error must not hide the others' results: it is recorded
    // on the index page and makes the suite fail.
    try {
      ComparisonResult r = compare_scene(scene, out / entry.name, options);
      write_report(r, out / entry.name);
      if (!a.common.quiet) std::printf("%s\n", summary(r).c_str());
      if (r.thresholds && !r.verdict.pass) ++bad;
      entry.result = std::move(r);
    } catch (const Error& e) {
      entry.error = e.what();
      ++bad;
      std::fprintf(stderr, "illum: error: %s: %s\n", entry.name.c_str(), e.what());
    }
    entries.push_back(std::move(entry));
  }
  write_suite_index(entries, out);
  if (!a.common.quiet) std::printf("index: %s\n", (out / "index.html").c_str());
  if (bad > 0)
    throw CLI::RuntimeError(std::to_string(bad) + " of " + std::to_string(scenes.size()) +
                                " scenes failed (see " + (out / "index.html").string() + ")",
                            1);
}

}  // namespace

void add_povray_commands(CLI::App& app) {
  auto pov = std::make_shared<PovArgs>();
  CLI::App* p = app.add_subcommand("pov", "Export a scene as POV-Ray 3.7 SDL plus the ini file to render it with");
  p->add_option("scene", pov->scene, "Scene file (format version 1)")->required();
  p->add_option("-o,--output", pov->output, "The .pov file to write; the .ini goes beside it")->required();
  add_common(p, pov->common);
  p->callback([pov] { run_pov(*pov); });

  auto cmp = std::make_shared<CompareArgs>();
  CLI::App* c = app.add_subcommand(
      "compare", "Render a scene with Illum and with POV-Ray 3.7, compare, and write report.html/report.json");
  c->add_option("scene", cmp->scene, "Scene file (format version 1)");
  c->add_option("-o,--output", cmp->output, "Report folder (created if needed)")->required();
  c->add_option("--suite", cmp->suite, "Compare every *.json scene in this folder and write index.html");
  c->add_option("--thresholds", cmp->thresholds,
                "Per-scene limits (JSON); the comparison fails beyond them. --suite defaults to DIR/thresholds.json");
  c->add_option("--povray", cmp->povray, "The POV-Ray binary (default: $ILLUM_POVRAY, else povray on PATH)");
  c->add_option("--timeout", cmp->timeout, "Seconds POV-Ray may take per render (default 3600)");
  c->add_option("--pass", cmp->pass,
                std::string("Compare one render pass alone, POV-Ray rendering the scene with every other term "
                            "switched off: ") + kComparablePasses);
  add_common(c, cmp->common);
  c->callback([cmp] { run_compare(*cmp); });
}
