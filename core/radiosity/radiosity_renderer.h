#pragma once
// The radiosity method (render.method = "radiosity"): the seed's four steps.
//   1. mesh the scene into patches (core/radiosity/patch_mesh.h),
//   2. form factors with visibility, hierarchically linked
//      (core/radiosity/form_factor.h, radiosity_mesh.h),
//   3. solve (I - M) B = E per channel, lamps entering as direct irradiance
//      (radiosity_solver.h, direct_light.h),
//   4. vertex brightness and Gouraud / bilinear interpolation for a view
//      (vertex_brightness.h), primary visibility per pixel through the same
//      Embree scene as the ray tracer (CameraModel::primary_ray). With
//      render.radiosity.display "two_pass" (the default) the lamps' direct
//      light is not interpolated but evaluated per pixel with shadow feelers
//      by the ray tracer's own integrator (LampDisplay, direct_light.h);
//      emitting patches (up to EmitterLight::kMaxEmitters of them) are
//      gathered per pixel as area lights (emitter_light.h), and in the solve
//      too, per leaf, so that the links carry only reflected light; the
//      interreflected light is a final gather of the solution at the
//      vertices of the leaves, interpolated (final_gather.h: traced once per
//      mesh and lighting, re-weighted for each solution): the classic
//      two-pass display, with sharp shadows and spot edges whatever the
//      mesh; "gouraud" interpolates B itself (the seed's).
//
// The solution is view-independent and kept between renders; what is rebuilt
// depends on what changed (Renderer::invalidate):
//   camera    -> re-render only (lamps with eye_space also re-light);
//   materials -> re-solve only, from the previous solution, and only when a
//                kd or an emission changed (a ks or n edit keeps the
//                solution; an emission edit also re-gathers the emitters'
//                direct light, with rays): after a kd edit no rays are
//                cast for meshing, links or lamps, nor for the image
//                (below). The refinement does not depend on kd, so after
//                a kd edit the image is a fresh render's; it does follow
//                the emission, so after an emission edit the kept links
//                (refined for the old emission) may differ slightly from a
//                fresh render's;
//   lights    -> everything but the Embree scene and the image's primary
//                hits: the hierarchy's refinement depends on the lamps, so a
//                kept one would differ from a fresh render's;
//   geometry  -> everything.
// The image's primary hits, and where each lands in the mesh (its leaf and
// interpolation weights), are kept per view (camera, resolution, samples),
// so that after a material edit the image is only the kept locations shaded
// with the new vertex brightness. A camera, settings or geometry change drops
// them; a different view (the Session's quick preview) misses by itself.
// A change of render.radiosity.max_patch_size re-meshes; of tolerance or
// max_iterations re-solves. Only diffuse light is modelled: kd is the
// reflectance rho, emission is E; ks, the scene's ambient term and the
// illumination model's specular terms play no part. Patches are one-sided
// (the front, counter-clockwise side, emits and receives); a back face seen
// by the camera shows its front's brightness. Pixels are the brightness
// clamped to [0, 1].
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "core/radiosity/direct_light.h"
#include "core/radiosity/emitter_light.h"
#include "core/radiosity/final_gather.h"
#include "core/film/kept_views.h"
#include "core/radiosity/radiosity_mesh.h"
#include "core/radiosity/radiosity_solver.h"
#include "core/radiosity/vertex_brightness.h"
#include "core/raytrace/ray_scene.h"
#include "core/base/renderer.h"

namespace illum {

// What the last solve and render did. Times are wall-clock seconds of the
// last run of each stage (0 when the stage was not needed).
struct RadiosityStats {
  RadiosityMeshStats mesh;        // patches, elements, links, rays of meshing and linking
  SolveReport solve;              // iterations, residual, error bound, converged
  std::uint64_t lamp_rays = 0;    // shadow feelers of the last lamp pass (lamps and emitters, at the leaves)
  std::uint64_t render_rays = 0;  // primary rays traced by the last render (kept hits are not traced)
  std::uint64_t render_located = 0;  // samples of the last render located in the mesh (not kept)
  std::uint64_t render_feelers = 0;  // the two-pass display's shadow feelers in the last render
  std::uint64_t gather_rays = 0;     // the final gather's rays (final_gather.h), once per mesh and lighting
  std::size_t gather_bytes = 0;      // what the final gather keeps of its rays
  double mesh_seconds = 0.0, lamp_seconds = 0.0, solve_seconds = 0.0, render_seconds = 0.0;
  double gather_seconds = 0.0;       // tracing the final gather (0 when it was kept)
  double gather_sum_seconds = 0.0;   // weighing its kept rays with the last solution (no rays)
  std::size_t memory_bytes = 0;   // mesh, links, solution and vertex brightness
  std::size_t view_bytes = 0;     // the kept primary hits and locations of every kept view
  bool remeshed = false, relit = false, resolved = false;  // what the last call redid
  bool regathered = false;        // the last call traced the final gather's rays
};

class RadiosityRenderer final : public Renderer {
 public:
  RadiosityRenderer();
  ~RadiosityRenderer() override;

  // With passes (render_passes.h): emission (the gathered emitters' own E),
  // direct (the two-pass display's per-pixel lamps and emitters), indirect
  // (the gathered interreflected light) and background; they sum to the unclamped
  // image. Passes need the two_pass display (Error(invalid_argument,
  // "render.radiosity.display") otherwise).
  Image render_passes(const Scene& scene, const SceneGeometry& geometry, const RenderRequest& request,
                      PassBuffers& passes, Progress& progress) override;
  void invalidate(SceneChange change) override;

  // Brings the solution up to date without rendering an image (what the C
  // ABI's bake path needs). Throws Error like render. The scene must be a
  // valid one (validate_scene, which the Session applies on load and on
  // every edit): kd in [0, 1] (the reflectance rho), tolerance > 0 and
  // max_iterations >= 1 are checked there once, with the messages a scene
  // file gets, and not again here.
  void solve(const Scene& scene, const SceneGeometry& geometry, Progress& progress);

  // The solution's brightness at the vertices of scene.objects[object_index]
  // (same order as its mesh.positions): for each vertex the area-weighted
  // average of the brightness of the patches sharing it, in the units of
  // emission (linear RGB, not clamped). A vertex used by no patch (only by
  // degenerate triangles) gets 0. Throws Error(invalid_argument) when there
  // is no solution yet (call solve or render first) or the index is out of
  // range.
  std::vector<Rgb> vertex_radiosity(std::size_t object_index) const;
  // Renderer's: solve, then the above (what the Session's bake path calls).
  std::vector<Rgb> vertex_radiosity(const Scene& scene, const SceneGeometry& geometry, std::size_t object_index,
                                    Progress& progress) override {
    solve(scene, geometry, progress);
    return vertex_radiosity(object_index);
  }

  // Per triangle of scene.objects[object_index]'s mesh (same order as
  // mesh.triangles): the area-weighted mean brightness of the patch it
  // belongs to (a quad patch's two triangles share it), for flat baking and
  // for comparing with patch-level answers. Degenerate triangles get 0.
  // Errors as vertex_radiosity.
  std::vector<Rgb> triangle_radiosity(std::size_t object_index) const;

  // True when a solution for the current geometry exists.
  bool has_solution() const { return solved_; }

  // "radiosity: the solve stopped after N sweeps (render.radiosity.
  // max_iterations) before its tolerance T: error bound B" when the last
  // solve did not converge, else empty.
  std::string warning() const override;
  // How that warning starts (the C ABI's ILLUM_STATUS_NOT_CONVERGED keys on it).
  static constexpr const char* kNotConverged = "radiosity: the solve stopped after";

  const RadiosityStats& stats() const { return stats_; }
  // Views whose primary hits and locations are kept (core/film/kept_views.h:
  // the viewport's quick image and its refinement), most recently used
  // first: 36 bytes per sample, about 2.4 MB for the 256 x 256 Cornell box.
  // A tile's hits are valid once its state has kTraced and its locations
  // once it has kLocated for the mesh of generation View::stamp; a cancelled
  // render leaves the tiles it completed for the next one.
  using KeptSamples = KeptViews<RayScene::Hit, VertexBrightness::Location>;
  static constexpr std::size_t kKeptViews = KeptSamples::kKeptViews;

 private:
  static constexpr std::uint8_t kTraced = 1, kLocated = 2;
  // The kept samples for this view, created (empty) if there are none, its
  // locations dropped when they are in an older mesh; nullptr when they
  // would take more than an eighth of the memory cap (the render then traces
  // and locates into per-tile buffers).
  KeptSamples::View* view_for(const Scene& scene, const SceneGeometry& geometry, const std::vector<Tile>& tiles,
                              int samples);

  // The stages of solve.
  void build_mesh(const Scene& scene, const SceneGeometry& geometry, Progress& progress);
  void light_leaves(const Scene& scene, Progress& progress);
  void light_chunk(const Illumination& illumination, std::size_t begin, std::size_t end, std::uint64_t& rays);
  void solve_brightness(const Scene& scene, const SceneGeometry& geometry, Progress& progress);
  // The two-pass display's second pass: the final gather of the solution at
  // the interpolant's nodes (final_gather.h; traced once per mesh, re-weighted
  // for each solution), brought up to date with the solution on first use.
  const VertexBrightness& indirect_brightness(const Scene& scene, Progress& progress);
  void trace_gather(const Scene& scene, Progress& progress);

  // The stages of render.
  struct Frame;
  // Fills one value per sample for the tile loop's box filter.
  bool render_tile(Frame& frame, std::size_t tile, std::span<glm::vec4> values) const;
  void locate_samples(const SceneGeometry& geometry, std::span<const RayScene::Hit> hits,
                      std::span<VertexBrightness::Location> where) const;
  void add_emitter_light(Frame& frame, std::size_t tile, std::span<const Ray> primary,
                         std::span<const RayScene::Hit> hits, std::span<Rgb> direct, std::span<Rgb> emission) const;
  void shade_samples(const Frame& frame, std::span<const VertexBrightness::Location> where,
                     std::span<const Rgb> direct, std::span<const Rgb> emission, std::span<glm::vec4> values) const;
  void record_passes(const Frame& frame, std::size_t tile, std::span<const VertexBrightness::Location> where,
                     std::span<const Rgb> direct, std::span<const Rgb> emission) const;
  void record_render_stats(const Frame& frame);

  RadiosityStats stats_;
  std::shared_ptr<const RayScene> rays_;
  std::unique_ptr<RadiosityMesh> mesh_;
  // The settings mesh_ was built for: a change of any re-meshes.
  struct MeshKey {
    float max_patch_size, link_error, cluster_distance;
    int max_levels, visibility_rays;
    bool operator==(const MeshKey&) const = default;
  };
  static MeshKey mesh_key(const RadiositySettings& s) {
    return {s.max_patch_size, s.link_error, s.cluster_distance, s.max_levels, s.visibility_rays};
  }
  MeshKey mesh_key_{};
  std::uint64_t mesh_generation_ = 0;    // counts the meshes built, to key the kept locations
  KeptSamples views_;
  std::vector<Rgb> irradiance_;          // lamps' H per element (leaves)
  std::vector<Rgb> emitter_irradiance_;  // the gathered emitters' H per element (leaves; empty: none)
  bool lit_ = false;
  std::vector<Rgb> lit_emission_;        // each material's emission the emitters were gathered for
  glm::mat4 lit_camera_{0.0f};           // for eye_space lamps
  std::vector<Rgb> brightness_;          // B per element
  std::vector<Rgb> rho_;                 // rho per element (leaves), as solved for
  std::vector<Rgb> emission_;            // E per element (leaves), as solved for
  EmitterLight emitters_;                // the emitting roots gathered as area lights (leaves and pixels)
  bool solved_ = false;
  RadiositySettings solved_settings_{};
  std::vector<std::pair<Rgb, Rgb>> solved_materials_;  // each material's (kd, emission) the solution is for
  VertexBrightness vertex_brightness_;
  bool vertex_layout_ = false;  // vertex_brightness_ laid out for mesh_
  VertexBrightness indirect_;   // the gathered indirect light, for the two-pass display
  bool indirect_valid_ = false; // indirect_ is for the current solution
  FinalGather gather_;          // what the nodes' gather rays hit, for mesh_
  bool gather_valid_ = false;
  std::vector<std::uint32_t> object_first_vertex_;
  // Per SceneGeometry triangle: its object and index in that object's mesh.
  std::vector<std::uint32_t> triangle_object_, triangle_source_;
  std::vector<std::size_t> object_triangles_;  // per object, its mesh's triangle count
};

}  // namespace illum
