#pragma once
// Whitted ray tracing (the seed: "Ray Tracing", "Shadow feelers",
// "Reflection Rays", "Transmission Rays") on Embree 3.
//
// For each sample of each pixel (the SampleGrid positions, the pixel centre
// for one sample) the ray CameraModel::primary_ray gives, the same ray the
// rasterizer's projection implies, is traced to its nearest hit, where
//   I = I_local + rho_rg I_reflect + rho_tg tint I_xmit
// is evaluated recursively (as a sum over ray paths, see WhittedIntegrator):
// - I_local is Illumination::unshadowed (never shadowed: Phong's Ia kd, the
//   OpenGL model's emission and ambient terms) plus, for every light,
//   Illumination::direct times the transmittance of its shadow feeler: a
//   segment to a point or spot light, a ray to infinity along a directional
//   light. Every surface the feeler crosses multiplies the transmittance by
//   its material's transmit * tint (0 for an opaque one, so an opaque blocker
//   leaves exactly the unshadowed term), and with fresnel by 1 - F, the
//   weight a transmission ray gets there; feelers are not refracted, so F is
//   taken at the feeler's angle on the air side (n 1 -> ior) at every
//   crossing, which for a slab is exactly the refracted path's (1 - F)^2. A
//   closed glass object therefore weakens a feeler twice, once at each
//   surface, just as it weakens a transmission ray passing through it.
// - Phong's model lights with the shading normal turned towards the eye
//   (as POV-Ray does: reversed where it faces away from the viewer, so back
//   faces are lit from their side, and a front-face hit whose interpolated
//   normal tilts away at a grazing angle is lit from behind). The OpenGL
//   model lights back faces (decided by the geometric normal against the
//   ray direction) with the reversed normal with two_sided lighting, else
//   with the front one, as OpenGL does. The shading normal is the renormalized
//   barycentric interpolation of the vertex normals (the geometric normal
//   where it vanishes); offsets and inside/outside use the geometric normal.
// - The reflection ray leaves in the direction of perfect specular
//   reflection about the shading normal, rho_rg = material.reflect.
// - The transmission ray (rho_tg = material.transmit > 0) follows Snell's law
//   with eta = 1/ior when entering (hitting a front face: outside is air,
//   index 1) and ior when leaving. Past the critical angle the whole
//   transmitted share goes to the reflection ray, untinted (total internal
//   reflection), with or without fresnel.
// - With material.fresnel a dielectric boundary splits the transmitted
//   share by the exact unpolarized Fresnel reflectance F
//   (core/raytrace/optics.h) at the angle of incidence: the surface reflects
//   rho_rg = reflect + F transmit and transmits rho_tg = (1 - F) transmit.
//   F = 1 past the critical angle, so there the whole transmitted share is
//   reflected: nothing is lost. Fresnel changes nothing on an opaque surface
//   (transmit 0): its `reflect` is a mirror's reflectance at every angle.
// - A ray of depth greater than render.max_depth (the primary ray has depth
//   0) is not traced and contributes black; a ray that hits nothing returns
//   the background. max_depth 0 is local illumination with shadows only.
// - A textured material (core/texture) is looked up at each hit with the
//   footprint of the ray's cone (RayCone: a pixel wide from the camera,
//   widened at every bounce), so a minified texture is filtered, not
//   point sampled.
// Every sample's colour is clamped to [0,1] and the samples are averaged;
// alpha is the share of samples whose primary ray hit a surface.
//
// Tiles are rendered in parallel through parallel_for; every pixel depends
// only on its own rays, so the image is bit-identical for any thread count.
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/film/kept_views.h"
#include "core/geometry/scene_geometry.h"
#include "core/image/image.h"
#include "core/raytrace/ray_scene.h"
#include "core/raytrace/ray_scene_registry.h"
#include "core/base/render_passes.h"
#include "core/base/renderer.h"
#include "core/scene/scene.h"
#include "core/shading/illumination.h"
#include "core/texture/material_textures.h"
#include "core/texture/texture_footprint.h"
#include "core/util/parallel.h"

namespace illum {

// No contribution cut-off (POV-Ray's adc_bailout): every ray is traced to
// render.max_depth, which is the one bound on the work. The references are
// rendered with adc_bailout 0 (povray_compare), so a cut-off would be one
// more setting both sides must agree on, and max_depth already bounds the
// cost. Rays whose path weight is exactly 0 are not traced (they add
// nothing). The self-intersection offset is RayScene::kOffsetScale, a
// constant for the reasons given there.

// Rays traced by one render, by kind.
struct RayCounts {
  std::uint64_t primary = 0;       // one per sample
  std::uint64_t shadow = 0;        // feeler queries (one per crossed transmissive surface)
  std::uint64_t reflection = 0;    // incl. total internal reflection
  std::uint64_t transmission = 0;

  std::uint64_t total() const { return primary + shadow + reflection + transmission; }
  RayCounts& operator+=(const RayCounts& o) {
    primary += o.primary;
    shadow += o.shadow;
    reflection += o.reflection;
    transmission += o.transmission;
    return *this;
  }
};

// How the ray tracer asks Embree: in packets (rtcIntersect16/8/4,
// rtcOccluded16/8/4) of rays it groups itself (a small block of pixels, the
// feelers to one light, secondary rays by direction; feelers that cross
// glass walk through it together), or in streams (rtcIntersect1M,
// rtcOccluded1M) of rays in the order they were made, walking feelers
// through glass one at a time, as before packets. Both give the same image
// bit for bit (RayTracer.PacketPathIsBitIdenticalToStreams); the stream path
// is kept only to measure and test the packet path against.
enum class RayQueries { packets, streams };

// Whether the rays of a trace travel alike (a tile's primary rays): their
// secondary rays and feelers, being neighbours' too, are then traced as
// coherent streams as well.
enum class RayCoherence { incoherent, coherent };

// What a trace does with the nearest hits of its input rays.
enum class KeptHits {
  none,   // nothing is kept
  store,  // the rays' nearest hits are written to TraceRequest::kept_hits
  reuse,  // kept_hits holds them from an earlier trace of exactly these rays,
          // which are then not intersected again (what lets a material or
          // light edit skip the primary rays)
};

// The rays a WhittedIntegrator traces, and how.
struct TraceRequest {
  std::span<const Ray> rays;  // unit directions
  int depth = 0;              // their recursion depth (0 for primary rays)
  RayCoherence coherence = RayCoherence::incoherent;
  const Progress* stop = nullptr;  // polled between batches when given
  KeptHits kept = KeptHits::none;
  std::span<RayScene::Hit> kept_hits;  // one slot per ray unless kept is none
  // The rays' cone (texture footprints): RayCone::primary for a camera's
  // rays; each secondary ray's is its parent's bounced at the hit.
  RayCone cone;
  // The camera the rays come from, when they are its primary rays (with
  // samples_per_axis = SampleGrid::nx): their footprints are then its ray
  // differentials (camera_ray_footprint), exact on a plane, not the cone's.
  const CameraModel* camera = nullptr;
  int samples_per_axis = 1;
  // RayQueries::packets: how the rays are grouped into packets, a
  // permutation of their indices (e.g. small pixel blocks); empty for as
  // given.
  std::span<const std::uint32_t> packet_order;
};

// Where a trace puts its results: one radiance and one hit flag per ray (at
// least as many slots as rays); secondary rays and feelers are added to
// `counts`. With `passes` (one sample per ray), each ray's radiance is also
// split into the render passes' terms (core/base/render_passes.h): what
// arrives through the input ray's reflection ray is its reflection term,
// through its transmission ray its transmission term, and its own hit's
// local light is split into emission, ambient, diffuse and specular; where
// it hits nothing, the background term. The terms add up to the radiance.
// The input rays' first hits go to passes->surfaces.
struct TraceResult {
  std::span<Rgb> radiance;
  std::span<std::uint8_t> hit;
  RayCounts& counts;
  PassSamples* passes = nullptr;
};

// One Whitted evaluation of a scene: the recursion above, evaluated breadth
// first. I = I_local + rho_rg I_reflect + rho_tg tint I_xmit unrolls into a
// sum over ray paths of (product of the factors along the path) x I_local at
// the path's end, so rays are traced in batches of one depth (Embree ray
// streams for the rays and their shadow feelers) carrying their path's
// factor, and each adds its local term to its sample. Batches are processed
// last-in first-out (depth first), so memory stays proportional to the
// depth reached rather than the size of the ray tree. The order of work
// depends only on the input rays, so results are deterministic.
// Holds references only; everything referenced must outlive it. Thread-safe
// (const) apart from the caller's RayCounts.
class WhittedIntegrator {
 public:
  WhittedIntegrator(const Scene& scene, const SceneGeometry& geometry, const RayScene& rays,
                    const Illumination& illumination, RayQueries queries = RayQueries::packets);

  // radiance[i] = the radiance arriving along request.rays[i] (unit
  // direction) from its first hit at t > 0; not clamped. hit[i] = 1 where
  // rays[i] hit a surface. The rays themselves are not counted in `counts`;
  // secondary rays and feelers are. Once request.stop says should_stop(),
  // returns between batches with the radiance incomplete (the caller then
  // throws Status::cancelled).
  void trace(const TraceRequest& request, const TraceResult& result) const;
  // The same for one ray.
  Rgb trace(const Ray& ray, int depth, RayCounts& counts) const;

  // Transmittance of the feeler from `origin` along unit `direction` over
  // distance `distance` (+infinity for a directional light): the product of
  // transmit * tint of every surface it crosses, 0 as soon as one is opaque.
  Rgb transmittance(glm::vec3 origin, const glm::vec3& direction, float distance,
                    RayCounts& counts) const;

 private:
  struct PathRay;
  struct Feeler;
  struct HitSurface;
  struct Walker;
  struct Batch;
  // The stages of trace, once per batch: the batch's nearest hits (traced,
  // or the kept ones), each hit's local term, feelers and secondary rays,
  // the feelers traced, the secondary rays queued as new batches.
  void nearest_hits(const TraceRequest& request, bool first, Batch& batch) const;
  // shade_batch, trace_feelers and walk_packets return false once the
  // request's stop says so (stopped).
  bool shade_batch(bool first, Batch& batch, const TraceResult& result) const;
  // The hit's geometry and its material, textured at the ray cone's
  // footprint (`scratch` holds a textured material).
  HitSurface hit_surface(const PathRay& path, const RayScene::Hit& hit, Batch& batch) const;
  // The normal local illumination uses at `surface` for a ray along `d`.
  glm::vec3 lit_normal(const HitSurface& surface, const glm::vec3& d) const;
  void add_local(const PathRay& path, const HitSurface& surface, Rgb& out, Batch& batch) const;
  // The render passes' share of shade_batch: a miss's background, a hit's
  // surface sample (first batch only) and its unshadowed terms (`value`
  // is what it added to its ray's radiance; the input ray's own are split
  // by Illumination::unshadowed_terms).
  void add_miss_terms(const PathRay& path, const Rgb& value, Batch& batch) const;
  void add_surface_sample(const PathRay& path, const RayScene::Hit& hit, const HitSurface& surface,
                          Batch& batch) const;
  void add_unshadowed_terms(const PathRay& path, const SurfacePoint& sp, const Material& m, const Rgb& value,
                            Batch& batch) const;
  // A traced feeler's terms: `value` is what it added to its ray's radiance,
  // its input ray's own the diffuse and specular terms it carried times its
  // transmittance.
  void add_feeler_terms(std::size_t f, const Rgb& transmittance, const Rgb& value, Batch& batch) const;
  void add_secondary(const PathRay& path, const HitSurface& surface, std::vector<PathRay>& children,
                     RayCounts& counts) const;
  bool trace_feelers(RayCoherence coherence, Batch& batch, const TraceResult& result) const;
  static bool stopped(const Batch& batch);
  static void push_children(const std::vector<PathRay>& children, std::vector<std::vector<PathRay>>& pending);
  // The packet path's: the batch's rays grouped into packets (batch.order),
  // its feelers grouped by light (batch.feeler_order), and the feelers that
  // crossed transmissive surfaces walked through them in packets.
  static void packet_order(const TraceRequest& request, bool first, Batch& batch);
  void order_feelers(Batch& batch) const;
  bool walk_packets(bool coherent, Batch& batch, RayCounts& counts) const;
  // One crossing of a feeler's walk: false once the walk is over (w.t is
  // then its transmittance).
  bool walk_step(Walker& w, const RayScene::Hit& hit) const;
  // The walk through transmissive surfaces once a feeler is known to cross
  // at least one and to meet no opaque triangle.
  Rgb walk_transmissive(glm::vec3 origin, const glm::vec3& direction, float distance, RayCounts& counts) const;
  // What a feeler along `direction` keeps crossing the transmissive surface
  // of `hit` (on triangle `w`, material `m`): transmit * tint, times 1 - F
  // with fresnel.
  Rgb feeler_crossing(const Material& m, const WorldTriangle& w, const RayScene::Hit& hit,
                      const glm::vec3& direction) const;
  // A feeler from p (geometric normal ng) to `light`, carrying `feeler`
  // (and, with passes, its diffuse and specular terms, for path's terms).
  void add_feeler(const PreparedLight& light, const glm::vec3& p, const glm::vec3& ng, const Feeler& feeler,
                  const DirectTerms& terms, const PathRay& path, Batch& batch) const;
  // The area_samples^2 feelers of area light i, each carrying its share of
  // the direct term lit from its own sample point.
  void add_area_feelers(std::size_t i, const SurfacePoint& sp, const Material& m, const glm::vec3& ng,
                        const PathRay& path, Batch& batch) const;
  // Light i's direct term at sp, and with passes its terms.
  Illumination::LightTerms light_terms(std::size_t i, const SurfacePoint& sp, const Material& m,
                                       const Batch& batch) const;

  const Scene& scene_;
  const SceneGeometry& geometry_;
  const RayScene& rays_;
  const Illumination& illumination_;
  RayQueries queries_;
  MaterialTextures textures_;  // the scene's material textures, opened once
  bool any_transmissive_ = false;  // some triangle's material has transmit > 0
  std::vector<std::uint8_t> transmissive_;  // per triangle: its material has transmit > 0
  std::vector<std::vector<glm::vec3>> area_offsets_;  // per light: its area's sample points, empty for a point
  std::vector<std::uint32_t> slot_base_;  // per light: its first feeler slot
  std::uint32_t slots_ = 0;               // feeler slots in all
};

class RayTracer final : public Renderer {
 public:
  // Deeper max_depth is refused with Status::unsupported: the pending
  // batches grow with the depth reached (POV-Ray's own max_trace_level
  // stops at 256).
  static constexpr int kMaxSupportedDepth = 1000;

  // Side of the square tiles handed to the workers, pixels: small enough to
  // balance the load and to poll for cancellation often, large enough that
  // a tile's rays make long coherent streams. No pixel depends on it.
  static constexpr int kTileSize = 32;

  RayTracer() = default;
  // With the stream queries instead of packets (raytrace_bench and the
  // bit-identity test measure one against the other).
  explicit RayTracer(RayQueries queries) : queries_(queries) {}

  // Instances are Embree instances of one BVH per shared mesh (RayScene).
  bool draws_instances() const override { return true; }
  // Drops the RayScene on SceneChange::geometry only: materials, lights,
  // camera and settings do not touch the Embree scene. The kept primary hits
  // (below) are dropped on camera, settings and geometry changes; material
  // and light edits keep both.
  void invalidate(SceneChange change) override;

  // The Embree scene of `geometry`: the one kept from earlier renders, else
  // shared_ray_scene(geometry, progress) (built if nobody holds one). Other
  // renderers (radiosity) may call shared_ray_scene directly and get the
  // same object.
  std::shared_ptr<const RayScene> ray_scene(const SceneGeometry& geometry, Progress* progress = nullptr);

  // Rays traced by the last completed render (primary rays whose kept hits
  // were reused are not counted: they were not traced).
  const RayCounts& last_counts() const { return last_counts_; }
  // Whether the last completed render took every primary hit from the kept
  // buffer instead of tracing the primary rays.
  bool last_render_reused_primary_hits() const { return last_reused_hits_; }

  // Primary hits are kept per view (core/film/kept_views.h) for the
  // viewport's quick low-resolution image and its full-resolution
  // refinement, most recently used first: one RayScene::Hit per sample,
  // about 15 MB at 1280 x 720 with one sample. A tile's hits are valid once
  // its state is set: a cancelled render leaves the tiles it completed for
  // the next one.
  using PrimaryHits = KeptViews<RayScene::Hit>;
  static constexpr std::size_t kKeptViews = PrimaryHits::kKeptViews;

  // The image with the passes of request (method_passes(Method::raytrace)):
  // each tile's samples split by TraceResult::passes, filtered by
  // filter_pass_tile. Without passes exactly render().
  Image render_passes(const Scene& scene, const SceneGeometry& geometry, const RenderRequest& request,
                      PassBuffers& passes, Progress& progress) override;

 private:
  // One tile of a render: its primary rays traced, its pixels resolved.
  // Fills one value per sample (radiance, hit) for the tile loop's box
  // filter; false when the render was stopped.
  struct Frame;
  bool render_tile(Frame& frame, std::size_t index, std::span<glm::vec4> values) const;

  PrimaryHits primary_hits_;
  bool last_reused_hits_ = false;
  RayQueries queries_ = RayQueries::packets;
  std::shared_ptr<const RayScene> ray_scene_;
  std::uint64_t ray_scene_generation_ = 0;  // the SceneGeometry::generation ray_scene_ was taken for
  RayCounts last_counts_;
};

}  // namespace illum
