#include "core/raster/raster_passes.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <optional>
#include <variant>
#include <vector>

#include "core/util/memory_limit.h"
#include "core/util/progress_stages.h"

namespace illum {
namespace {

// The local terms of one colour, indexed as the passes emission, ambient,
// diffuse, specular (Pass 0 .. 3).
constexpr std::size_t kLocalTerms = 4;
using PassTerms = std::array<Rgb, kLocalTerms>;
static_assert(static_cast<std::size_t>(Pass::emission) == 0 && static_cast<std::size_t>(Pass::ambient) == 1 &&
              static_cast<std::size_t>(Pass::diffuse) == 2 && static_cast<std::size_t>(Pass::specular) == 3);

PassTerms pass_terms(const LocalTerms& t) { return {t.emission, t.ambient, t.diffuse, t.specular}; }

Rgb sum_of(const PassTerms& t) { return t[0] + t[1] + t[2] + t[3]; }

// The terms of a colour the pipeline clamps to [0,1] before interpolating
// or modulating it: per channel, scaled so that they sum to the clamped
// colour (each term keeps its share of it).
PassTerms clamped_share(PassTerms t) {
  const Rgb sum = sum_of(t);
  for (int c = 0; c < 3; ++c) {
    if (sum[c] >= 0.0f && sum[c] <= 1.0f) continue;
    const float scale = sum[c] > 1.0f ? 1.0f / sum[c] : 0.0f;
    for (Rgb& term : t) term[c] *= scale;
  }
  return t;
}

PassTerms weighted(const PassTerms& t0, const PassTerms& t1, const PassTerms& t2, float b0, float b1, float b2) {
  PassTerms out;
  for (std::size_t k = 0; k < kLocalTerms; ++k) out[k] = b0 * t0[k] + b1 * t1[k] + b2 * t2[k];
  return out;
}

// The terms of a point lit for flat or Gouraud shading: a textured
// material's modulated and added parts (GL_MODULATE with the separate
// specular colour), each clamped as the image clamps them; an untextured
// one's whole colour in `lit`, clamped under Gouraud shading (the vertex
// colour, OpenGL 2.1 section 2.14.8), not under flat (the face colour's
// clamp is the display's).
struct PointTerms {
  PassTerms lit{};
  PassTerms added{};
};

class GouraudCorners;

struct PassContext {
  const RasterPassInput& in;
  const std::vector<PreparedLight>& lights;
  Shading shading;
  bool reverses_back_faces;
  const GouraudCorners* corners;  // Gouraud shading's lit vertices
};

template <class M>
PointTerms light_point(const PassContext& ctx, const M& model, const glm::vec3& p, const glm::vec3& n,
                       std::uint32_t material) {
  const RasterPassInput& in = ctx.in;
  const SurfacePoint sp{p, n, in.camera.to_eye(p)};
  if (!in.textures.textured(material)) {
    const PassTerms t = pass_terms(local_terms(model, ctx.lights, sp, in.scene.materials[material]));
    return {ctx.shading == Shading::flat ? t : clamped_share(t), {}};
  }
  return {clamped_share(pass_terms(local_terms(model, ctx.lights, sp, in.split.modulated[material]))),
          clamped_share(pass_terms(local_terms(model, ctx.lights, sp, in.split.added[material])))};
}

bool lit_from_behind(const PassContext& ctx, std::uint32_t triangle) {
  const SceneGeometry& g = ctx.in.geometry;
  return ctx.reverses_back_faces &&
         !front_facing(ctx.in.camera, g.face_normals[triangle], g.positions[g.triangles[triangle].x]);
}

// Tile t's samples, pixel by pixel and within a pixel in the image's
// summing order (rows j, then columns i): f(sample, position, k), k
// counting the tile's samples from 0.
template <class F>
void for_each_tile_sample(const VisibilityBuffer& vis, int t, F&& f) {
  const Tile tile = vis.pixel_tile(t);
  const std::size_t block = static_cast<std::size_t>(t) * vis.tile_capacity();
  const int nx = vis.grid().nx, ny = vis.grid().ny, stride = vis.tile_sample_width();
  std::size_t k = 0;
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i, ++k) {
          const std::size_t row = block + static_cast<std::size_t>((y - tile.y0) * ny + j) * stride;
          f(vis.data()[row + static_cast<std::size_t>((x - tile.x0) * nx + i)], SamplePos{x, y, i, j}, k);
        }
}

// Gouraud shading's corner terms, each vertex lit once for every triangle
// the samples show it on, as the image's vertex colours are
// (RasterRenderer::shade_gouraud_vertices), rather than again for each run
// of samples on a triangle. Kept per vertex side (its normal, or the
// reversed one of a lit back face) for one material: the lowest index of
// the visible triangles' that use it there (an atomic minimum, so the same
// for any thread count). A corner of a triangle of another material (a
// material boundary) is lit where it is met; either way its terms are the
// same bits.
class GouraudCorners {
 public:
  GouraudCorners(const PassContext& ctx, Progress& progress);

  // Vertex v's terms on side `back` for `material`, null if not kept.
  const PointTerms* find(std::uint32_t v, bool back, std::uint32_t material) const {
    const std::uint32_t slot = slot_[2 * static_cast<std::size_t>(v) + (back ? 1 : 0)];
    return slot != kNone && corners_[slot].material == material ? &corners_[slot].terms : nullptr;
  }

 private:
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  static constexpr std::size_t kChunk = std::size_t{1} << 14;
  struct Corner {
    std::uint32_t vertex, material;
    bool back;
    PointTerms terms;
  };
  void find_needed(const PassContext& ctx, Progress& progress);

  std::vector<std::uint32_t> slot_;  // per vertex side: its Corner, kNone if no sample needs it
  std::vector<Corner> corners_;
};

void GouraudCorners::find_needed(const PassContext& ctx, Progress& progress) {
  // slot_ first holds each side's lowest material, then its Corner.
  const SceneGeometry& g = ctx.in.geometry;
  const VisibilityBuffer& vis = ctx.in.visibility;
  check_memory(2 * g.positions.size(), sizeof(std::uint32_t), "geometry.positions", "Gouraud pass corners");
  slot_.assign(2 * g.positions.size(), kNone);
  parallel_for(static_cast<std::size_t>(vis.tile_count()), ctx.in.scene.render.threads, progress, [&](std::size_t t) {
    std::uint32_t last = no_triangle;
    for_each_tile_sample(vis, static_cast<int>(t), [&](const VisibilitySample& s, SamplePos, std::size_t) {
      if (s.triangle == last || s.triangle == no_triangle) return;
      last = s.triangle;
      const std::uint32_t material = g.triangle_material[s.triangle];
      const std::size_t side = lit_from_behind(ctx, s.triangle) ? 1 : 0;
      for (int k = 0; k < 3; ++k) {
        std::atomic_ref<std::uint32_t> slot(slot_[2 * static_cast<std::size_t>(g.triangles[s.triangle][k]) + side]);
        std::uint32_t current = slot.load(std::memory_order_relaxed);
        while (material < current && !slot.compare_exchange_weak(current, material, std::memory_order_relaxed)) {
        }
      }
    });
  });
  for (std::size_t e = 0; e < slot_.size(); ++e) {
    if (slot_[e] == kNone) continue;
    corners_.push_back({static_cast<std::uint32_t>(e / 2), slot_[e], e % 2 == 1, {}});
    slot_[e] = static_cast<std::uint32_t>(corners_.size() - 1);
  }
}

GouraudCorners::GouraudCorners(const PassContext& ctx, Progress& progress) {
  ProgressStages stages(progress);
  stages.enter(0.0, 0.3);
  find_needed(ctx, progress);
  stages.enter(0.3, 1.0);
  const SceneGeometry& g = ctx.in.geometry;
  const std::size_t chunks = (corners_.size() + kChunk - 1) / kChunk;
  parallel_for(chunks, ctx.in.scene.render.threads, progress, [&](std::size_t c) {
    std::visit(
        [&](const auto& model) {
          const std::size_t end = std::min(corners_.size(), (c + 1) * kChunk);
          for (std::size_t k = c * kChunk; k < end; ++k) {
            Corner& corner = corners_[k];
            const glm::vec3& n = g.normals[corner.vertex];
            corner.terms = light_point(ctx, model, g.positions[corner.vertex], corner.back ? -n : n, corner.material);
          }
        },
        ctx.in.illumination.model());
  });
}

// One sample's passes for one model. Flat and Gouraud keep the terms of the
// last triangle (its centroid, or its corners), as the image's SampleShader
// keeps its colours: samples come in runs on one triangle.
template <class M>
class PassShader {
 public:
  PassShader(const PassContext& ctx, const M& model) : ctx_(ctx), model_(model) {}

  void shade(const VisibilitySample& s, SamplePos at, PassSamples& out, std::size_t k) {
    const SceneGeometry& g = ctx_.in.geometry;
    const std::uint32_t id = s.triangle;
    const glm::uvec3 tri = g.triangles[id];
    const glm::vec3& face_normal = g.face_normals[id];
    const bool back = lit_from_behind(ctx_, id);
    // As the image's Phong branch interpolates them.
    const float b0 = 1.0f - s.b1 - s.b2;
    const glm::vec3 p = b0 * g.positions[tri.x] + s.b1 * g.positions[tri.y] + s.b2 * g.positions[tri.z];
    const glm::vec3 ni = b0 * g.normals[tri.x] + s.b1 * g.normals[tri.y] + s.b2 * g.normals[tri.z];
    const float len = glm::length(ni);
    glm::vec3 n = ctx_.shading != Shading::flat && len > 0.0f ? ni / len : face_normal;
    if (back) n = -n;
    const std::uint32_t material = g.triangle_material[id];
    const CameraModel& camera = ctx_.in.camera;
    out.surfaces[k] = {glm::dot(p - camera.eye(), -camera.backward()), n, g.triangle_object[id] + 1, material + 1};
    PassTerms terms;
    if (ctx_.shading == Shading::phong) {
      terms = pass_terms(local_terms(model_, ctx_.lights, {p, n, camera.to_eye(p)}, phong_material(s, at, material)));
    } else {
      if (id != cached_) cache_triangle(id, tri, material, back);
      const bool flat = ctx_.shading == Shading::flat;
      const auto at_sample = [&](PassTerms PointTerms::*part) {
        if (flat) return corner_[0].*part;
        return weighted(corner_[0].*part, corner_[1].*part, corner_[2].*part, b0, s.b1, s.b2);
      };
      terms = at_sample(&PointTerms::lit);
      if (textured_) modulate(s, at, material, terms, at_sample(&PointTerms::added));
    }
    for (std::size_t q = 0; q < kLocalTerms; ++q) out.term(k, static_cast<Pass>(q)) = terms[q];
  }

 private:
  const Material& phong_material(const VisibilitySample& s, SamplePos at, std::uint32_t material) {
    const RasterPassInput& in = ctx_.in;
    if (!in.textures.textured(material)) return in.scene.materials[material];
    return in.textures.at(in.scene.materials, material, footprint(s, at), scratch_);
  }

  TextureFootprint footprint(const VisibilitySample& s, SamplePos at) const {
    const TriangleUvMap map = MaterialTextures::triangle_map(ctx_.in.geometry, SceneGeometry::kNoInstance, s.triangle);
    return sample_footprint(ctx_.in.visibility, ctx_.in.camera, map, s, at);
  }

  // Flat: the centroid's terms in corner_[0]; Gouraud: each corner's, the
  // kept vertex's (GouraudCorners) or, on a material boundary, lit here.
  void cache_triangle(std::uint32_t id, const glm::uvec3& tri, std::uint32_t material, bool back) {
    const SceneGeometry& g = ctx_.in.geometry;
    textured_ = ctx_.in.textures.textured(material);
    if (ctx_.shading == Shading::flat) {
      const glm::vec3 centroid = (g.positions[tri.x] + g.positions[tri.y] + g.positions[tri.z]) * (1.0f / 3.0f);
      corner_[0] = light_point(ctx_, model_, centroid, back ? -g.face_normals[id] : g.face_normals[id], material);
    } else {
      for (int k = 0; k < 3; ++k) {
        const PointTerms* kept = ctx_.corners->find(tri[k], back, material);
        const glm::vec3& n = g.normals[tri[k]];
        corner_[k] = kept ? *kept : light_point(ctx_, model_, g.positions[tri[k]], back ? -n : n, material);
      }
    }
    cached_ = id;
  }

  // GL_MODULATE with the separate specular colour: the kd texture times
  // the primary terms, plus the secondary ones.
  void modulate(const VisibilitySample& s, SamplePos at, std::uint32_t material, PassTerms& terms,
                const PassTerms& added) const {
    const Rgb t = ctx_.in.textures.kd_factor(material, footprint(s, at));
    for (std::size_t q = 0; q < kLocalTerms; ++q) terms[q] = t * terms[q] + added[q];
  }

  const PassContext& ctx_;
  const M& model_;
  TexturedMaterial scratch_;
  std::uint32_t cached_ = no_triangle;
  bool textured_ = false;
  PointTerms corner_[3]{};
};

// Tile t's samples, box-filtered as the image's.
template <class M>
void shade_pass_tile(const PassContext& ctx, const M& model, int t, PassBuffers& out) {
  const VisibilityBuffer& vis = ctx.in.visibility;
  const Tile tile = vis.pixel_tile(t);
  const std::size_t per_pixel = static_cast<std::size_t>(vis.grid().nx * vis.grid().ny);
  const std::size_t pixels = static_cast<std::size_t>(tile.x1 - tile.x0) * static_cast<std::size_t>(tile.y1 - tile.y0);
  PassSamples samples(pixels * per_pixel);
  PassShader<M> shader(ctx, model);
  for_each_tile_sample(vis, t, [&](const VisibilitySample& s, SamplePos at, std::size_t k) {
    if (s.triangle == no_triangle)
      samples.term(k, Pass::background) = ctx.in.scene.background;
    else
      shader.shade(s, at, samples, k);
  });
  filter_pass_tile(tile, static_cast<int>(per_pixel), samples, out);
}

}  // namespace

void shade_raster_passes(const RasterPassInput& in, PassBuffers& out, Progress& progress) {
  const Illumination& illumination = in.illumination;
  const Shading shading = in.scene.render.shading;
  PassContext ctx{in, illumination.lights(), shading, illumination.reverses_back_faces(), nullptr};
  ProgressStages stages(progress);
  std::optional<GouraudCorners> corners;
  if (shading == Shading::gouraud) {
    stages.enter(0.0, 0.2);
    ctx.corners = &corners.emplace(ctx, progress);
  }
  stages.enter(shading == Shading::gouraud ? 0.2 : 0.0, 1.0);
  const VisibilityBuffer& vis = in.visibility;
  parallel_for(static_cast<std::size_t>(vis.tile_count()), in.scene.render.threads, progress, [&](std::size_t t) {
    std::visit([&](const auto& model) { shade_pass_tile(ctx, model, static_cast<int>(t), out); },
               illumination.model());
  });
}

}  // namespace illum
