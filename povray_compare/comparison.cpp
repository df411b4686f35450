#include "povray_compare/comparison.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <regex>

#include "core/geometry/scene_geometry.h"
#include "core/image/image.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"
#include "povray_compare/pov_runner.h"

namespace illum::pov {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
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

std::string version_of(const std::string& log) {
  std::smatch m;
  if (std::regex_search(log, m, std::regex(R"(Ray Tracer Version ([0-9][^ \n]*))"))) return m[1].str();
  return "";
}

RunResult render_pass(const SdlExport& e, const ExportOptions& eo, const fs::path& dir, const std::string& ini,
                      const CompareOptions& options) {
  write_text(dir / eo.sdl_file, e.sdl);
  write_text(dir / ini, e.ini);
  for (const SdlExport::File& f : e.files) fs::copy_file(f.source, dir / f.name, fs::copy_options::overwrite_existing);
  RunOptions run;
  run.binary = options.povray_binary;
  run.working_dir = dir;
  run.ini_file = ini;
  run.timeout_seconds = options.timeout_seconds;
  return run_povray(run);
}

// Our render: the image, or with `pass` that pass's buffer as an image
// (clamped to [0, 1] as the display clamps the image; the image's alpha, its
// coverage, which the silhouette mask reads).
Image render_ours(Session& session, const std::optional<illum::Pass>& pass, Progress& progress) {
  if (!pass) return session.render({}, progress);
  RenderOverrides overrides;
  overrides.passes = PassSet{*pass};
  const RenderResult result = session.render_with_passes(overrides, progress);
  Image image = result.image;
  const PassBuffer& buffer = *result.passes.find(*pass);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) image.pixels[i][c] = std::clamp(buffer.values[3 * i + c], 0.0f, 1.0f);
  return image;
}

}  // namespace

SdlExport export_scene_file(const fs::path& scene_file, const RenderOverrides& overrides,
                            const ExportOptions& options) {
  // Validated once, by the reader; the overrides are checked by the
  // session's edit, without walking the meshes again (issue 16).
  Session session(read_scene_file(scene_file));
  session.adopt_overrides(overrides);
  // The geometry exactly as a render would build it (Session decides, e.g.
  // on camera-dependent normals).
  return export_scene(session.scene(), session.geometry(), options);
}

ComparisonResult compare_scene(const fs::path& scene_file, const fs::path& out_dir, const CompareOptions& options) {
  ComparisonResult r;
  r.scene_name = scene_file.stem().string();
  r.scene_file = scene_file.string();
  // Resolve POV-Ray first: without it there is nothing to compare with.
  find_povray(options.povray_binary);
  // Without a file a scene is judged by the default exact limits, the ones
  // the reference suite's "default" holds (issue 14: every comparison gets
  // a verdict).
  std::optional<Thresholds> thresholds = Thresholds{};
  if (!options.thresholds_file.empty()) {
    thresholds = read_thresholds(options.thresholds_file, r.scene_name);
  } else {
    thresholds->why = "the default exact limits (no --thresholds file given)";
  }

  auto start = Clock::now();
  // Validated once, by the reader; the overrides by the session's edit.
  Session session(read_scene_file(scene_file));
  r.timings.ours_parse = seconds_since(start);
  session.adopt_overrides(options.overrides);
  const Scene& scene = session.scene();
  r.method = method_name(scene.render.method);
  r.model = model_name(scene.render.model);
  r.shading = shading_name(scene.render.shading);
  r.width = scene.camera.width;
  r.height = scene.camera.height;
  r.samples = scene.render.samples;
  r.max_depth = scene.render.max_depth;
  r.objects = scene.objects.size();
  r.lights = scene.lights.size();
  if (options.pass) {
    check_isolable(scene, *options.pass);
    r.pass = pass_name(*options.pass);
  }

  fs::create_directories(out_dir);
  Progress progress;
  // The world-space geometry first (the render reuses it), so that a strict
  // export refuses the scene before the possibly long render.
  start = Clock::now();
  const double geometry_seconds = [&] {
    session.geometry(&progress);
    return seconds_since(start);
  }();
  r.triangles = session.geometry().triangles.size();

  ExportOptions beauty;
  beauty.strict = options.strict;
  beauty.sdl_file = "scene.pov";
  beauty.image_file = "povray_linear.png";
  beauty.only = options.pass;
  start = Clock::now();
  const SdlExport e = export_scene(scene, session.geometry(), beauty);
  r.timings.sdl_export = seconds_since(start);
  r.approximations = e.approximations;
  r.notes = e.notes;
  if (options.pass)
    r.notes.push_back("the " + r.pass + " pass alone: Illum's pass against POV-Ray with every other term switched off "
                      "in the SDL (ambient, diffuse, highlight, emission, reflection, transmission; the background "
                      "black unless it is the pass)");

  start = Clock::now();
  const Image ours = render_ours(session, options.pass, progress);
  r.timings.ours_render = geometry_seconds + seconds_since(start);

  const RunResult run = render_pass(e, beauty, out_dir, "scene.ini", options);
  write_text(out_dir / "povray.log", run.log);
  r.timings.povray_process = run.wall_seconds;
  r.timings.povray_parse = run.parse_seconds;
  r.timings.povray_bounding = run.bounding_seconds;
  r.timings.povray_radiosity = run.radiosity_seconds;
  r.timings.povray_trace = run.trace_seconds;
  r.povray_version = version_of(run.log);

  ExportOptions id = beauty;
  id.pass = pov::Pass::id;
  id.strict = false;
  id.only.reset();
  id.sdl_file = "scene_id.pov";
  id.image_file = "id_linear.png";
  render_pass(export_scene(scene, session.geometry(), id), id, out_dir, "scene_id.ini", options);

  const Image theirs = box_downsample(read_povray_png(out_dir / beauty.image_file), e.samples_x, e.samples_y);
  const Image id_image = read_povray_png(out_dir / id.image_file);
  if (theirs.width != ours.width || theirs.height != ours.height)
    throw Error(Status::internal, "compare",
                "POV-Ray's image is " + std::to_string(theirs.width) + "x" + std::to_string(theirs.height) +
                    ", ours " + std::to_string(ours.width) + "x" + std::to_string(ours.height));
  const std::vector<std::uint8_t> mask = silhouette_mask(ours, id_image);
  const Thresholds limits = thresholds.value_or(Thresholds{});
  r.metrics = compare_images(ours, theirs, mask, limits.tolerance_255 / 255.0, limits.hard_limit_255 / 255.0);
  if (thresholds) {
    r.thresholds = thresholds;
    r.verdict = judge(r.metrics, *thresholds, r.approximations.size());
  }

  ImageWriteOptions display;
  display.png_encoding = PngEncoding::srgb;
  ImageWriteOptions linear;
  linear.png_encoding = PngEncoding::linear;
  // Display copies are opaque: our alpha 0 marks the background, whose
  // colour is already in RGB, and would show as white in a browser.
  Image ours_opaque = ours;
  for (glm::vec4& p : ours_opaque.pixels) p.a = 1.0f;
  write_image(out_dir / "ours.png", ours_opaque, display);
  write_image(out_dir / "ours_linear.png", ours, linear);
  write_image(out_dir / "povray.png", theirs, display);
  r.heat_full_scale = std::max(8.0 / 255.0, 1.5 * limits.tolerance_255 / 255.0);
  write_image(out_dir / "diff.png", heat_map(ours, theirs, mask, r.heat_full_scale), linear);
  return r;
}

}  // namespace illum::pov
