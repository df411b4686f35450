#include "core/raytrace/ray_tracer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/film/tile_loop.h"
#include "core/geometry/camera_model.h"
#include "core/geometry/sample_grid.h"
#include "core/raytrace/optics.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum {

// ---------------------------------------------------------------------------
// The Whitted recursion.

namespace {

float max_component(const Rgb& c) { return std::max({c.r, c.g, c.b}); }

// The barycentric point (1 - u - v) v0 + u v1 + v v2 of a hit on triangle
// w: on the triangle's plane to within the rounding of its vertices, which
// is more accurate than origin + t * direction far from the ray's origin.
glm::vec3 hit_position(const WorldTriangle& w, const RayScene::Hit& hit) {
  const float b0 = 1.0f - hit.u - hit.v;
  return b0 * w.positions[0] + hit.u * w.positions[1] + hit.v * w.positions[2];
}

// The smooth shading normal at a hit on w: the barycentric interpolation of
// the vertex normals, renormalized; the geometric normal where there are
// none (`vertex_normals` false) or they cancel.
glm::vec3 shading_normal(const WorldTriangle& w, bool vertex_normals, const RayScene::Hit& hit) {
  if (!vertex_normals) return w.face_normal;
  const float b0 = 1.0f - hit.u - hit.v;
  const glm::vec3 n = b0 * w.normals[0] + hit.u * w.normals[1] + hit.v * w.normals[2];
  const float len = glm::length(n);
  return len > 0.0f && std::isfinite(len) ? n / len : w.face_normal;
}

// The normal facing a ray travelling along `d` for reflection, refraction
// and Fresnel: the shading normal turned towards the ray, unless
// interpolation turned it away from the ray (then the geometric one).
glm::vec3 facing_normal(const glm::vec3& ns, const glm::vec3& ng, bool front, const glm::vec3& d) {
  const glm::vec3 n = front ? ns : -ns;
  if (glm::dot(n, d) < 0.0f) return n;
  return front ? ng : -ng;
}

// The weights of the secondary rays at a surface: the reflection ray's
// rho_rg and the transmission ray's rho_tg (before the tint). With fresnel
// the surface reflects F transmit besides its own `reflect` and transmits
// (1 - F) transmit; when the transmission ray cannot leave (total internal
// reflection: `refracts` false) its whole share is reflected.
struct SecondaryWeights {
  Rgb reflect;
  float transmit;
};
SecondaryWeights secondary_weights(const Material& m, float cos_i, float n1, float n2, bool refracts) {
  SecondaryWeights w{Rgb(m.reflect), m.transmit};
  if (m.fresnel && w.transmit > 0.0f) {
    const float f = fresnel_reflectance(cos_i, n1, n2);
    w.reflect += f * w.transmit;
    w.transmit *= 1.0f - f;
  }
  if (w.transmit > 0.0f && !refracts) {
    w.reflect += w.transmit;
    w.transmit = 0.0f;
  }
  return w;
}

// Shirley and Chiu's concentric map of the square [-1,1]^2 onto the unit
// disk ("A Low Distortion Map Between Disk and Square", 1997): strata of the
// square stay compact strata of the disk.
glm::vec2 concentric_disk(float a, float b) {
  if (a == 0.0f && b == 0.0f) return glm::vec2(0.0f);
  constexpr float quarter_pi = 0.785398163f;
  if (std::abs(a) > std::abs(b)) {
    const float phi = quarter_pi * (b / a);
    return a * glm::vec2(std::cos(phi), std::sin(phi));
  }
  const float phi = 2.0f * quarter_pi - quarter_pi * (a / b);
  return b * glm::vec2(std::cos(phi), std::sin(phi));
}

// The sample points of an area light, as offsets from its centre: the
// centres of an n x n grid of equal cells over the rectangle spanned by u
// and v (no jitter, so every render and POV-Ray's area_light agree), or that
// grid mapped onto the disk.
std::vector<glm::vec3> area_offsets(const LightArea& area, int n) {
  std::vector<glm::vec3> out;
  out.reserve(static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float a = (i + 0.5f) / n - 0.5f, b = (j + 0.5f) / n - 0.5f;  // in [-1/2, 1/2]
      const glm::vec2 q = area.shape == LightArea::Shape::disk ? 0.5f * concentric_disk(2.0f * a, 2.0f * b)
                                                                 : glm::vec2(a, b);
      out.push_back(q.x * area.u + q.y * area.v);
    }
  return out;
}

// A feeler crossing more surfaces than this is taken as blocked (only a
// pathological mesh gets here; it keeps every query finite).
constexpr int kMaxFeelerCrossings = 4096;

// The packet path polls for cancellation between runs of this many rays or
// feelers (a few milliseconds of work).
constexpr std::size_t kPollRays = 4096;

}  // namespace

WhittedIntegrator::WhittedIntegrator(const Scene& scene, const SceneGeometry& geometry, const RayScene& rays,
                                     const Illumination& illumination, RayQueries queries)
    : scene_(scene),
      geometry_(geometry),
      rays_(rays),
      illumination_(illumination),
      queries_(queries),
      textures_(scene) {
  std::vector<std::uint8_t> by_material(scene.materials.size());
  for (std::size_t i = 0; i < scene.materials.size(); ++i) by_material[i] = scene.materials[i].transmit > 0.0f;
  for (std::uint32_t m : geometry.triangle_material)
    if (by_material[m]) {
      any_transmissive_ = true;
      break;
    }
  for (const InstanceGeometry& instance : geometry.instances)
    for (std::uint32_t m : instance.materials) any_transmissive_ = any_transmissive_ || by_material[m] != 0;
  // Area lights in world space (eye-space lights cannot have one), in the
  // order of Illumination::lights(), which follows the scene's.
  area_offsets_.resize(illumination.lights().size());
  for (std::size_t i = 0; i < scene.lights.size() && i < area_offsets_.size(); ++i)
    if (scene.lights[i].area) area_offsets_[i] = area_offsets(*scene.lights[i].area, scene.render.area_samples);
  // Feelers are grouped into packets by slot: one per point light, one per
  // sample point of an area light.
  slot_base_.resize(area_offsets_.size());
  for (std::size_t i = 0; i < area_offsets_.size(); ++i) {
    slot_base_[i] = slots_;
    slots_ += static_cast<std::uint32_t>(std::max<std::size_t>(1, area_offsets_[i].size()));
  }
  if (any_transmissive_) {
    transmissive_ = RayScene::pass_through_table(geometry, by_material);
  }
}

Rgb WhittedIntegrator::transmittance(glm::vec3 origin, const glm::vec3& direction, float distance,
                                     RayCounts& counts) const {
  ++counts.shadow;
  if (!any_transmissive_) return rays_.occluded(origin, direction, distance) ? Rgb(0.0f) : Rgb(1.0f);
  // First an any-hit query for opaque occluders (the common case ends here),
  // then, only if it crossed a transmissive surface, the walk.
  bool crossed = false;
  if (rays_.occluded(origin, direction, distance, transmissive_, crossed)) return Rgb(0.0f);
  if (!crossed) return Rgb(1.0f);
  return walk_transmissive(origin, direction, distance, counts);
}

Rgb WhittedIntegrator::feeler_crossing(const Material& m, const WorldTriangle& w, const RayScene::Hit& hit,
                                       const glm::vec3& direction) const {
  Rgb pass = m.transmit * m.tint;
  if (!m.fresnel) return pass;
  // The feeler is not refracted: it stands for the refracted path between
  // the same two points, whose angles outside the glass are the feeler's
  // angles. Fresnel's reflectance is the same both ways through a boundary
  // (F(phi, 1 -> n) = F(phi', n -> 1)), so F is taken on the air side at
  // every crossing, entering or leaving: a slab passes (1 - F)^2, as the
  // eye ray through it does.
  const glm::vec3& ng = w.face_normal;
  const bool front = glm::dot(direction, ng) < 0.0f;
  const glm::vec3 n = facing_normal(shading_normal(w, geometry_.has_vertex_normals(hit.instance), hit), ng, front,
                                    direction);
  return pass * (1.0f - fresnel_reflectance(-glm::dot(direction, n), 1.0f, m.ior));
}

// A feeler on its way through transmissive surfaces, nearest first.
struct WhittedIntegrator::Walker {
  glm::vec3 origin;
  glm::vec3 direction;
  float remaining;  // distance left to the light
  Rgb t;            // transmittance so far
};

bool WhittedIntegrator::walk_step(Walker& w, const RayScene::Hit& hit) const {
  if (!hit.hit()) return false;
  const Material& m = scene_.materials[geometry_.triangle_material_of(hit.instance, hit.triangle)];
  if (!(m.transmit > 0.0f)) {
    w.t = Rgb(0.0f);
    return false;
  }
  // The crossed triangle in world space, once for all that is read of it.
  const WorldTriangle crossed = geometry_.world_triangle(hit.instance, hit.triangle);
  const glm::vec3& ng = crossed.face_normal;
  w.t *= feeler_crossing(m, crossed, hit, w.direction);
  if (max_component(w.t) <= 0.0f) {
    w.t = Rgb(0.0f);
    return false;
  }
  // Continue from just past the crossed surface.
  const RayScene::Side far_side = glm::dot(w.direction, ng) > 0.0f ? RayScene::Side::front : RayScene::Side::back;
  w.origin = rays_.offset_ray_origin(hit_position(crossed, hit), ng, far_side);
  w.remaining -= hit.t;
  return w.remaining > 0.0f;
}

Rgb WhittedIntegrator::walk_transmissive(glm::vec3 origin, const glm::vec3& direction, float distance,
                                         RayCounts& counts) const {
  Walker w{origin, direction, distance, Rgb(1.0f)};
  for (int crossing = 0; crossing < kMaxFeelerCrossings; ++crossing) {
    ++counts.shadow;
    if (!walk_step(w, rays_.intersect({w.origin, w.direction}, 0.0f, w.remaining))) return w.t;
  }
  return Rgb(0.0f);
}

// A ray of the breadth-first evaluation: its path's factor (the product of
// rho_rg or rho_tg tint along the way) and the sample it contributes to.
struct WhittedIntegrator::PathRay {
  Ray ray;
  Rgb factor;
  std::uint32_t sample;
  int depth;
  RayCone cone;
  // For passes: the term of its sample this ray's light goes to, the
  // input ray's reflection or transmission term, or kLocalTerms for the
  // input ray itself (its local light is split into several).
  std::uint8_t branch = kLocalTerms;
  static constexpr std::uint8_t kLocalTerms = 0xff;
};

// A shadow feeler with what it carries: factor * Illumination::direct.
struct WhittedIntegrator::Feeler {
  Rgb contribution;
  std::uint32_t sample;
  std::uint32_t slot;  // which light (and sample point of an area light) it goes to
};

void WhittedIntegrator::add_area_feelers(std::size_t i, const SurfacePoint& sp, const Material& m,
                                         const glm::vec3& ng, const PathRay& path, Batch& batch) const {
  // Shaded from the centre, as POV-Ray's area_light does: the area
  // softens the shadow only (the highlight stays the point light's).
  const Illumination::LightTerms terms = light_terms(i, sp, m, batch);
  if (terms.direct == Rgb(0.0f)) return;
  const std::vector<glm::vec3>& offsets = area_offsets_[i];
  const float count = static_cast<float>(offsets.size());
  const Rgb carried = path.factor * (terms.direct / count);
  const DirectTerms share{path.factor * (terms.terms.diffuse / count), path.factor * (terms.terms.specular / count)};
  PreparedLight point = illumination_.lights()[i];
  const glm::vec3 centre = point.position;
  std::uint32_t slot = slot_base_[i];
  for (const glm::vec3& offset : offsets) {
    point.position = centre + offset;
    add_feeler(point, sp.position, ng, {carried, path.sample, slot++}, share, path, batch);
  }
}


// The geometry of a hit that shading and the secondary rays share.
struct WhittedIntegrator::HitSurface {
  const Material* material;
  glm::vec3 position;  // on the triangle (hit_position)
  glm::vec3 ng;        // geometric normal
  glm::vec3 ns;        // shading normal
  bool front;          // the ray arrives on the side ng points to (it enters)
  float t;             // distance along the ray
};

// The buffers of one batch, reused from batch to batch.
struct WhittedIntegrator::Batch {
  const TraceRequest* request = nullptr;  // what the batches belong to
  std::vector<PathRay> paths;  // the batch's rays
  std::vector<Ray> rays;
  std::vector<RayScene::Hit> hits;
  std::vector<RayScene::Segment> segments;  // its shadow feelers
  std::vector<Feeler> feelers;
  std::vector<std::uint8_t> blocked, crossed;
  std::vector<PathRay> children;  // its secondary rays
  TexturedMaterial scratch;       // the last textured material looked up
  // The packet path's: the order the rays were grouped into packets in,
  // where each ray's feelers start (ray k's are [feeler_begin[k],
  // feeler_begin[k + 1])), the feelers' packet order, the transmittance of
  // the feelers walked through transmissive surfaces.
  std::vector<std::uint32_t> order, feeler_begin, feeler_order, slot_start;
  std::vector<std::uint32_t> walking, identity;
  std::vector<Walker> walkers;
  std::vector<RayScene::Segment> walk_segments;
  std::vector<RayScene::Hit> walk_hits;
  std::vector<Rgb> walked;
  // With passes (TraceResult::passes): per feeler, the diffuse and
  // specular terms of its contribution and its ray's branch.
  PassSamples* passes = nullptr;
  struct FeelerTerms {
    DirectTerms terms;
    std::uint8_t branch;
  };
  std::vector<FeelerTerms> feeler_terms;
};

void WhittedIntegrator::add_feeler(const PreparedLight& light, const glm::vec3& p, const glm::vec3& ng,
                                   const Feeler& feeler, const DirectTerms& terms, const PathRay& path,
                                   Batch& batch) const {
  const LightSample s = sample_light(light, p);
  const RayScene::Side light_side = glm::dot(s.to_light, ng) >= 0.0f ? RayScene::Side::front : RayScene::Side::back;
  batch.segments.push_back({rays_.offset_ray_origin(p, ng, light_side), s.to_light, s.distance});
  batch.feelers.push_back(feeler);
  if (batch.passes) batch.feeler_terms.push_back({terms, path.branch});
}

Illumination::LightTerms WhittedIntegrator::light_terms(std::size_t i, const SurfacePoint& sp, const Material& m,
                                                        const Batch& batch) const {
  if (batch.passes) return illumination_.light_terms(i, sp, m);
  return {illumination_.direct(i, sp, m), {}};
}

void WhittedIntegrator::add_miss_terms(const PathRay& path, const Rgb& value, Batch& batch) const {
  const Pass term = path.branch == PathRay::kLocalTerms ? Pass::background : static_cast<Pass>(path.branch);
  batch.passes->term(path.sample, term) += value;
}

void WhittedIntegrator::add_surface_sample(const PathRay& path, const RayScene::Hit& hit, const HitSurface& s,
                                           Batch& batch) const {
  // Depth along the view axis: the camera's rays' t times their cosine to
  // it; rays that come from no camera give their distance.
  const CameraModel* camera = batch.request->camera;
  const float depth = camera ? hit.t * -glm::dot(path.ray.direction, camera->backward()) : hit.t;
  batch.passes->surfaces[path.sample] = {depth, lit_normal(s, path.ray.direction),
                                         geometry_.triangle_object_of(hit.instance, hit.triangle) + 1,
                                         geometry_.triangle_material_of(hit.instance, hit.triangle) + 1};
}

void WhittedIntegrator::add_unshadowed_terms(const PathRay& path, const SurfacePoint& sp, const Material& m,
                                             const Rgb& value, Batch& batch) const {
  if (path.branch != PathRay::kLocalTerms) {
    batch.passes->term(path.sample, static_cast<Pass>(path.branch)) += value;
    return;
  }
  const UnshadowedTerms terms = illumination_.unshadowed_terms(sp, m);
  batch.passes->term(path.sample, Pass::emission) += path.factor * terms.emission;
  batch.passes->term(path.sample, Pass::ambient) += path.factor * terms.ambient;
}

void WhittedIntegrator::add_feeler_terms(std::size_t f, const Rgb& transmittance, const Rgb& value,
                                         Batch& batch) const {
  const Batch::FeelerTerms& t = batch.feeler_terms[f];
  const std::uint32_t sample = batch.feelers[f].sample;
  if (t.branch != PathRay::kLocalTerms) {
    batch.passes->term(sample, static_cast<Pass>(t.branch)) += value;
    return;
  }
  batch.passes->term(sample, Pass::diffuse) += t.terms.diffuse * transmittance;
  batch.passes->term(sample, Pass::specular) += t.terms.specular * transmittance;
}


Rgb WhittedIntegrator::trace(const Ray& ray, int depth, RayCounts& counts) const {
  Rgb radiance(0.0f);
  std::uint8_t hit = 0;
  TraceRequest request;
  request.rays = std::span<const Ray>(&ray, 1);
  request.depth = depth;
  trace(request, {std::span<Rgb>(&radiance, 1), std::span<std::uint8_t>(&hit, 1), counts});
  return radiance;
}

void WhittedIntegrator::trace(const TraceRequest& request, const TraceResult& result) const {
  const std::size_t n = request.rays.size();
  if (result.radiance.size() < n || result.hit.size() < n)
    throw Error(Status::internal, "WhittedIntegrator::trace", "fewer result slots than rays");
  if (request.kept != KeptHits::none && request.kept_hits.size() != n)
    throw Error(Status::internal, "WhittedIntegrator::trace", "kept_hits differs in length from the rays");
  std::fill_n(result.radiance.begin(), n, Rgb(0.0f));
  std::fill_n(result.hit.begin(), n, std::uint8_t{0});
  if (n == 0) return;

  std::vector<std::vector<PathRay>> pending(1);
  pending[0].reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    pending[0].push_back({request.rays[i], Rgb(1.0f), static_cast<std::uint32_t>(i), request.depth, request.cone});
  Batch batch;
  batch.request = &request;
  batch.passes = result.passes;
  bool first = true;  // the input batch: the only one whose hits set result.hit
  while (!pending.empty()) {
    // Deep recursion can make one call slow: cancellation takes effect
    // between batches, and within a batch every few thousand rays (a tile's
    // primary rays at 16 samples with area lights make 100,000s of feelers).
    if (stopped(batch)) return;
    batch.paths = std::move(pending.back());
    pending.pop_back();
    nearest_hits(request, first, batch);
    if (!shade_batch(first, batch, result) || !trace_feelers(request.coherence, batch, result)) return;
    push_children(batch.children, pending);
    first = false;
  }
}

bool WhittedIntegrator::stopped(const Batch& batch) {
  return batch.request->stop && batch.request->stop->should_stop();
}

void WhittedIntegrator::nearest_hits(const TraceRequest& request, bool first, Batch& batch) const {
  const std::size_t n = batch.paths.size();
  batch.hits.resize(n);
  if (queries_ == RayQueries::packets) packet_order(request, first, batch);
  // The first batch is the input in order, so its hits line up with the
  // kept ones.
  if (first && request.kept == KeptHits::reuse) {
    std::copy(request.kept_hits.begin(), request.kept_hits.end(), batch.hits.begin());
    return;
  }
  batch.rays.resize(n);
  for (std::size_t k = 0; k < n; ++k) batch.rays[k] = batch.paths[k].ray;
  const bool coherent = request.coherence == RayCoherence::coherent;
  if (queries_ == RayQueries::packets)
    for (std::size_t begin = 0; begin < n && !stopped(batch); begin += kPollRays)
      rays_.intersect_packets(batch.rays, std::span<const std::uint32_t>(batch.order).subspan(begin, std::min(kPollRays, n - begin)),
                              batch.hits, coherent);
  else
    rays_.intersect(batch.rays, batch.hits, 0.0f, std::numeric_limits<float>::infinity(), coherent);
  if (first && request.kept == KeptHits::store)
    std::copy(batch.hits.begin(), batch.hits.end(), request.kept_hits.begin());
}

void WhittedIntegrator::packet_order(const TraceRequest& request, bool first, Batch& batch) {
  const std::size_t n = batch.paths.size();
  batch.order.resize(n);
  if (first && !request.packet_order.empty()) {
    if (request.packet_order.size() != n)
      throw Error(Status::internal, "WhittedIntegrator::trace", "packet_order differs in length from the rays");
    std::copy(request.packet_order.begin(), request.packet_order.end(), batch.order.begin());
    return;
  }
  // Secondary rays sorted (stably) by their direction's octant: rays going
  // the same way share packets (a mirror's reflections, a lens's
  // refractions).
  std::array<std::uint32_t, 9> start{};
  const auto octant = [&](std::size_t k) {
    const glm::vec3& d = batch.paths[k].ray.direction;
    return (d.x < 0.0f ? 1u : 0u) | (d.y < 0.0f ? 2u : 0u) | (d.z < 0.0f ? 4u : 0u);
  };
  for (std::size_t k = 0; k < n; ++k) ++start[octant(k) + 1];
  for (std::size_t o = 1; o < start.size(); ++o) start[o] += start[o - 1];
  for (std::size_t k = 0; k < n; ++k) batch.order[start[octant(k)]++] = static_cast<std::uint32_t>(k);
}

bool WhittedIntegrator::shade_batch(bool first, Batch& batch, const TraceResult& result) const {
  batch.segments.clear();
  batch.feelers.clear();
  batch.feeler_terms.clear();
  batch.children.clear();
  batch.feeler_begin.resize(batch.paths.size() + 1);
  for (std::size_t k = 0; k < batch.paths.size(); ++k) {
    batch.feeler_begin[k] = static_cast<std::uint32_t>(batch.segments.size());
    if (k % kPollRays == kPollRays - 1 && stopped(batch)) return false;
    const PathRay& path = batch.paths[k];
    const RayScene::Hit& hit = batch.hits[k];
    Rgb& out = result.radiance[path.sample];
    if (!hit.hit()) {  // the ray leaves the scene
      out += path.factor * scene_.background;
      if (batch.passes) add_miss_terms(path, path.factor * scene_.background, batch);
      continue;
    }
    if (first) result.hit[path.sample] = 1;
    const HitSurface surface = hit_surface(path, hit, batch);
    if (first && batch.passes) add_surface_sample(path, hit, surface, batch);
    add_local(path, surface, out, batch);
    // Secondary rays have depth + 1; past max_depth they contribute black.
    if (path.depth < scene_.render.max_depth) add_secondary(path, surface, batch.children, result.counts);
  }
  batch.feeler_begin[batch.paths.size()] = static_cast<std::uint32_t>(batch.segments.size());
  return true;
}

WhittedIntegrator::HitSurface WhittedIntegrator::hit_surface(const PathRay& path, const RayScene::Hit& hit,
                                                              Batch& batch) const {
  // The hit triangle in world space, computed once: for an instance that is
  // its three positions and normals transformed, which every value below
  // reads.
  const WorldTriangle w = geometry_.world_triangle(hit.instance, hit.triangle);
  const Material* m = &scene_.materials[w.material];
  if (textures_.textured(w.material)) {
    const std::array<glm::vec2, 3> uv = geometry_.triangle_uvs(hit.instance, hit.triangle);
    const TriangleUvMap map(w.positions[0], w.positions[1], w.positions[2], uv[0], uv[1], uv[2]);
    const TraceRequest& request = *batch.request;
    const TextureFootprint f =
        request.camera && path.depth == request.depth
            ? camera_ray_footprint(*request.camera, request.samples_per_axis, map, hit.u, hit.v, path.ray)
            : cone_footprint(map, hit.u, hit.v, path.ray.direction, path.cone.width_at(hit.t));
    m = &textures_.at(scene_.materials, w.material, f, batch.scratch);
  }
  // Inside from outside by the geometric normal: a front face is entered.
  return {m,
          hit_position(w, hit),
          w.face_normal,
          shading_normal(w, geometry_.has_vertex_normals(hit.instance), hit),
          glm::dot(path.ray.direction, w.face_normal) < 0.0f,
          hit.t};
}

glm::vec3 WhittedIntegrator::lit_normal(const HitSurface& s, const glm::vec3& d) const {
  // Phong's model (the POV-Ray references): the shading normal turned
  // towards the eye, as POV-Ray does (trace.cpp: if Ns . D > 0, Ns = -Ns),
  // which also decides back faces; where interpolation tilts it away from
  // the eye at a grazing front-face hit, the point is lit from behind, i.e.
  // unlit, as in POV-Ray. The OpenGL model keeps OpenGL's rule: the front
  // normal, reversed on back faces with two-sided lighting.
  if (illumination_.model_kind() == Model::phong) return glm::dot(s.ns, d) < 0.0f ? s.ns : -s.ns;
  return !s.front && illumination_.reverses_back_faces() ? -s.ns : s.ns;
}

void WhittedIntegrator::add_local(const PathRay& path, const HitSurface& s, Rgb& out, Batch& batch) const {
  // The unshadowed part now, each light's direct part once its feeler is
  // traced.
  const Material& m = *s.material;
  const SurfacePoint sp{s.position, lit_normal(s, path.ray.direction), -path.ray.direction};
  const Rgb unshadowed = path.factor * illumination_.unshadowed(sp, m);
  out += unshadowed;
  if (batch.passes) add_unshadowed_terms(path, sp, m, unshadowed, batch);
  const std::vector<PreparedLight>& lights = illumination_.lights();
  for (std::size_t i = 0; i < lights.size(); ++i) {
    if (!area_offsets_[i].empty()) {
      add_area_feelers(i, sp, m, s.ng, path, batch);
      continue;
    }
    const Illumination::LightTerms terms = light_terms(i, sp, m, batch);
    if (terms.direct == Rgb(0.0f)) continue;  // nothing a feeler could block
    add_feeler(lights[i], s.position, s.ng, {path.factor * terms.direct, path.sample, slot_base_[i]},
               {path.factor * terms.terms.diffuse, path.factor * terms.terms.specular}, path, batch);
  }
}

namespace {

// The term a secondary ray's light goes to: the input ray's `kind` term, or
// its parent's.
template <class PathRay>
std::uint8_t child_branch(const PathRay& parent, Pass kind) {
  return parent.branch == PathRay::kLocalTerms ? static_cast<std::uint8_t>(kind) : parent.branch;
}

}  // namespace

void WhittedIntegrator::add_secondary(const PathRay& path, const HitSurface& s, std::vector<PathRay>& children,
                                      RayCounts& counts) const {
  const Material& m = *s.material;
  if (!(max_component(Rgb(m.reflect)) > 0.0f) && !(m.transmit > 0.0f)) return;
  const Ray& ray = path.ray;
  const glm::vec3 n = facing_normal(s.ns, s.ng, s.front, ray.direction);
  const float n1 = s.front ? 1.0f : m.ior;  // the side the ray comes from
  const float n2 = s.front ? m.ior : 1.0f;
  const std::optional<glm::vec3> refracted =
      m.transmit > 0.0f ? refract_direction(ray.direction, n, n1 / n2) : std::nullopt;
  const SecondaryWeights w = secondary_weights(m, -glm::dot(ray.direction, n), n1, n2, refracted.has_value());
  if (max_component(w.reflect) > 0.0f) {
    const RayScene::Side side = s.front ? RayScene::Side::front : RayScene::Side::back;
    const glm::vec3 dir = glm::normalize(reflect_direction(ray.direction, n));
    children.push_back({{rays_.offset_ray_origin(s.position, s.ng, side), dir}, path.factor * w.reflect,
                        path.sample, path.depth + 1, path.cone.bounced(s.t),
                        child_branch(path, Pass::reflection)});
    ++counts.reflection;
  }
  if (w.transmit > 0.0f && refracted) {
    const Rgb factor = path.factor * w.transmit * m.tint;
    if (max_component(factor) > 0.0f) {
      const RayScene::Side side = s.front ? RayScene::Side::back : RayScene::Side::front;
      const glm::vec3 dir = glm::normalize(*refracted);
      children.push_back({{rays_.offset_ray_origin(s.position, s.ng, side), dir}, factor, path.sample,
                          path.depth + 1, path.cone.bounced(s.t), child_branch(path, Pass::transmission)});
      ++counts.transmission;
    }
  }
}

bool WhittedIntegrator::trace_feelers(RayCoherence coherence, Batch& batch, const TraceResult& result) const {
  // The batch's shadow feelers as one stream, or in packets.
  const std::size_t n = batch.segments.size();
  if (n == 0) return true;
  result.counts.shadow += n;
  batch.blocked.resize(n);
  batch.crossed.resize(n);
  const bool coherent = coherence == RayCoherence::coherent;
  const std::span<const std::uint8_t> pass =
      any_transmissive_ ? std::span<const std::uint8_t>(transmissive_) : std::span<const std::uint8_t>();
  const bool packets = queries_ == RayQueries::packets;
  if (packets) {
    order_feelers(batch);
    for (std::size_t begin = 0; begin < n; begin += kPollRays) {
      if (stopped(batch)) return false;
      rays_.occluded_packets(batch.segments,
                             std::span<const std::uint32_t>(batch.feeler_order).subspan(begin, std::min(kPollRays, n - begin)),
                             batch.blocked, pass, batch.crossed, coherent);
    }
    if (any_transmissive_ && !walk_packets(coherent, batch, result.counts)) return false;
  } else {
    rays_.occluded(batch.segments, batch.blocked, pass, batch.crossed, coherent);
  }
  // Added in the feelers' own order whichever way they were traced.
  for (std::size_t f = 0; f < n; ++f) {
    if (batch.blocked[f]) continue;
    Rgb& out = result.radiance[batch.feelers[f].sample];
    Rgb transmittance(1.0f);
    Rgb value = batch.feelers[f].contribution;
    if (any_transmissive_ && batch.crossed[f]) {
      const RayScene::Segment& seg = batch.segments[f];
      transmittance =
          packets ? batch.walked[f] : walk_transmissive(seg.origin, seg.direction, seg.t_max, result.counts);
      value = batch.feelers[f].contribution * transmittance;
    }
    out += value;
    if (batch.passes) add_feeler_terms(f, transmittance, value, batch);
  }
  return true;
}

void WhittedIntegrator::order_feelers(Batch& batch) const {
  // By slot (a counting sort), and within a slot in the rays' packet order:
  // a packet holds the feelers of neighbouring rays to one light point.
  std::vector<std::uint32_t>& start = batch.slot_start;
  start.assign(slots_ + 1, 0);
  for (const Feeler& f : batch.feelers) ++start[f.slot + 1];
  for (std::size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
  batch.feeler_order.resize(batch.feelers.size());
  for (std::uint32_t k : batch.order)
    for (std::uint32_t f = batch.feeler_begin[k]; f < batch.feeler_begin[k + 1]; ++f)
      batch.feeler_order[start[batch.feelers[f].slot]++] = f;
}

bool WhittedIntegrator::walk_packets(bool coherent, Batch& batch, RayCounts& counts) const {
  // Every unblocked feeler that crossed a transmissive surface walks through
  // them all at once, one crossing per round (walk_transmissive's steps).
  batch.walked.resize(batch.segments.size());
  batch.walking.clear();
  batch.walkers.clear();
  for (std::uint32_t f : batch.feeler_order) {
    if (batch.blocked[f] || !batch.crossed[f]) continue;
    const RayScene::Segment& seg = batch.segments[f];
    batch.walking.push_back(f);
    batch.walkers.push_back({seg.origin, seg.direction, seg.t_max, Rgb(1.0f)});
  }
  std::vector<std::uint32_t> active(batch.walkers.size());
  for (std::uint32_t w = 0; w < active.size(); ++w) active[w] = w;
  for (int crossing = 0; crossing < kMaxFeelerCrossings && !active.empty(); ++crossing) {
    if (stopped(batch)) return false;
    const std::size_t m = active.size();
    counts.shadow += m;
    batch.walk_segments.resize(m);
    for (std::size_t j = 0; j < m; ++j) {
      const Walker& w = batch.walkers[active[j]];
      batch.walk_segments[j] = {w.origin, w.direction, w.remaining};
    }
    batch.walk_hits.resize(m);
    if (batch.identity.size() < m)
      for (auto i = static_cast<std::uint32_t>(batch.identity.size()); i < m; ++i) batch.identity.push_back(i);
    rays_.intersect_packets(batch.walk_segments, std::span<const std::uint32_t>(batch.identity).first(m),
                            batch.walk_hits, coherent);
    std::size_t kept = 0;
    for (std::size_t j = 0; j < m; ++j)
      if (walk_step(batch.walkers[active[j]], batch.walk_hits[j])) active[kept++] = active[j];
    active.resize(kept);
  }
  for (std::uint32_t w : active) batch.walkers[w].t = Rgb(0.0f);  // crossed too many surfaces
  for (std::size_t w = 0; w < batch.walkers.size(); ++w) batch.walked[batch.walking[w]] = batch.walkers[w].t;
  return true;
}

void WhittedIntegrator::push_children(const std::vector<PathRay>& children,
                                      std::vector<std::vector<PathRay>>& pending) {
  // Child batches hold at most this many rays. A batch's children (at most
  // two per ray) become at most two batches, one of which is taken next, so
  // about one batch per depth level stays pending: with max_depth 1000 at
  // most ~25 MB. Pushed so that the first is taken next.
  constexpr std::size_t kBatch = 512;
  for (std::size_t end = children.size(); end > 0;) {
    const std::size_t begin = end > kBatch ? end - kBatch : 0;
    pending.emplace_back(children.begin() + static_cast<std::ptrdiff_t>(begin),
                         children.begin() + static_cast<std::ptrdiff_t>(end));
    end = begin;
  }
}

// ---------------------------------------------------------------------------
// The renderer.

void RayTracer::invalidate(SceneChange change) {
  if (has_change(change, SceneChange::camera | SceneChange::settings | SceneChange::geometry))
    primary_hits_.clear();
  if (has_change(change, SceneChange::geometry)) {
    ray_scene_.reset();
    ray_scene_generation_ = 0;
  }
}

std::shared_ptr<const RayScene> RayTracer::ray_scene(const SceneGeometry& geometry, Progress* progress) {
  if (ray_scene_ && ray_scene_generation_ == geometry.generation) return ray_scene_;
  ray_scene_.reset();  // let the registry free a stale scene before a new one is built
  ray_scene_ = shared_ray_scene(geometry, progress);
  ray_scene_generation_ = geometry.generation;
  return ray_scene_;
}

namespace {

// What render() accepts; everything else is refused with the setting named.
void check_render_input(const Scene& scene, const SceneGeometry& geometry) {
  const int width = scene.camera.width, height = scene.camera.height;
  if (width < 1 || height < 1)
    throw Error(Status::invalid_argument, "camera.resolution",
                "must be at least 1x1, is " + std::to_string(width) + "x" + std::to_string(height));
  if (scene.render.samples < 1)
    throw Error(Status::invalid_argument, "render.samples", "must be at least 1");
  if (scene.render.max_depth < 0)
    throw Error(Status::invalid_argument, "render.max_depth", "must be at least 0");
  if (scene.render.max_depth > RayTracer::kMaxSupportedDepth)
    throw Error(Status::unsupported, "render.max_depth",
                "is " + std::to_string(scene.render.max_depth) + "; the ray tracer supports at most " +
                    std::to_string(RayTracer::kMaxSupportedDepth) + " levels of recursion");
  if (geometry.triangle_material.size() != geometry.triangles.size() ||
      geometry.face_normals.size() != geometry.triangles.size())
    throw Error(Status::internal, "scene geometry", "per-triangle arrays differ in length from the triangles");
  for (std::size_t i = 0; i < geometry.triangle_material.size(); ++i)
    if (geometry.triangle_material[i] >= scene.materials.size())
      throw Error(Status::internal, "scene geometry",
                  "triangle " + std::to_string(i) + " has material " +
                      std::to_string(geometry.triangle_material[i]) + " of " +
                      std::to_string(scene.materials.size()));
  // Per worker: a tile's primary rays with their radiance and hit flags, and
  // the batch buffers (about 128 bytes per primary ray in all).
  const std::uint64_t tile_rays = static_cast<std::uint64_t>(RayTracer::kTileSize) * RayTracer::kTileSize *
                                  static_cast<std::uint64_t>(scene.render.samples);
  check_memory(tile_rays * static_cast<std::uint64_t>(resolve_thread_count(scene.render.threads)), 128,
               "render.samples", "the ray tracer's per-tile buffers");
}

// The primary rays of `tile` (row by row, `samples` per pixel) in blocks of
// about 16 rays: 4 x 4 pixels with one sample, 2 x 2 with up to 7, single
// pixels with more, so that a packet's rays are neighbours.
std::vector<std::uint32_t> block_order(const Tile& tile, int samples) {
  const int w = tile.x1 - tile.x0, h = tile.y1 - tile.y0;
  const int side = samples == 1 ? 4 : samples < 8 ? 2 : 1;
  std::vector<std::uint32_t> order;
  order.reserve(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * static_cast<std::size_t>(samples));
  for (int by = 0; by < h; by += side)
    for (int bx = 0; bx < w; bx += side)
      for (int y = by; y < std::min(by + side, h); ++y)
        for (int x = bx; x < std::min(bx + side, w); ++x)
          for (int s = 0; s < samples; ++s)
            order.push_back(static_cast<std::uint32_t>((y * w + x) * samples + s));
  return order;
}

}  // namespace

// What the tiles of one render share.
struct RayTracer::Frame {
  const CameraModel& camera;
  const SampleGrid& grid;
  RayCone cone;  // of the primary rays
  const WhittedIntegrator& integrator;
  const std::vector<Tile>& tiles;
  PrimaryHits::View* kept;
  Progress& progress;
  std::vector<RayCounts> tile_counts;
  std::vector<std::uint8_t> tile_reused;
  PassBuffers* passes = nullptr;  // the passes asked for, none if null
};

bool RayTracer::render_tile(Frame& frame, std::size_t index, std::span<glm::vec4> values) const {
  const Tile& tile = frame.tiles[index];
  RayCounts& counts = frame.tile_counts[index];
  PrimaryHits::View* kept = frame.kept;
  // The tile's primary rays, traced as one coherent batch.
  const std::vector<Ray> primary = tile_primary_rays(frame.camera, tile, frame.grid);
  const std::vector<std::uint32_t> blocks =
      queries_ == RayQueries::packets ? block_order(tile, frame.grid.count()) : std::vector<std::uint32_t>();
  TraceRequest request;
  request.rays = primary;
  request.packet_order = blocks;
  request.cone = frame.cone;
  request.camera = &frame.camera;
  request.samples_per_axis = frame.grid.nx;
  request.coherence = RayCoherence::coherent;
  request.stop = &frame.progress;
  if (kept) {
    request.kept_hits = kept->tile<0>(index);
    request.kept = kept->tile_state[index] ? KeptHits::reuse : KeptHits::store;
  }
  if (request.kept != KeptHits::reuse) counts.primary += primary.size();
  std::vector<Rgb> radiance(primary.size());
  std::vector<std::uint8_t> hit(primary.size());
  std::optional<PassSamples> passes;
  if (frame.passes) passes.emplace(primary.size());
  frame.integrator.trace(request, {radiance, hit, counts, passes ? &*passes : nullptr});
  if (frame.progress.should_stop()) return false;  // parallel_for throws Status::cancelled
  if (passes) filter_pass_tile(tile, frame.grid.count(), *passes, *frame.passes);
  if (kept) kept->tile_state[index] = 1;
  frame.tile_reused[index] = request.kept == KeptHits::reuse;
  for (std::size_t k = 0; k < primary.size(); ++k) values[k] = glm::vec4(radiance[k], hit[k] ? 1.0f : 0.0f);
  return true;
}

Image RayTracer::render_passes(const Scene& scene, const SceneGeometry& geometry, const RenderRequest& request,
                               PassBuffers& passes, Progress& progress) {
  progress.check_cancelled();
  check_render_input(scene, geometry);
  check_method_passes(request.passes, Method::raytrace, "passes");
  const int width = scene.camera.width, height = scene.camera.height;
  const std::shared_ptr<const RayScene> rays = ray_scene(geometry, &progress);
  const CameraModel camera(scene.camera, width, height);
  const Illumination illumination(scene);
  const WhittedIntegrator integrator(scene, geometry, *rays, illumination, queries_);
  const SampleGrid grid(scene.render.samples);

  Image image(width, height, Image::Uninitialized{});  // the tiles cover every pixel
  const std::vector<Tile> tiles = make_tiles(width, height, kTileSize);
  // A one-shot render keeps nothing (ViewKeeping::discard): it works in
  // per-tile buffers, as when a view would not fit the memory cap.
  PrimaryHits::View* kept =
      request.views == ViewKeeping::keep
          ? primary_hits_.find_or_add({scene.camera, grid.count(), kTileSize, geometry.generation}, tiles)
          : nullptr;
  Frame frame{camera, grid,     RayCone::primary(camera, grid.nx),    integrator,
              tiles,  kept,     progress,                             std::vector<RayCounts>(tiles.size()),
              std::vector<std::uint8_t>(tiles.size(), 0)};
  if (!request.passes.empty()) {
    // Every needed tile writes its pixels; a region's others are cropped away.
    passes = PassBuffers(request.passes, width, height, PassFill::unset);
    frame.passes = &passes;
  }
  render_tiles(tiles, tiles_to_render(tiles, scene), grid.count(), scene.render.threads, progress, image,
               [&](std::size_t index, const Tile&, std::span<glm::vec4> values) {
                 return render_tile(frame, index, values);
               });

  RayCounts total;
  for (const RayCounts& c : frame.tile_counts) total += c;
  last_counts_ = total;
  last_reused_hits_ = !tiles.empty() && std::all_of(frame.tile_reused.begin(), frame.tile_reused.end(),
                                                    [](std::uint8_t r) { return r != 0; });
  return image;
}

}  // namespace illum
