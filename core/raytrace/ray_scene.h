#pragma once
// RayScene: one Embree 3 device and one Embree scene holding every triangle of
// a SceneGeometry, built once and then queried from any number of threads.
// The ray tracer and radiosity's visibility queries share it (see
// RayTracer::ray_scene and shared_ray_scene in core/raytrace/ray_tracer.h).
//
// Triangle indices ("prim ids") are indices into SceneGeometry::triangles, so
// SceneGeometry::triangle_material[hit.triangle] and friends apply directly;
// for a hit on an instance (hit.instance != SceneGeometry::kNoInstance) they
// index its shared mesh's triangles (SceneGeometry::world_triangle and
// friends resolve both kinds). Instances are Embree instances of one BVH
// per shared mesh (issue 15): nothing is flattened.
// The scene copies the vertex and index data, so it does not depend on the
// SceneGeometry staying alive (but it is stale once the geometry changes).
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "core/geometry/camera_model.h"  // Ray
#include "core/geometry/scene_geometry.h"
#include "core/util/parallel.h"

namespace illum {

class RayScene {
 public:
  // The result of a nearest-hit query.
  struct Hit {
    // Ray parameter of the hit, in units of the ray direction's length (world
    // units for a unit direction); +infinity when nothing was hit.
    float t = std::numeric_limits<float>::infinity();
    // Index into SceneGeometry::triangles; kNoTriangle when nothing was hit.
    std::uint32_t triangle = kNoTriangle;
    // Barycentric coordinates of the hit: the point is
    // (1 - u - v) * v0 + u * v1 + v * v2 for triangle (v0, v1, v2).
    float u = 0.0f, v = 0.0f;
    // Index into SceneGeometry::instances when the triangle belongs to an
    // instance's shared mesh; SceneGeometry::kNoInstance otherwise.
    std::uint32_t instance = SceneGeometry::kNoInstance;

    bool hit() const { return triangle != kNoTriangle; }
  };
  static constexpr std::uint32_t kNoTriangle = 0xffffffffu;

  // Builds the Embree scene (Embree's default-quality BVH, robust mode so that rays
  // through shared edges and vertices never slip between two triangles).
  // `progress`, when given, is polled from Embree's build-progress monitor:
  // cancellation aborts the build with Error(Status::cancelled), and the
  // fraction is reported when the monitor runs on the constructing thread.
  // Throws Error(out_of_memory) when the estimated size exceeds the memory cap
  // (core/util/memory_limit.h) and turns every Embree error into an Error.
  explicit RayScene(const SceneGeometry& geometry, Progress* progress = nullptr);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;
  RayScene(RayScene&& other) noexcept;
  RayScene& operator=(RayScene&& other) noexcept;

  // Nearest hit of origin + t * direction for t in [t_min, t_max].
  // `direction` need not be unit; t is in units of its length. Thread-safe.
  Hit intersect(const Ray& ray, float t_min = 0.0f,
                float t_max = std::numeric_limits<float>::infinity()) const;

  // Whether any triangle lies on origin + t * direction for t in [0, t_max]
  // (t_max = +infinity for a ray to infinity). Cheaper than intersect: stops
  // at the first hit found. Thread-safe.
  bool occluded(const glm::vec3& origin, const glm::vec3& direction,
                float t_max = std::numeric_limits<float>::infinity()) const;

  // The same with some triangles passing light: those with
  // pass_through[id] != 0 never block the segment, id being the triangle's
  // index for the geometry's own triangles and (for instances) the table's
  // entry of its material, see pass_through_table; `crossed` is set to
  // true when the segment meets one (and left alone otherwise). Triangles
  // past the end of pass_through block. Lets the ray tracer test opaque
  // occluders with an any-hit query and walk through transmissive surfaces
  // only where the segment actually crosses one.
  bool occluded(const glm::vec3& origin, const glm::vec3& direction, float t_max,
                std::span<const std::uint8_t> pass_through, bool& crossed) const;

  // The pass_through table of the queries above: one entry per triangle of
  // the geometry's own arrays (by its material), then one per material (for
  // the instances' triangles), from by_material (one flag per material).
  static std::vector<std::uint8_t> pass_through_table(const SceneGeometry& geometry,
                                                      std::span<const std::uint8_t> by_material);

  // A segment origin + t * direction, t in [0, t_max], for batched occlusion.
  struct Segment {
    glm::vec3 origin;
    glm::vec3 direction;
    float t_max;
  };
  // occluded(..., pass_through, crossed) for many segments at once through
  // Embree's ray streams (rtcOccluded1M): blocked[i] = 1 where segment i is
  // blocked, and with a non-empty pass_through crossed[i] = 1 where it met a
  // pass-through triangle (else 0). `coherent` as for intersect below.
  // `blocked` (and `crossed`, when pass_through is given) must be as long as
  // `segments`.
  void occluded(std::span<const Segment> segments, std::span<std::uint8_t> blocked,
                std::span<const std::uint8_t> pass_through, std::span<std::uint8_t> crossed,
                bool coherent = false) const;

  // Nearest hits of many rays at once through Embree's ray streams
  // (rtcIntersect1M), all with the same [t_min, t_max]. `coherent` tells
  // Embree that neighbouring rays travel alike (primary rays of a tile),
  // which lets it trace them as packets. `hits` must be as long as `rays`.
  void intersect(std::span<const Ray> rays, std::span<Hit> hits, float t_min = 0.0f,
                 float t_max = std::numeric_limits<float>::infinity(),
                 bool coherent = false) const;

  // --- Packet queries ---
  //
  // The same queries through Embree's packet calls (rtcIntersect8/4,
  // rtcOccluded8/4 at the widest of those this CPU runs natively, see
  // packet_width): the rays are grouped into packets in the order `order`
  // (distinct ray indices, all of them or a part: packet j holds rays
  // order[jK] .. order[jK + K - 1]; the others are left alone), so the
  // caller decides which rays travel together,
  // e.g. a small block of pixels or the feelers to one light. Results are
  // stored at the rays' own indices. Each ray's answer is the one the
  // single-ray and stream queries give (Embree intersects every lane
  // alone); only the work shared between lanes changes.
  //
  // Nearest hits for t in [0, +infinity).
  void intersect_packets(std::span<const Ray> rays, std::span<const std::uint32_t> order, std::span<Hit> hits,
                         bool coherent) const;
  // Nearest hits for t in [0, segment.t_max].
  void intersect_packets(std::span<const Segment> segments, std::span<const std::uint32_t> order,
                         std::span<Hit> hits, bool coherent) const;
  // occluded(segments, blocked, pass_through, crossed, coherent) in packets.
  void occluded_packets(std::span<const Segment> segments, std::span<const std::uint32_t> order,
                        std::span<std::uint8_t> blocked, std::span<const std::uint8_t> pass_through,
                        std::span<std::uint8_t> crossed, bool coherent) const;
  // Rays per packet: 8 with AVX or AVX2 (and on AVX-512 CPUs, whose kernels
  // the device does not use: ray_scene.cpp, create_device, says why), 4 with
  // SSE; 1 when Embree was built without packet support (the packet queries
  // then trace one ray at a time).
  int packet_width() const { return packet_width_; }

  // --- The self-intersection offset ---
  //
  // A hit point computed as origin + t * direction in float is off the true
  // surface by a few ulps of the coordinates involved: of the point itself
  // (the rounding of p) and of the distances travelled and the vertex
  // coordinates the triangle was intersected with (both bounded by the
  // scene's extent). A secondary ray started exactly at p may therefore hit
  // its own triangle again at t ~ 0 ("shadow acne"). Instead of a fixed
  // epsilon (1e-4 is far too large for a millimetre-sized scene and far too
  // small for one at 1e6 units), the origin is pushed along the geometric
  // normal by
  //     offset_distance(p) = kOffsetScale * (max_i |p_i| + extent)
  // where extent is the largest side of the scene's bounding box and
  // kOffsetScale = 2^-18 (about 32 float ulps at that magnitude: float's
  // relative precision is 2^-23, and triangle intersection and the hit
  // position each add a few ulps). The offset is relative, so scaling a
  // scene by any factor scales it with the scene.
  static constexpr float kOffsetScale = 1.0f / 262144.0f;  // 2^-18

  // Which side of the surface a new ray leaves from: `front` is the side the
  // geometric normal points to.
  enum class Side { front, back };

  // p moved off its surface by offset_distance(p) along +geometric_normal
  // (front) or -geometric_normal (back). geometric_normal must be unit.
  // A reflected or shadow ray leaves from the side the incoming ray came
  // from; a transmitted ray from the other.
  glm::vec3 offset_ray_origin(const glm::vec3& p, const glm::vec3& geometric_normal,
                              Side side) const;
  float offset_distance(const glm::vec3& p) const;

  std::size_t triangle_count() const { return triangle_count_; }

  // Implementation detail: the RTCDevice and what its callbacks record.
  struct Device;
  // Implementation detail: each instance's materials, for pass_through ids.
  struct InstanceMaterials {
    std::uint32_t own_triangles = 0;          // the geometry's own triangles
    std::vector<std::uint32_t> first;         // per instance, into materials
    std::vector<std::uint32_t> mesh;          // per instance, its shared mesh
    std::vector<std::uint32_t> materials;     // each instance's slot -> material
    std::vector<std::vector<std::uint32_t>> slots;  // per shared mesh, per triangle
    // The pass_through id of a hit on `triangle` of `instance`.
    std::uint32_t id(std::uint32_t instance, std::uint32_t triangle) const {
      if (instance == SceneGeometry::kNoInstance) return triangle;
      return own_triangles + materials[first[instance] + slots[mesh[instance]][triangle]];
    }
  };
  // The largest side of the scene's bounding box (world units).
  float extent() const { return extent_; }

 private:
  void build(const SceneGeometry& geometry, Progress* progress);
  void attach_instances(const SceneGeometry& geometry);
  void release_scenes();

  std::unique_ptr<Device> device_;
  void* scene_ = nullptr;           // RTCScene, released before the device
  std::vector<void*> mesh_scenes_;  // RTCScene per shared mesh (instanced by scene_)
  std::unique_ptr<InstanceMaterials> instance_materials_;
  std::size_t triangle_count_ = 0;
  float extent_ = 0.0f;
  int packet_width_ = 1;
};

}  // namespace illum
