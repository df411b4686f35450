#include "render_command.h"

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "cli_common.h"
#include "cli_values.h"
#include "core/image/image.h"
#include "core/render/session.h"
#include "core/scene/default_scene.h"
#include "core/scene/scene_io.h"
#include "core/util/memory_limit.h"

namespace illum::cli {
namespace {

// The flags as typed; parsed after CLI11 so every message names its flag.
struct RenderArgs {
  std::string scene;
  std::string output;
  std::string method, model, shading, samples, threads, width, height, memory_limit;
  std::string png_encoding = "srgb";
  bool quiet = false;
  bool transparent = false;
  CLI::Option *method_opt, *model_opt, *shading_opt, *samples_opt, *threads_opt, *width_opt, *height_opt,
      *memory_opt;
};

void run_render(const RenderArgs& a) {
  output().quiet = a.quiet;

  // Every flag is checked before anything is read or rendered.
  RenderOverrides overrides;
  if (*a.method_opt) overrides.method = parse_method(a.method, "--method");
  if (*a.model_opt) overrides.model = parse_model(a.model, "--model");
  if (*a.shading_opt) overrides.shading = parse_shading(a.shading, "--shading");
  if (*a.samples_opt) overrides.samples = static_cast<int>(parse_integer(a.samples, "--samples", 1, 65536));
  if (*a.threads_opt) overrides.threads = static_cast<int>(parse_integer(a.threads, "--threads", 0, 4096));
  if (*a.width_opt) overrides.width = static_cast<int>(parse_integer(a.width, "--width", 1, 1 << 20));
  if (*a.height_opt) overrides.height = static_cast<int>(parse_integer(a.height, "--height", 1, 1 << 20));
  ImageWriteOptions write_options;
  write_options.png_encoding = parse_png_encoding(a.png_encoding, "--png-encoding");
  if (*a.memory_opt)
    set_memory_limit_bytes(static_cast<std::uint64_t>(parse_integer(a.memory_limit, "--memory-limit", 1, 1ll << 43))
                           << 20);
  // A missing folder or unknown extension fails now, not after the render.
  check_image_path(a.output);

  const auto start = std::chrono::steady_clock::now();
  Session session(a.scene.empty() ? make_default_scene() : read_scene_file(a.scene));
  Image image;
  {
    ProgressBar bar("rendering");
    const SceneGeometry& geometry = session.geometry(&bar.progress());
    if (geometry.degenerate_triangles > 0)
      print_warning("skipped " + std::to_string(geometry.degenerate_triangles) +
                    " degenerate (zero-area) triangle" + (geometry.degenerate_triangles == 1 ? "" : "s"));
    image = session.render(overrides, bar.progress());
  }
  // The scene's background is a colour like any other, so files are opaque
  // (as POV-Ray writes them) unless coverage is asked for.
  if (!a.transparent)
    for (glm::vec4& p : image.pixels) p.a = 1.0f;
  write_image(a.output, image, write_options);

  if (!a.quiet) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const RenderSettings& r = session.scene().render;
    const Method method = overrides.method.value_or(r.method);
    std::fprintf(stderr, "illum: wrote %s (%d x %d, %s, %.2f s)\n", a.output.c_str(), image.width, image.height,
                 method_name(method), seconds);
  }
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene file (or the built-in default scene) to an image");
  cmd->add_option("scene", args->scene, "Scene file (format version 1); without it, the built-in default scene");
  cmd->add_option("-o,--output", args->output, "Output image: .png (16-bit) or .exr (linear float)")->required();
  args->method_opt = cmd->add_option("--method", args->method, "raster | raytrace | radiosity (default: the scene's)");
  args->model_opt = cmd->add_option("--model", args->model, "Illumination model: phong | opengl (default: the scene's)");
  args->shading_opt =
      cmd->add_option("--shading", args->shading, "Raster shading: flat | gouraud | phong (default: the scene's)");
  args->samples_opt = cmd->add_option("--samples", args->samples, "Samples per pixel, >= 1 (default: the scene's)");
  args->threads_opt = cmd->add_option("--threads", args->threads, "Worker threads, 0 = all cores (default: the scene's)");
  args->width_opt = cmd->add_option("--width", args->width, "Image width in pixels (default: the camera's)");
  args->height_opt = cmd->add_option("--height", args->height, "Image height in pixels (default: the camera's)");
  cmd->add_option("--png-encoding", args->png_encoding, "PNG values: srgb (default) | linear; recorded in the file");
  args->memory_opt = cmd->add_option("--memory-limit", args->memory_limit,
                                     "Memory cap in MiB for one render (default 8192, or ILLUM_MEMORY_LIMIT_MB)");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar, no warnings, no summary line");
  cmd->add_flag("--transparent", args->transparent,
                "Keep coverage in the alpha channel (0 on background); by default images are opaque");
  cmd->callback([args] { run_render(*args); });
}

}  // namespace illum::cli
