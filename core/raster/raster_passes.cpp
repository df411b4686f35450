#include "core/raster/raster_passes.h"

#include <array>
#include <cstdint>
#include <variant>
#include <vector>

namespace illum {
namespace {

// The local terms of one colour, indexed as the passes emission, ambient,
// diffuse, specular (Pass 0 .. 3).
constexpr std::size_t kLocalTerms = 4;
using LocalTerms = std::array<Rgb, kLocalTerms>;
static_assert(static_cast<std::size_t>(Pass::specular) + 1 == kLocalTerms);

Rgb sum_of(const LocalTerms& t) { return t[0] + t[1] + t[2] + t[3]; }

// The model's colour at p split into its terms: what shade_point adds up,
// split as the ray tracer splits it (WhittedIntegrator::add_unshadowed_terms
// and add_feeler_terms), so the terms sum to shade_point to float rounding.
template <class M>
LocalTerms local_terms(const M& model, const std::vector<PreparedLight>& lights, const SurfacePoint& p,
                       const Material& m) {
  LocalTerms t{model.emission(m), Rgb(0.0f), Rgb(0.0f), Rgb(0.0f)};
  t[1] = model.unshadowed(lights, p, m) - t[0];
  for (const PreparedLight& light : lights) {
    const LightFactors f = model.light_factors(light, p);
    if (f.specular_scale == 0.0f) continue;
    const float power = specular_power(f, m);
    const Rgb specular = model.specular_with(power, light, m);
    t[3] += specular;
    t[2] += model.direct_with(f, power, light, m) - specular;
  }
  return t;
}

// The terms of a colour the pipeline clamps to [0,1] before interpolating
// or modulating it: per channel, scaled so that they sum to the clamped
// colour (each term keeps its share of it).
LocalTerms clamped_share(LocalTerms t) {
  const Rgb sum = sum_of(t);
  for (int c = 0; c < 3; ++c) {
    if (sum[c] >= 0.0f && sum[c] <= 1.0f) continue;
    const float scale = sum[c] > 1.0f ? 1.0f / sum[c] : 0.0f;
    for (Rgb& term : t) term[c] *= scale;
  }
  return t;
}

LocalTerms weighted(const LocalTerms (&corner)[3], float b0, float b1, float b2) {
  LocalTerms out;
  for (std::size_t k = 0; k < kLocalTerms; ++k) out[k] = b0 * corner[0][k] + b1 * corner[1][k] + b2 * corner[2][k];
  return out;
}

struct PassContext {
  const RasterPassInput& in;
  const std::vector<PreparedLight>& lights;
  Shading shading;
  bool reverses_back_faces;
};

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
    const bool back = ctx_.reverses_back_faces && !front_facing(ctx_.in.camera, face_normal, g.positions[tri.x]);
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
    LocalTerms terms;
    if (ctx_.shading == Shading::phong) {
      terms = local_terms(model_, ctx_.lights, {p, n, camera.to_eye(p)}, phong_material(s, at, material));
    } else {
      if (id != cached_) cache_triangle(id, tri, material, back);
      const bool flat = ctx_.shading == Shading::flat;
      terms = flat ? corner_[0] : weighted(corner_, b0, s.b1, s.b2);
      if (textured_) modulate(s, at, material, terms, flat ? added_[0] : weighted(added_, b0, s.b1, s.b2));
    }
    for (std::size_t q = 0; q < kLocalTerms; ++q) out.term(k, static_cast<Pass>(q)) = terms[q];
  }

 private:
  LocalTerms lit(const glm::vec3& p, const glm::vec3& n, const Material& m) const {
    return local_terms(model_, ctx_.lights, {p, n, ctx_.in.camera.to_eye(p)}, m);
  }

  const Material& phong_material(const VisibilitySample& s, SamplePos at, std::uint32_t material) {
    const RasterPassInput& in = ctx_.in;
    if (!in.textures.textured(material)) return in.scene.materials[material];
    return in.textures.at(in.scene.materials, material, footprint(s, at), scratch_);
  }

  TextureFootprint footprint(const VisibilitySample& s, SamplePos at) const {
    const TriangleUvMap map = MaterialTextures::triangle_map(ctx_.in.geometry, SceneGeometry::kNoInstance, s.triangle);
    return sample_footprint(ctx_.in.visibility, ctx_.in.camera, map, s, at);
  }

  // Flat: the centroid's terms in corner_[0]; Gouraud: each corner's, each
  // the clamped vertex colour's share. Textured materials: the modulated
  // part's and the added part's, each clamped, as the image lights them.
  void cache_triangle(std::uint32_t id, const glm::uvec3& tri, std::uint32_t material, bool back) {
    const SceneGeometry& g = ctx_.in.geometry;
    textured_ = ctx_.in.textures.textured(material);
    const auto at_point = [&](const glm::vec3& p, const glm::vec3& n, int k) {
      if (!textured_) {
        const LocalTerms t = lit(p, n, ctx_.in.scene.materials[material]);
        corner_[k] = ctx_.shading == Shading::flat ? t : clamped_share(t);
        return;
      }
      corner_[k] = clamped_share(lit(p, n, ctx_.in.split.modulated[material]));
      added_[k] = clamped_share(lit(p, n, ctx_.in.split.added[material]));
    };
    if (ctx_.shading == Shading::flat) {
      const glm::vec3 centroid = (g.positions[tri.x] + g.positions[tri.y] + g.positions[tri.z]) * (1.0f / 3.0f);
      at_point(centroid, back ? -g.face_normals[id] : g.face_normals[id], 0);
    } else {
      for (int k = 0; k < 3; ++k) at_point(g.positions[tri[k]], back ? -g.normals[tri[k]] : g.normals[tri[k]], k);
    }
    cached_ = id;
  }

  // GL_MODULATE with the separate specular colour: the kd texture times
  // the primary terms, plus the secondary ones.
  void modulate(const VisibilitySample& s, SamplePos at, std::uint32_t material, LocalTerms& terms,
                const LocalTerms& added) const {
    const Rgb t = ctx_.in.textures.kd_factor(material, footprint(s, at));
    for (std::size_t q = 0; q < kLocalTerms; ++q) terms[q] = t * terms[q] + added[q];
  }

  const PassContext& ctx_;
  const M& model_;
  TexturedMaterial scratch_;
  std::uint32_t cached_ = no_triangle;
  bool textured_ = false;
  LocalTerms corner_[3]{}, added_[3]{};
};

// Tile t's samples, pixel by pixel and within a pixel in the image's
// summing order (rows j, then columns i), then box-filtered.
template <class M>
void shade_pass_tile(const PassContext& ctx, const M& model, int t, PassBuffers& out) {
  const VisibilityBuffer& vis = ctx.in.visibility;
  const Tile tile = vis.pixel_tile(t);
  const std::size_t block = static_cast<std::size_t>(t) * vis.tile_capacity();
  const int nx = vis.grid().nx, ny = vis.grid().ny, stride = vis.tile_sample_width();
  const std::size_t pixels = static_cast<std::size_t>(tile.x1 - tile.x0) * static_cast<std::size_t>(tile.y1 - tile.y0);
  PassSamples samples(pixels * static_cast<std::size_t>(nx * ny));
  PassShader<M> shader(ctx, model);
  std::size_t k = 0;
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i, ++k) {
          const std::size_t row = block + static_cast<std::size_t>((y - tile.y0) * ny + j) * stride;
          const VisibilitySample& s = vis.data()[row + static_cast<std::size_t>((x - tile.x0) * nx + i)];
          if (s.triangle == no_triangle)
            samples.term(k, Pass::background) = ctx.in.scene.background;
          else
            shader.shade(s, SamplePos{x, y, i, j}, samples, k);
        }
  filter_pass_tile(tile, nx * ny, samples, out);
}

}  // namespace

void shade_raster_passes(const RasterPassInput& in, PassBuffers& out, Progress& progress) {
  const Illumination& illumination = in.illumination;
  const PassContext ctx{in, illumination.lights(), in.scene.render.shading, illumination.reverses_back_faces()};
  const VisibilityBuffer& vis = in.visibility;
  parallel_for(static_cast<std::size_t>(vis.tile_count()), in.scene.render.threads, progress, [&](std::size_t t) {
    std::visit([&](const auto& model) { shade_pass_tile(ctx, model, static_cast<int>(t), out); },
               illumination.model());
  });
}

}  // namespace illum
