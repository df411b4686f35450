#include "render_command.h"

#include <chrono>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <memory>
#include <string>

#include "cli_common.h"
#include "cli_values.h"
#include "tile_split.h"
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
  std::string exr_compression = "piz";
  std::string tile, region, passes;
  bool quiet = false;
  bool transparent = false;
  CLI::Option *method_opt, *model_opt, *shading_opt, *samples_opt, *threads_opt, *width_opt, *height_opt,
      *memory_opt, *tile_opt, *region_opt, *passes_opt;
};

// The crop window asked for by --tile or --region (or the scene's
// render.region), in pixels of the image at its final resolution.
std::optional<PixelRegion> requested_region(const RenderArgs& a, const Scene& scene, const RenderOverrides& o,
                                            std::optional<TileIndex>* tile) {
  if (*a.tile_opt && *a.region_opt)
    throw Error(Status::invalid_argument, "--tile", "cannot be combined with --region (a tile is a region)");
  if (*a.tile_opt) {
    *tile = parse_tile_index(a.tile, "--tile");
    return tile_region(o.width.value_or(scene.camera.width), o.height.value_or(scene.camera.height), **tile,
                       "--tile");
  }
  if (*a.region_opt) return parse_region(a.region, "--region");
  return scene.render.region;
}

// What a tile file records so that `illum merge` can put it in its place and
// tell tiles of different renders apart.
ImageWriteOptions tile_write_options(ImageWriteOptions options, const PixelRegion& region, int full_width,
                                     int full_height, const std::optional<TileIndex>& tile, const std::string& render) {
  options.window = ImageWriteOptions::Window{region.x, region.y, full_width, full_height};
  if (tile) options.attributes.emplace_back("illum:tile", std::to_string(tile->index) + "/" + std::to_string(tile->count));
  options.attributes.emplace_back("illum:render", render);
  return options;
}

bool is_exr(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".exr";
}

// --passes writes layers of a multi-layer EXR: refused, before anything is
// read, for any other output and for a farm tile (`illum merge` merges RGBA).
void check_passes_flag(const RenderArgs& a) {
  if (!*a.passes_opt) return;
  if (!is_exr(a.output))
    throw Error(Status::invalid_argument, "--passes",
                "passes are written as the layers of a multi-layer .exr file; the output " + a.output +
                    " is not .exr");
  if (*a.tile_opt)
    throw Error(Status::invalid_argument, "--passes", "cannot be combined with --tile (illum merge merges RGBA only)");
}

void run_render(const RenderArgs& a) {
  output().quiet = a.quiet;

  // Every flag is checked before anything is read or rendered.
  RenderOverrides overrides;
  // One render and the process ends: nothing would reuse kept samples.
  overrides.views = ViewKeeping::discard;
  if (*a.method_opt) overrides.method = parse_method(a.method, "--method");
  if (*a.model_opt) overrides.model = parse_model(a.model, "--model");
  if (*a.shading_opt) overrides.shading = parse_shading(a.shading, "--shading");
  if (*a.samples_opt) overrides.samples = static_cast<int>(parse_integer(a.samples, "--samples", 1, 65536));
  if (*a.threads_opt) overrides.threads = static_cast<int>(parse_integer(a.threads, "--threads", 0, 4096));
  if (*a.width_opt) overrides.width = static_cast<int>(parse_integer(a.width, "--width", 1, 1 << 20));
  if (*a.height_opt) overrides.height = static_cast<int>(parse_integer(a.height, "--height", 1, 1 << 20));
  ImageWriteOptions write_options;
  write_options.png_encoding = parse_png_encoding(a.png_encoding, "--png-encoding");
  write_options.exr_compression = parse_exr_compression(a.exr_compression, "--exr-compression");
  if (*a.memory_opt)
    set_memory_limit_bytes(static_cast<std::uint64_t>(parse_integer(a.memory_limit, "--memory-limit", 1, 1ll << 43))
                           << 20);
  // A missing folder or unknown extension fails now, not after the render.
  check_image_path(a.output);

  if (*a.tile_opt && !is_exr(a.output))
    throw Error(Status::invalid_argument, "--output",
                "a tile must be written to an .exr file (it records where the tile belongs), not " + a.output);
  check_passes_flag(a);

  const auto start = std::chrono::steady_clock::now();
  Session session(a.scene.empty() ? ValidScene(make_default_scene()) : read_scene_file(a.scene));
  std::optional<TileIndex> tile;
  overrides.region = requested_region(a, session.scene(), overrides, &tile);
  const int full_width = overrides.width.value_or(session.scene().camera.width);
  const int full_height = overrides.height.value_or(session.scene().camera.height);
  if (*a.passes_opt)
    overrides.passes = parse_pass_list(a.passes, overrides.method.value_or(session.scene().render.method), "--passes");
  RenderResult result;
  Image& image = result.image;
  {
    ProgressBar bar("rendering");
    const SceneGeometry& geometry = session.geometry(&bar.progress());
    if (geometry.degenerate_triangles > 0)
      print_warning("skipped " + std::to_string(geometry.degenerate_triangles) +
                    " degenerate (zero-area) triangle" + (geometry.degenerate_triangles == 1 ? "" : "s"));
    result = session.render_with_passes(overrides, bar.progress());
  }
  // The scene's background is a colour like any other, so files are opaque
  // (as POV-Ray writes them) unless coverage is asked for.
  if (!a.transparent)
    for (glm::vec4& p : image.pixels) p.a = 1.0f;
  if (overrides.region && is_exr(a.output)) {
    const RenderSettings& r = session.scene().render;
    const std::string render =
        (a.scene.empty() ? std::string("default scene") : std::filesystem::path(a.scene).filename().string()) + " | " +
                               method_name(overrides.method.value_or(r.method)) + " " +
                               model_name(overrides.model.value_or(r.model)) + " " +
                               shading_name(overrides.shading.value_or(r.shading)) + " | " +
                               std::to_string(overrides.samples.value_or(r.samples)) + " samples | " +
                               std::to_string(full_width) + " x " + std::to_string(full_height) +
                               (a.transparent ? " | transparent" : "");
    write_options = tile_write_options(write_options, *overrides.region, full_width, full_height, tile, render);
  }
  write_options.layers = pass_layers(result.passes);
  write_image(a.output, image, write_options);

  if (!a.quiet) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const RenderSettings& r = session.scene().render;
    const Method method = overrides.method.value_or(r.method);
    std::fprintf(stderr, "illum: wrote %s (%d x %d, %s, %.2f s)\n", a.output.c_str(), image.width, image.height,
                 method_name(method), seconds);
  }
  // A radiosity solve that stopped before its tolerance: the image is
  // written, the warning gives the bound reached, the exit status says so.
  // Other renderers' warnings are notes on a complete image (the raster
  // methods lighting an area light from its centre): printed, exit 0. Only
  // radiosity's result can be incomplete today (coordination: a
  // Session::last_render_incomplete() would make this independent of it).
  if (const std::string warning = session.last_warning(); !warning.empty()) {
    if (overrides.method.value_or(session.scene().render.method) == Method::radiosity)
      throw CLI::Error("NotConverged", warning + " (the image was written)", kExitNotConverged);
    print_warning(warning);
  }
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene file (or the built-in default scene) to an image");
  cmd->footer("Exit status " + std::to_string(kExitNotConverged) +
              ": the image was written, but the radiosity solve stopped at render.radiosity.max_iterations before "
              "its tolerance (the warning gives the error bound reached)");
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
  cmd->add_option("--exr-compression", args->exr_compression,
                  "EXR compression: piz (default) | zip | zips | rle | none (lossless), dwaa | dwab (lossy)");
  args->memory_opt = cmd->add_option("--memory-limit", args->memory_limit,
                                     "Memory cap in MiB for one render (default 8192, or ILLUM_MEMORY_LIMIT_MB)");
  args->tile_opt = cmd->add_option("--tile", args->tile,
                                   "Render tile I of N (I/N, from 1) of a farm split into an .exr that records "
                                   "where it belongs; `illum merge` puts the tiles together");
  args->region_opt = cmd->add_option("--region", args->region,
                                     "Render only X,Y,WIDTH,HEIGHT (pixels from the top-left; default the scene's "
                                     "render.region, else the whole image); an .exr records where it belongs");
  args->passes_opt = cmd->add_option(
      "--passes", args->passes,
      "Render passes as layers of the .exr output (channels diffuse.R ...): all, or a comma-separated list of "
      "emission, ambient, diffuse, specular, reflection, transmission, background, direct, indirect, depth, normal, "
      "object_index, material_index (the method's; the summed ones add up to the image before clamping)");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar, no warnings, no summary line");
  cmd->add_flag("--transparent", args->transparent,
                "Keep coverage in the alpha channel (0 on background); by default images are opaque");
  cmd->callback([args] { run_render(*args); });
}

}  // namespace illum::cli
