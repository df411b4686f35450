#pragma once
// The raster methods' render passes (core/base/render_passes.h): emission,
// ambient, diffuse, specular and background, and the utility passes depth,
// normal, object and material index, from the visibility buffer the image
// was shaded from. A stage of its own after the image's shading, so that a
// render without passes runs the tuned per-sample loop untouched.
//
// Per sample, each shading method's terms are those of its colour, as the
// ray tracer's are: the model's local_terms (core/shading/illumination.h),
// each term from its own part of the model's formula, so they sum to the
// colour to float rounding:
//   phong    the model's terms at the sample (not clamped);
//   flat     the terms at the centroid (not clamped: the image shows the
//            face colour clamped, which is the display clamp);
//   gouraud  the terms at the three corners, interpolated with the same
//            weights as the corner colours (interpolation is linear, so the
//            interpolated terms sum to the interpolated colour); each
//            vertex is lit once, as for the image's vertex colours.
// Where the fixed pipeline clamps a colour before it is interpolated or
// modulated (OpenGL 2.1 section 2.14.8: Gouraud's vertex colours; a
// textured material's primary and secondary colours under flat and Gouraud
// shading, before GL_MODULATE), the passes hold that clamped colour split
// among the terms in proportion to their shares, per channel. So in every
// case the summed passes of a sample are the sample's colour before its
// display clamp, and with one sample per pixel the image is their sum
// clamped to [0,1]. A pass equals its term rendered alone wherever no such
// intermediate clamp was reached.
// Utility passes: depth along the view axis at the sample's interpolated
// position, the normal the lighting used (flat: the face normal; Gouraud and
// Phong: the interpolated vertex normal, renormalized; reversed on lit back
// faces), object and material index + 1.
#include "core/base/render_passes.h"
#include "core/geometry/camera_model.h"
#include "core/geometry/scene_geometry.h"
#include "core/raster/raster_shading.h"
#include "core/raster/visibility_buffer.h"
#include "core/shading/illumination.h"
#include "core/texture/material_textures.h"
#include "core/util/parallel.h"

namespace illum {

struct RasterPassInput {
  const Scene& scene;
  const SceneGeometry& geometry;
  const Illumination& illumination;
  const CameraModel& camera;
  const MaterialTextures& textures;
  const TextureSplit& split;
  const VisibilityBuffer& visibility;
};

// Fills `out` (sized to the camera, buffers for the passes asked for) from
// in.visibility, tile by tile in parallel (bit-identical for any thread
// count), each tile box-filtered by filter_pass_tile as the image is.
void shade_raster_passes(const RasterPassInput& in, PassBuffers& out, Progress& progress);

}  // namespace illum
