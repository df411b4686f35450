#pragma once
// A Scene as POV-Ray 3.7 SDL plus the ini file to render it with, mapped so
// that POV-Ray renders the image this project does as closely as POV-Ray
// allows (the mapping is issue 6's, established from POV-Ray 3.7.0.10's
// source and small renders):
//  - geometry verbatim as one mesh2 per object, in world space as the
//    renderers see it (SceneGeometry); normal_vectors only where we shade
//    with interpolated normals; a shared mesh (instancing) declared once in
//    object space and placed per instance by object { ... matrix }, except
//    where POV-Ray cannot place it exactly (README.md, "Instances");
//  - the camera as explicit location/direction/right/up vectors;
//  - Phong's model through ambient/diffuse/phong, the OpenGL model through
//    ambient/diffuse/specular/emission, OpenGL attenuation through
//    fade_distance/fade_power (two co-located lights of opposite sign for
//    kc + kl d + kq d^2 with real roots);
//  - flat and Gouraud shading baked (lit as our rasterizer lights them) into
//    per-triangle and per-vertex textures, which POV-Ray interpolates;
//  - radiosity as POV-Ray's irradiance caching with emissive surfaces;
//  - a coloured ks as a filter layer of colour ks / max(ks) over the
//    material's texture (POV-Ray's highlight is one number);
//  - the shadow of Fresnel glass, where our feelers keep transmit tint
//    (1 - F) per crossing and POV-Ray's shadow rays ignore Fresnel, as a
//    copy of the glass's mesh only shadow rays see, its pigment an aoi
//    colour_map of that weight (the glass itself no_shadow);
//  - a kd texture as a pigment { uv_mapping image_map { ... interpolate 2 } }
//    (bilinear, no MIP-mapping: POV-Ray point samples the image at each
//    ray, so only a magnified texture compares exactly) with the mesh's
//    per-corner uv_vectors.
// What POV-Ray cannot represent is exported by the nearest equivalent and
// listed in SdlExport::approximations, or refused with `strict`.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/base/render_passes.h"
#include "core/geometry/scene_geometry.h"
#include "core/scene/scene.h"

namespace illum::pov {

// What the SDL draws.
enum class Pass {
  // The scene as it should look.
  beauty,
  // Flat, unlit colours that change exactly where the image has a
  // discontinuity: every object and material slot its own colour (through
  // mirrors and glass too), lights only as on/off (brilliance 0) so shadow
  // and spotlight edges show. compare uses it to find silhouettes.
  id,
};

struct ExportOptions {
  Pass pass = Pass::beauty;
  // Refuse (Error(unsupported) naming the field) instead of approximating.
  bool strict = false;
  // The file names the ini refers to, relative to the folder POV-Ray runs
  // in. Only [A-Za-z0-9_.+-] are allowed in them (ini syntax has no escapes).
  std::string sdl_file = "scene.pov";
  std::string image_file = "scene.png";
  // POV-Ray's Work_Threads; 0 leaves POV-Ray's default (all cores).
  int threads = 0;
  // One render pass (core/base/render_passes.h) drawn alone: every other
  // term of the finishes switched off (ambient, diffuse, highlight and
  // emission each 0 unless it is the pass; no reflection, no transmission),
  // the background black unless it is the pass. For `illum compare --pass`;
  // check_isolable says which passes of which scenes POV-Ray can draw so.
  std::optional<illum::Pass> only;
};

// Error(unsupported, "pass", ...) naming the pass and why, unless POV-Ray
// can draw `pass` of `scene` alone exactly (ExportOptions::only): emission,
// ambient, diffuse, specular and background of the ray tracer and of raster
// Phong shading; not reflection or transmission (a POV-Ray finish holds for
// every ray that meets the surface), nor radiosity's or baked raster
// colours, nor the utility passes, nor the diffuse and specular passes of a
// ray-traced scene with a transmitting material (its shadows).
void check_isolable(const Scene& scene, illum::Pass pass);

// A place where POV-Ray renders something else than we do.
struct Approximation {
  std::string where;  // JSON path of what causes it, e.g. "materials[2].ks"
  std::string what;   // what is exported instead
};

struct SdlExport {
  std::string sdl;
  std::string ini;
  std::vector<Approximation> approximations;
  // Exact mappings and expected differences worth knowing (radiosity's
  // different algorithm, the pixels at silhouettes).
  std::vector<std::string> notes;
  // POV-Ray's image size. With samples > 1 it is the scene's resolution times
  // the SampleGrid (nx, ny): POV-Ray's pixel centres are then exactly our
  // sample positions, and averaging each nx x ny block gives our pixel.
  int width = 0, height = 0;
  int samples_x = 1, samples_y = 1;
  // Image files the SDL's image_maps read, to be copied beside it before
  // POV-Ray runs (its file I/O is restricted to a few folders): the name
  // the SDL uses, and the file to copy there.
  struct File {
    std::string name;
    std::string source;
  };
  std::vector<File> files;
};

// `scene` is the scene as rendered (overrides applied and validated);
// `geometry` is build_scene_geometry(scene, scene.render.normal_weighting).
// Throws Error(unsupported) under `strict` for anything POV-Ray cannot
// represent, Error(invalid_argument, "options", ...) for unusable file names.
SdlExport export_scene(const Scene& scene, const SceneGeometry& geometry, const ExportOptions& options = {});

// The ini file alone (export_scene fills SdlExport::ini with it).
std::string make_ini(const ExportOptions& options, int width, int height);

}  // namespace illum::pov
