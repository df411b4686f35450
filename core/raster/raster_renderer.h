#pragma once
// The z-buffer method (render.method = "raster"): a Rasterizer resolves the
// nearest triangle per sample into a visibility buffer, then a shading pass
// applies the illumination model per pixel with the scene's shading method
// (the seed's "Shading Methods"):
//   flat     the model once per triangle, at its centroid with its face normal;
//   gouraud  the model at the vertices, each vertex colour clamped to [0,1] as
//            the fixed pipeline does, interpolated perspective-correctly;
//   phong    positions and vertex normals interpolated perspective-correctly,
//            the normal renormalized, the model per sample.
// Back faces (the face normal pointing away from the eye) are lit with the
// reversed normal when Illumination::reverses_back_faces(), else with the
// front normal (OpenGL without GL_LIGHT_MODEL_TWO_SIDE).
// `samples` > 1 is the regular SampleGrid per pixel with a box filter; every
// sample's colour is clamped to [0,1] before averaging. Alpha is the covered
// share of the samples; uncovered samples take scene.background.
//
// The visibility buffer is kept between renders: when only materials or
// lights changed (invalidate), the next render only re-shades; under Phong
// shading a re-shade after only a material change reads kept per-sample
// light factors (light_factor_buffer.h) instead of the geometry. Camera,
// settings and geometry changes drop it; it is also rebuilt whenever the
// camera, the sample count or the geometry (SceneGeometry::generation)
// differ from what it was made from.
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/camera_model.h"
#include "core/raster/light_factor_buffer.h"
#include "core/raster/raster_geometry.h"
#include "core/raster/rasterizer.h"
#include "core/raster/visibility_buffer.h"
#include "core/base/renderer.h"
#include "core/shading/illumination.h"
#include "core/texture/material_textures.h"

namespace illum {

struct TextureSplit;  // raster_renderer.cpp

class RasterRenderer final : public Renderer {
 public:
  RasterRenderer() = default;

  // The image and the passes of request (method_passes(Method::raster);
  // raster_passes.h says what each holds): the image exactly as render()
  // makes it, then the passes from the same visibility buffer. Without
  // passes exactly render().
  Image render_passes(const Scene& scene, const SceneGeometry& geometry, const RenderRequest& request,
                      PassBuffers& passes, Progress& progress) override;
  void invalidate(SceneChange change) override;
  // Instances are drawn from their shared meshes: each vertex placed by its
  // instance's transform in the vertex stage (RasterGeometry), never a
  // flattened copy (issue 15). The visibility buffer, the Gouraud vertex
  // colours and the kept factors are indexed as flattened() would be and
  // keyed on SceneGeometry::generation, which an instance's new transform
  // renews (update_object_transform).
  bool draws_instances() const override { return true; }
  // Lights with an area (soft shadows) are lit from their centre here:
  // "lights[i].area: the raster methods light from the light's centre (...)".
  std::string warning() const override { return warning_; }

  // Whether the last render re-used the visibility buffer (re-shade only).
  bool last_render_reshaded_only() const { return last_reshaded_; }
  // Whether the last render shaded from kept LightFactors (a Phong re-shade
  // after a material edit: no geometry touched).
  bool last_render_used_kept_factors() const { return last_used_kept_factors_; }

 private:
  // Whether the Phong re-shade keeps or uses per-sample LightFactors, and
  // for what.
  struct KeptFactors {
    bool keep = false, use = false;
    LightFactorBuffer::Key key;
  };

  bool visibility_matches(const Scene& scene, const SceneGeometry& geometry) const;
  // The render's stages: the visibility buffer (unless the kept one is for
  // this view; sets last_reshaded_), the kept factors' plan, the shading of
  // every tile.
  void rasterize_if_needed(const Scene& scene, const SceneGeometry& geometry, const RasterGeometry& drawn,
                           Progress& progress);
  KeptFactors prepare_kept_factors(const Scene& scene, const Illumination& illumination,
                                   const MaterialTextures& textures);
  Image shade_image(const Scene& scene, const RasterGeometry& geometry, const Illumination& illumination,
                    const CameraModel& camera, const MaterialTextures& textures, const TextureSplit& split,
                    const KeptFactors& kept, Progress& progress);
  // Lights the vertices the visible samples need (front and/or back side);
  // textured materials' vertices get their modulated and added colours.
  void shade_gouraud_vertices(const Scene& scene, const RasterGeometry& geometry, const Illumination& illumination,
                              const CameraModel& camera, const MaterialTextures& textures,
                              const TextureSplit& split, Progress& progress);
  // Sets vertex_material_: each vertex's lowest-index triangle's material.
  void find_vertex_materials(const RasterGeometry& geometry, int threads, Progress& progress);
  // Sets vertex_needed_ from the visibility buffer, and numbers the needed
  // vertices (vertex_slot_, needed_count_).
  void find_needed_vertices(const RasterGeometry& geometry, const CameraModel& camera, bool reverses, int threads,
                            Progress& progress);
  // Numbers the needed vertices (vertex_slot_, needed_count_): densely, with
  // no numbering, when the geometry has no instances.
  void number_needed_vertices(const RasterGeometry& geometry);

  Rasterizer rasterizer_;
  VisibilityBuffer visibility_;
  bool visibility_valid_ = false;
  bool last_reshaded_ = false;
  bool last_used_kept_factors_ = false;
  std::string warning_;
  std::uint64_t visibility_generation_ = 0;  // counts rasterizations
  // What the visibility buffer was made from.
  Camera camera_;
  int samples_ = 0;
  std::uint64_t geometry_generation_ = 0;  // SceneGeometry::generation

  // Gouraud: per vertex, the material its colours are for (that of the
  // lowest-index triangle using it; kept while the geometry is), which sides
  // are needed this frame, and the clamped front and back colours.
  std::vector<std::uint32_t> vertex_material_;
  bool vertex_material_valid_ = false;
  std::uint64_t material_geometry_generation_ = 0;
  std::vector<std::uint8_t> vertex_needed_;
  std::uint64_t needed_generation_ = 0;  // the visibility buffer vertex_needed_ is for (0: none)
  bool needed_reverses_ = false;
  // The needed vertices numbered in vertex order (vertex_slot_, set with
  // vertex_needed_); the colours are per needed vertex, in that order.
  // Empty without instances: the colours are per vertex.
  std::vector<std::uint32_t> vertex_slot_;
  std::size_t needed_count_ = 0;
  std::vector<glm::vec3> vertex_front_, vertex_back_;
  std::vector<glm::vec3> vertex_front_added_, vertex_back_added_;  // textured materials' specular colours

  // Phong: each sample's LightFactors, for material-only re-shades.
  LightFactorBuffer factors_;
};

}  // namespace illum
