#include "core/raster/raster_renderer.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/geometry/camera_model.h"
#include "core/raster/raster_passes.h"
#include "core/raster/raster_shading.h"
#include "core/util/progress_stages.h"
#include "core/shading/illumination.h"
#include "core/texture/material_textures.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum {

TextureSplit split_textured_materials(const Scene& scene, const MaterialTextures& textures) {
  TextureSplit split;
  if (!textures.any()) return split;
  TexturedMaterial scratch;
  for (std::uint32_t i = 0; i < scene.materials.size(); ++i) {
    Material m = textures.at_means(scene.materials, i, scratch);
    split.added.push_back(m);
    m.ks = Rgb(0.0f);
    split.modulated.push_back(std::move(m));
    Material& added = split.added.back();
    added.kd = added.emission = Rgb(0.0f);
    added.ka = Rgb(0.0f);
  }
  return split;
}

TextureFootprint sample_footprint(const VisibilityBuffer& visibility, const CameraModel& camera,
                                  const TriangleUvMap& map, const VisibilitySample& s, SamplePos at) {
  const SampleGrid& grid = visibility.grid();
  const float px = static_cast<float>(at.x) + grid.offset_x(at.i), py = static_cast<float>(at.y) + grid.offset_y(at.j);
  const float step_x = 1.0f / static_cast<float>(grid.nx), step_y = 1.0f / static_cast<float>(grid.ny);
  return differential_footprint(map, s.b1, s.b2, camera.primary_ray(px, py), camera.primary_ray(px + step_x, py),
                                camera.primary_ray(px, py + step_y), RayCone::primary(camera, grid.nx));
}

namespace {

constexpr std::size_t vertex_chunk = std::size_t{1} << 15;
constexpr std::size_t triangle_chunk = std::size_t{1} << 16;
constexpr std::uint32_t no_material = std::numeric_limits<std::uint32_t>::max();
constexpr std::uint8_t need_front = 1, need_back = 2;
// The most the kept LightFactors may take (also at most a quarter of the
// memory cap): 1280 x 720 with 16 samples and 2 lights is 413 MiB, beyond
// it; such re-shades work from the visibility buffer as a fresh render does.
constexpr std::uint64_t max_factor_bytes = std::uint64_t{256} << 20;

[[gnu::always_inline]] inline Rgb clamp01(const Rgb& c) { return glm::clamp(c, Rgb(0.0f), Rgb(1.0f)); }

// What decides which side of a triangle's corners is lit: its flattened
// corners, material, face normal and first corner. A triangle of the flat
// arrays reads them from the arrays; an instance's is placed in world space
// (RasterGeometry::triangle, as the flattening places it).
struct FacingTriangle {
  glm::uvec3 corners;
  std::uint32_t material;
  glm::vec3 face_normal;
  glm::vec3 first_corner;
};

FacingTriangle facing_triangle(const RasterGeometry& g, std::uint32_t id) {
  const RasterGeometry::Part& part = g.part_of_triangle(id);
  if (part.placement != nullptr) {
    const RasterGeometry::Triangle t = g.triangle(part, id);
    return {t.corners, t.world.material, t.world.face_normal, t.world.positions[0]};
  }
  const SceneGeometry& scene = g.scene();
  const std::uint32_t source = RasterGeometry::source(part, id);
  return {RasterGeometry::corners(part, id), scene.triangle_material[source], scene.face_normals[source],
          scene.positions[scene.triangles[source].x]};
}

struct ShadeContext {
  const Scene& scene;
  const RasterGeometry& geometry;
  const std::vector<Material>& materials;
  const std::vector<PreparedLight>& lights;
  const CameraModel& camera;
  bool reverses_back_faces;
  Rgb background;
  const VisibilityBuffer& visibility;
  const std::uint32_t* vertex_material;
  const std::uint32_t* vertex_slot;  // a needed vertex's index into the colours below; null: the vertex's own
  const glm::vec3* vertex_front;
  const glm::vec3* vertex_back;
  LightFactorBuffer& factors;
  Image& image;
  const MaterialTextures& textures;
  // Flat and Gouraud shading of textured materials (GL_MODULATE with
  // GL_SEPARATE_SPECULAR_COLOR): the parts of each material the kd texture
  // multiplies and the part added after, and the vertices' added colours.
  const TextureSplit& split;
  const glm::vec3* vertex_front_added;
  const glm::vec3* vertex_back_added;
};

// Per-sample colour for one shading method. Flat keeps the colour of the
// last triangle it shaded and Gouraud its three corner colours: samples come
// in runs on one triangle, so each run looks the triangle up once.
// `Textured`: some material of the scene has a texture (false compiles the
// texturing out of the untextured scenes' per-sample loop).
template <class M, Shading S, bool Textured>
struct SampleShader {
  const ShadeContext& ctx;
  const M& model;
  TexturedMaterial& scratch;  // the material with its textures applied
  bool keep_factors = false;  // Phong: also store each sample's LightFactors
  std::uint32_t cached_triangle = no_triangle;
  Rgb cached_colour{0.0f};
  // Value-initialized ({}): the shader is an aggregate, built per tile.
  Rgb cached_corners[3]{};
  // Textured materials: the last triangle's (u, v) map, whether its
  // material is textured and the colours added after the kd texture.
  bool cached_textured = false;
  Rgb cached_added{0.0f};
  Rgb cached_added_corners[3]{};
  std::uint32_t map_triangle = no_triangle;
  TriangleUvMap map{};
  // The material of the triangle the cached colours are for.
  std::uint32_t cached_material = 0;
  // The last triangle looked up, in world space: an instance's corners are
  // placed once per run of samples on it.
  std::uint32_t world_id = no_triangle;
  WorldTriangle world_triangle{};

  const WorldTriangle& world(std::uint32_t id) {
    if (world_id != id) {
      world_triangle = ctx.geometry.triangle(id).world;
      world_id = id;
    }
    return world_triangle;
  }

  bool textured(std::uint32_t material) const { return Textured && ctx.textures.textured(material); }

  // The clamped colour of `m` at a point (flat, Gouraud: the fixed
  // pipeline clamps vertex colours, OpenGL 2.1 section 2.14.8).
  Rgb lit(const glm::vec3& p, const glm::vec3& n, const Material& m) const {
    return clamp01(shade_point(model, ctx.lights, {p, n, ctx.camera.to_eye(p)}, m));
  }

  // Corner v (a flattened vertex index) of a triangle of v's own material:
  // its colours lit once per vertex (find_needed_vertices marked it for this
  // material and side).
  Rgb kept_corner(std::uint32_t v, bool back, Rgb& added) const {
    const std::uint32_t k = ctx.vertex_slot != nullptr ? ctx.vertex_slot[v] : v;
    if (Textured && cached_textured) added = back ? ctx.vertex_back_added[k] : ctx.vertex_front_added[k];
    return back ? ctx.vertex_back[k] : ctx.vertex_front[k];
  }

  // A corner on a material boundary (its kept colours are for another
  // material), lit here at world position p with vertex normal `normal`.
  Rgb boundary_corner(const glm::vec3& p, const glm::vec3& normal, bool back, std::uint32_t material,
                      Rgb& added) const {
    const glm::vec3 n = back ? -normal : normal;
    if (!(Textured && cached_textured)) return lit(p, n, ctx.materials[material]);
    added = lit(p, n, ctx.split.added[material]);
    return lit(p, n, ctx.split.modulated[material]);
  }

  // Gouraud: triangle id's corner colours, looked up once a run. Out of
  // line so that the per-sample loop around it keeps its state in registers.
  // The common case, a triangle of the flat arrays whose three corners are
  // of its own material, reads only its material, face normal and corners
  // and takes the colours kept per vertex: it is short and keeps its state
  // in registers (with the boundary case in the same loop GCC spilled it,
  // and the call cost 1.6 times the instructions). A corner on a material
  // boundary, and any triangle of an instance (whose face normal is its
  // placement's), go through cache_world_corners.
  [[gnu::noinline]] void cache_corners(std::uint32_t id) {
    const RasterGeometry::Part& part = ctx.geometry.part_of_triangle(id);
    if (part.placement != nullptr) return cache_world_corners(part, id);
    const glm::uvec3 corners = RasterGeometry::corners(part, id);
    const SceneGeometry& g = ctx.geometry.scene();
    const std::uint32_t source = RasterGeometry::source(part, id);
    const std::uint32_t material = g.triangle_material[source];
    if (ctx.vertex_material[corners.x] != material || ctx.vertex_material[corners.y] != material ||
        ctx.vertex_material[corners.z] != material)
      return cache_world_corners(part, id);
    const bool back = ctx.reverses_back_faces &&
                      !front_facing(ctx.camera, g.face_normals[source], g.positions[g.triangles[source].x]);
    cached_textured = textured(material);
    cached_material = material;
    for (int k = 0; k < 3; ++k) cached_corners[k] = kept_corner(corners[k], back, cached_added_corners[k]);
    cached_triangle = id;
  }

  // cache_corners from the whole world-space triangle: corners on a
  // material boundary are lit here.
  [[gnu::noinline]] void cache_world_corners(const RasterGeometry::Part& part, std::uint32_t id) {
    const glm::uvec3 corners = RasterGeometry::corners(part, id);
    const WorldTriangle& w = world(id);
    const std::uint32_t material = w.material;
    const bool back = ctx.reverses_back_faces && !front_facing(ctx.camera, w.face_normal, w.positions[0]);
    cached_textured = textured(material);
    cached_material = material;
    for (int k = 0; k < 3; ++k)
      cached_corners[k] = ctx.vertex_material[corners[k]] == material
                              ? kept_corner(corners[k], back, cached_added_corners[k])
                              : boundary_corner(w.positions[k], w.normals[k], back, material, cached_added_corners[k]);
    cached_triangle = id;
  }

  const TriangleUvMap& uv_map(std::uint32_t id) {
    if (map_triangle != id) {
      const RasterGeometry::Part& part = ctx.geometry.part_of_triangle(id);
      map = MaterialTextures::triangle_map(ctx.geometry.scene(), part.instance, RasterGeometry::source(part, id));
      map_triangle = id;
    }
    return map;
  }

  // GL_MODULATE then the separate specular colour: the kd texture times the
  // interpolated primary colour, plus the secondary one.
  Rgb modulate(const VisibilitySample& s, SamplePos at, const Rgb& primary, const Rgb& added) {
    const std::uint32_t id = s.triangle;
    const TextureFootprint footprint = sample_footprint(ctx.visibility, ctx.camera, uv_map(id), s, at);
    const Rgb t = ctx.textures.kd_factor(cached_material, footprint);
    return clamp01(t * primary + added);
  }

  Rgb operator()(const VisibilitySample& s, std::size_t index, SamplePos at) {
    const std::uint32_t id = s.triangle;
    if constexpr (S == Shading::flat) {
      if (id == cached_triangle)
        return Textured && cached_textured ? modulate(s, at, cached_colour, cached_added) : cached_colour;
    } else if constexpr (S == Shading::gouraud) {
      if (id != cached_triangle) cache_corners(id);
      const float b0 = 1.0f - s.b1 - s.b2;
      const Rgb primary = b0 * cached_corners[0] + s.b1 * cached_corners[1] + s.b2 * cached_corners[2];
      if (!(Textured && cached_textured)) return clamp01(primary);
      const Rgb added = b0 * cached_added_corners[0] + s.b1 * cached_added_corners[1] + s.b2 * cached_added_corners[2];
      return modulate(s, at, primary, added);
    }
    const WorldTriangle& w = world(id);
    const std::uint32_t material = w.material;
    const glm::vec3& face_normal = w.face_normal;
    const glm::vec3& p0 = w.positions[0];
    const bool back = !front_facing(ctx.camera, face_normal, p0) && ctx.reverses_back_faces;
    const float b0 = 1.0f - s.b1 - s.b2;
    if constexpr (S == Shading::flat) {
      const glm::vec3 centroid = (p0 + w.positions[1] + w.positions[2]) * (1.0f / 3.0f);
      const glm::vec3 n = back ? -face_normal : face_normal;
      cached_triangle = id;
      cached_material = material;
      cached_textured = textured(material);
      if (!(Textured && cached_textured)) return cached_colour = lit(centroid, n, ctx.materials[material]);
      cached_colour = lit(centroid, n, ctx.split.modulated[material]);
      cached_added = lit(centroid, n, ctx.split.added[material]);
      return modulate(s, at, cached_colour, cached_added);
    } else {
      const glm::vec3 p = b0 * p0 + s.b1 * w.positions[1] + s.b2 * w.positions[2];
      const glm::vec3 ni = b0 * w.normals[0] + s.b1 * w.normals[1] + s.b2 * w.normals[2];
      const float len = glm::length(ni);
      glm::vec3 n = len > 0.0f ? ni / len : face_normal;
      if (back) n = -n;
      const SurfacePoint point{p, n, ctx.camera.to_eye(p)};
      const Material& m =
          textured(material)
              ? ctx.textures.at(ctx.materials, material,
                                sample_footprint(ctx.visibility, ctx.camera, uv_map(id), s, at), scratch)
              : ctx.materials[material];
      if (!keep_factors) return clamp01(shade_point(model, ctx.lights, point, m));
      // shade_point taken apart, keeping the material-independent parts for
      // the next re-shade: the same operations in the same order, so the
      // kept path (shade_from_factors) gives these bits exactly.
      ctx.factors.materials()[index] = material;
      float* out = ctx.factors.factors(index);
      Rgb ambient(0.0f);
      if (ctx.factors.has_ambient()) {
        ambient = model.light_ambient(ctx.lights, p);
        *out++ = ambient.r;
        *out++ = ambient.g;
        *out++ = ambient.b;
      }
      Rgb sum = model.unshadowed_from(ambient, m);
      for (const PreparedLight& light : ctx.lights) {
        const LightFactors f = model.light_factors(light, point);
        *out++ = f.diffuse;
        *out++ = f.specular_scale;
        *out++ = f.specular_base;
        sum += model.direct_from(f, light, m);
      }
      return clamp01(sum);
    }
  }
};

// A kept sample's colour from its LightFactors: shade_point without the
// geometry (see SampleShader's Phong branch, which stored them).
template <class M>
[[gnu::always_inline]] inline Rgb shade_from_factors(const M& model, const std::vector<PreparedLight>& lights,
                                                     const LightFactorBuffer& factors, std::size_t index,
                                                     const Material& m) {
  const float* in = factors.factors(index);
  Rgb ambient(0.0f);
  if (factors.has_ambient()) {
    ambient = Rgb(in[0], in[1], in[2]);
    in += 3;
  }
  Rgb sum = model.unshadowed_from(ambient, m);
  for (const PreparedLight& light : lights) {
    sum += model.direct_from({in[0], in[1], in[2]}, light, m);
    in += 3;
  }
  return clamp01(sum);
}

// Box-filters tile t into the image: `sample_colour(i, at, colour)` lights
// sample i of the visibility buffer's order, sample `at` of the image, and
// says whether a triangle covers it (else the background is taken).
//
// Two stages per pixel row: every sample of the row is lit into `lit` (in
// the buffer's order), then each pixel sums its samples in the order it
// always did (rows j, then columns i), so the sums are bit for bit the same.
// Why not one loop nest: with the shading inlined in it, GCC kept neither
// the loop counters nor the sums in registers (about 30 stack loads and
// stores a pixel at one sample a pixel). Measured by callgrind on
// session_bench BM_EditGouraud (first render + one edit), the shading loop's
// data reads / writes: 59.6 M / 23.0 M at 725f6c6, 87.5 M / 34.7 M once
// texturing came (same instruction count; CPU time +24 %), 57.4 M / 14.2 M
// with these two stages and cache_corners out of line.
template <class SampleColour>
[[gnu::always_inline]] inline void resolve_tile(const ShadeContext& ctx, int t, SampleColour&& sample_colour) {
  const VisibilityBuffer& vis = ctx.visibility;
  const Tile tile = vis.pixel_tile(t);
  const std::size_t block = static_cast<std::size_t>(t) * vis.tile_capacity();
  const int nx = vis.grid().nx, ny = vis.grid().ny, stride = vis.tile_sample_width();
  const int row = (tile.x1 - tile.x0) * nx;  // samples of one sample row of this tile
  const float inv_count = 1.0f / static_cast<float>(nx * ny);
  std::vector<Rgb> lit(static_cast<std::size_t>(row) * static_cast<std::size_t>(ny));
  std::vector<int> covered(static_cast<std::size_t>(tile.x1 - tile.x0));
  for (int y = tile.y0; y < tile.y1; ++y) {
    std::fill(covered.begin(), covered.end(), 0);
    for (int j = 0; j < ny; ++j) {
      std::size_t index = block + static_cast<std::size_t>((y - tile.y0) * ny + j) * stride;
      Rgb* out = lit.data() + static_cast<std::size_t>(j) * row;
      for (int x = tile.x0; x < tile.x1; ++x)
        for (int i = 0; i < nx; ++i, ++index, ++out) {
          if (sample_colour(index, SamplePos{x, y, i, j}, *out))
            ++covered[static_cast<std::size_t>(x - tile.x0)];
          else
            *out = ctx.background;
        }
    }
    for (int x = tile.x0; x < tile.x1; ++x) {
      Rgb sum(0.0f);
      for (int j = 0; j < ny; ++j) {
        const Rgb* in = lit.data() + static_cast<std::size_t>(j) * row + static_cast<std::size_t>((x - tile.x0) * nx);
        for (int i = 0; i < nx; ++i) sum += in[i];
      }
      const float coverage = static_cast<float>(covered[static_cast<std::size_t>(x - tile.x0)]) * inv_count;
      ctx.image.at(x, y) = glm::vec4(sum * inv_count, coverage);
    }
  }
}

template <class M, Shading S, bool Textured>
void shade_tile(const ShadeContext& ctx, const M& model, int t, bool keep_factors) {
  const VisibilitySample* samples = ctx.visibility.data();
  TexturedMaterial scratch;
  SampleShader<M, S, Textured> shader{ctx, model, scratch, keep_factors};
  resolve_tile(ctx, t, [&](std::size_t i, SamplePos at, Rgb& colour) {
    const VisibilitySample& s = samples[i];
    if (s.triangle == no_triangle) {
      if (keep_factors) ctx.factors.materials()[i] = LightFactorBuffer::no_material;
      return false;
    }
    colour = shader(s, i, at);
    return true;
  });
}

template <class M>
void shade_tile_from_factors(const ShadeContext& ctx, const M& model, int t) {
  const std::uint32_t* materials = ctx.factors.materials();
  resolve_tile(ctx, t, [&](std::size_t i, SamplePos, Rgb& colour) {
    const std::uint32_t material = materials[i];
    if (material == LightFactorBuffer::no_material) return false;
    colour = shade_from_factors(model, ctx.lights, ctx.factors, i, ctx.materials[material]);
    return true;
  });
}

// The raster methods have no shadows, so an area light is its centre.
std::string area_light_warning(const Scene& scene) {
  std::size_t first = 0, count = 0;
  for (std::size_t i = 0; i < scene.lights.size(); ++i)
    if (scene.lights[i].area && count++ == 0) first = i;
  if (count == 0) return {};
  std::string text = "lights[" + std::to_string(first) +
                     "].area: the raster methods light from the light's centre (no soft shadows; ray trace for those)";
  if (count > 1) text += " (+" + std::to_string(count - 1) + " more)";
  return text;
}

void check_geometry(const Scene& scene, const SceneGeometry& g) {
  const std::size_t nv = g.positions.size(), nt = g.triangles.size();
  if (g.normals.size() != nv)
    throw Error(Status::invalid_argument, "geometry.normals",
                std::to_string(g.normals.size()) + " normals for " + std::to_string(nv) + " positions");
  if (g.face_normals.size() != nt || g.triangle_material.size() != nt)
    throw Error(Status::invalid_argument, "geometry.triangles",
                "face normals or triangle materials do not match the " + std::to_string(nt) + " triangles");
  const std::size_t nm = scene.materials.size();
  for (std::size_t t = 0; t < nt; ++t)
    if (g.triangle_material[t] >= nm)
      throw Error(Status::invalid_argument, "geometry.triangle_material[" + std::to_string(t) + "]",
                  "material " + std::to_string(g.triangle_material[t]) + " does not exist (the scene has " +
                      std::to_string(nm) + ")");
  for (const InstanceGeometry& i : g.instances)
    for (std::size_t slot = 0; slot < i.materials.size(); ++slot)
      if (i.materials[slot] >= nm)
        throw Error(Status::invalid_argument,
                    "objects[" + std::to_string(i.object) + "].materials[" + std::to_string(slot) + "]",
                    "material " + std::to_string(i.materials[slot]) + " does not exist (the scene has " +
                        std::to_string(nm) + ")");
}

}  // namespace

void RasterRenderer::invalidate(SceneChange change) {
  if (has_change(change, SceneChange::camera) || has_change(change, SceneChange::settings) ||
      has_change(change, SceneChange::geometry))
    visibility_valid_ = false;
  if (has_change(change, SceneChange::geometry)) vertex_material_valid_ = false;
}

bool RasterRenderer::visibility_matches(const Scene& scene, const SceneGeometry& geometry) const {
  return visibility_valid_ && same_camera(camera_, scene.camera) && samples_ == scene.render.samples &&
         geometry_generation_ == geometry.generation;
}

void RasterRenderer::find_needed_vertices(const RasterGeometry& g, const CameraModel& camera, bool reverses,
                                          int threads, Progress& progress) {
  vertex_needed_.assign(g.vertex_count(), 0);
  const VisibilityBuffer& vis = visibility_;
  parallel_for(static_cast<std::size_t>(vis.tile_count()), threads, progress, [&](std::size_t t) {
    const VisibilitySample* block = vis.data() + t * vis.tile_capacity();
    const Tile tile = vis.pixel_tile(static_cast<int>(t));
    const int row_samples = (tile.x1 - tile.x0) * vis.grid().nx;
    const int rows = (tile.y1 - tile.y0) * vis.grid().ny;
    std::uint32_t last = no_triangle;
    for (int r = 0; r < rows; ++r) {
      for (int i = 0; i < row_samples; ++i) {
        const std::uint32_t id = block[static_cast<std::size_t>(r) * vis.tile_sample_width() + i].triangle;
        if (id == last || id == no_triangle) continue;
        last = id;
        const FacingTriangle tri = facing_triangle(g, id);
        const bool back = reverses && !front_facing(camera, tri.face_normal, tri.first_corner);
        const std::uint8_t bit = back ? need_back : need_front;
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t v = tri.corners[k];
          if (vertex_material_[v] != tri.material) continue;
          std::atomic_ref<std::uint8_t> flags(vertex_needed_[v]);
          if ((flags.load(std::memory_order_relaxed) & bit) == 0) flags.fetch_or(bit, std::memory_order_relaxed);
        }
      }
    }
  });
  number_needed_vertices(g);
}

// With instances the colours are kept for the needed vertices only, numbered
// in vertex order: most vertices of such a picture cover no sample centre,
// and dense colours (24 bytes a vertex) were most of the memory. Without
// instances they stay dense (vertex_slot_ empty: a vertex is its own slot):
// the extra indirection per corner cost BM_EditGouraud (session_bench) about
// 15 % of its time, for at most 24 bytes a vertex of the scene's own mesh.
void RasterRenderer::number_needed_vertices(const RasterGeometry& g) {
  if (!g.scene().has_instances()) {
    vertex_slot_.clear();
    vertex_slot_.shrink_to_fit();
    needed_count_ = g.vertex_count();
    return;
  }
  check_memory(g.vertex_count(), sizeof(std::uint32_t), "geometry.positions", "Gouraud vertex numbering");
  vertex_slot_.resize(g.vertex_count());
  std::uint32_t next = 0;
  for (std::size_t v = 0; v < vertex_needed_.size(); ++v)
    if (vertex_needed_[v] != 0) vertex_slot_[v] = next++;
  needed_count_ = next;
}

void RasterRenderer::find_vertex_materials(const RasterGeometry& g, int threads, Progress& progress) {
  const std::size_t nv = g.vertex_count(), nt = g.triangle_count();
  // The lowest-index triangle using each vertex (an atomic minimum, so the
  // result does not depend on the thread count), then its material.
  check_memory(nv, sizeof(std::uint32_t), "geometry.positions", "Gouraud vertex materials");
  vertex_material_.assign(nv, no_material);
  const std::size_t chunks = (nt + triangle_chunk - 1) / triangle_chunk;
  parallel_for(chunks, threads, progress, [&](std::size_t c) {
    const std::size_t end = std::min(nt, (c + 1) * triangle_chunk);
    RasterGeometry::Cursor parts(g.part_of_triangle(static_cast<std::uint32_t>(c * triangle_chunk)));
    for (std::size_t t = c * triangle_chunk; t < end; ++t) {
      const std::uint32_t id = static_cast<std::uint32_t>(t);
      const glm::uvec3 tri = RasterGeometry::corners(parts.triangle_part(id), id);
      for (int k = 0; k < 3; ++k) {
        std::atomic_ref<std::uint32_t> slot(vertex_material_[tri[k]]);
        std::uint32_t current = slot.load(std::memory_order_relaxed);
        while (id < current && !slot.compare_exchange_weak(current, id, std::memory_order_relaxed)) {
        }
      }
    }
  });
  // A vertex and the triangles using it are in one part (objects share no
  // vertices).
  RasterGeometry::Cursor parts(g);
  for (std::size_t v = 0; v < nv; ++v) {
    std::uint32_t& m = vertex_material_[v];
    if (m == no_material) continue;
    const RasterGeometry::Part& part = parts.vertex_part(static_cast<std::uint32_t>(v));
    m = g.scene().triangle_material_of(part.instance, RasterGeometry::source(part, m));
  }
  vertex_material_valid_ = true;
  material_geometry_generation_ = g.scene().generation;
  needed_generation_ = 0;
}

void RasterRenderer::shade_gouraud_vertices(const Scene& scene, const RasterGeometry& g,
                                            const Illumination& illumination, const CameraModel& camera,
                                            const MaterialTextures& textures, const TextureSplit& split,
                                            Progress& progress) {
  const std::size_t nv = g.vertex_count();
  const std::uint64_t generation = g.scene().generation;
  const int threads = scene.render.threads;
  ProgressStages stages(progress);
  stages.enter(0.0, 0.3);
  if (!vertex_material_valid_ || material_geometry_generation_ != generation)
    find_vertex_materials(g, threads, progress);

  // Which sides of which vertices the visible samples need: kept while the
  // visibility buffer is (a material or light edit needs the same ones).
  stages.enter(0.3, 0.6);
  check_memory(nv, sizeof(std::uint8_t), "geometry.positions", "Gouraud vertex flags");
  const bool reverses = illumination.reverses_back_faces();
  if (needed_generation_ != visibility_generation_ || needed_reverses_ != reverses || vertex_needed_.size() != nv) {
    needed_generation_ = 0;  // until the pass ran to the end
    find_needed_vertices(g, camera, reverses, threads, progress);
    needed_generation_ = visibility_generation_;
    needed_reverses_ = reverses;
  }
  const std::size_t needed = needed_count_;
  check_memory(needed, 2 * sizeof(glm::vec3), "geometry.positions", "Gouraud vertex colours");
  vertex_front_.resize(needed);
  vertex_back_.resize(needed);
  if (textures.any()) {
    check_memory(needed, 2 * sizeof(glm::vec3), "geometry.positions", "Gouraud vertex specular colours");
    vertex_front_added_.resize(needed);
    vertex_back_added_.resize(needed);
  }

  // The model at each needed vertex (the seed's Gouraud shading), clamped to
  // [0,1] as the fixed pipeline clamps vertex colours (OpenGL 2.1 section 2.14.8).
  stages.enter(0.6, 1.0);
  const std::size_t chunks = (nv + vertex_chunk - 1) / vertex_chunk;
  parallel_for(chunks, threads, progress, [&](std::size_t c) {
    std::visit(
        [&](const auto& model) {
          const std::size_t end = std::min(nv, (c + 1) * vertex_chunk);
          RasterGeometry::Cursor parts(g.part_of_vertex(static_cast<std::uint32_t>(c * vertex_chunk)));
          for (std::size_t v = c * vertex_chunk; v < end; ++v) {
            const std::uint8_t need = vertex_needed_[v];
            if (need == 0) continue;
            // An instance's vertex placed as the flattening places it.
            const RasterGeometry::Part& part = parts.vertex_part(static_cast<std::uint32_t>(v));
            const glm::vec3 p = RasterGeometry::position(part, static_cast<std::uint32_t>(v));
            const glm::vec3 n = RasterGeometry::normal(part, static_cast<std::uint32_t>(v));
            const std::uint32_t k = vertex_slot_.empty() ? static_cast<std::uint32_t>(v) : vertex_slot_[v];
            const std::uint32_t material = vertex_material_[v];
            const bool textured = textures.textured(material);
            const Material& m = textured ? split.modulated[material] : scene.materials[material];
            const glm::vec3 to_eye = camera.to_eye(p);
            const auto lit = [&](const glm::vec3& normal, const Material& lit_material) {
              return clamp01(shade_point(model, illumination.lights(), {p, normal, to_eye}, lit_material));
            };
            if (need & need_front) vertex_front_[k] = lit(n, m);
            if (need & need_back) vertex_back_[k] = lit(-n, m);
            if (!textured) continue;
            if (need & need_front) vertex_front_added_[k] = lit(n, split.added[material]);
            if (need & need_back) vertex_back_added_[k] = lit(-n, split.added[material]);
          }
        },
        illumination.model());
  });
}

void RasterRenderer::rasterize_if_needed(const Scene& scene, const SceneGeometry& geometry,
                                         const RasterGeometry& drawn, Progress& progress) {
  last_reshaded_ = visibility_matches(scene, geometry);
  if (last_reshaded_) return;
  visibility_valid_ = false;
  factors_.release();  // made for the old visibility; a fresh render needs none
  rasterizer_.rasterize(scene.camera, scene.render.samples, drawn, scene.render.threads, progress, visibility_);
  ++visibility_generation_;
  camera_ = scene.camera;
  samples_ = scene.render.samples;
  geometry_generation_ = geometry.generation;
  visibility_valid_ = true;
}

RasterRenderer::KeptFactors RasterRenderer::prepare_kept_factors(const Scene& scene,
                                                                 const Illumination& illumination,
                                                                 const MaterialTextures& textures) {
  KeptFactors kept;
  // Textured materials vary per sample, which kept factors do not hold.
  if (scene.render.shading != Shading::phong || !last_reshaded_ || textures.any()) return kept;
  kept.key = {visibility_generation_, illumination.lights(), scene.render.model, scene.render.local_viewer,
              illumination.reverses_back_faces()};
  kept.use = factors_.valid_for(kept.key);
  if (kept.use) return kept;
  const bool has_ambient = std::visit(
      [&](const auto& model) { return model.has_light_ambient(illumination.lights()); }, illumination.model());
  const std::uint64_t bytes = LightFactorBuffer::bytes_for(visibility_.size(), illumination.lights().size(), has_ambient);
  kept.keep = bytes <= max_factor_bytes && bytes <= memory_limit_bytes() / 4;
  if (kept.keep) {
    factors_.reset(visibility_.size(), illumination.lights().size(), has_ambient);
  } else {
    factors_.release();
  }
  return kept;
}

Image RasterRenderer::shade_image(const Scene& scene, const RasterGeometry& geometry, const Illumination& illumination,
                                  const CameraModel& camera, const MaterialTextures& textures,
                                  const TextureSplit& split, const KeptFactors& kept, Progress& progress) {
  const Camera& cam = scene.camera;
  const Shading shading = scene.render.shading;
  Image image(cam.width, cam.height, Image::Uninitialized{});  // every tile writes all its pixels
  const ShadeContext ctx{scene,
                         geometry,
                         scene.materials,
                         illumination.lights(),
                         camera,
                         illumination.reverses_back_faces(),
                         clamp01(scene.background),
                         visibility_,
                         vertex_material_.data(),
                         vertex_slot_.empty() ? nullptr : vertex_slot_.data(),
                         vertex_front_.data(),
                         vertex_back_.data(),
                         factors_,
                         image,
                         textures,
                         split,
                         vertex_front_added_.data(),
                         vertex_back_added_.data()};
  parallel_for(static_cast<std::size_t>(visibility_.tile_count()), scene.render.threads, progress, [&](std::size_t t) {
    // The model variant is resolved once per tile, not per sample.
    std::visit(
        [&](const auto& model) {
          using M = std::decay_t<decltype(model)>;
          const int tile = static_cast<int>(t);
          if (kept.use) return shade_tile_from_factors<M>(ctx, model, tile);
          const auto run = [&](auto textured) {
            constexpr bool T = decltype(textured)::value;
            switch (shading) {
              case Shading::flat:
                return shade_tile<M, Shading::flat, T>(ctx, model, tile, false);
              case Shading::gouraud:
                return shade_tile<M, Shading::gouraud, T>(ctx, model, tile, false);
              case Shading::phong:
                return shade_tile<M, Shading::phong, T>(ctx, model, tile, kept.keep);
            }
          };
          if (textures.any()) return run(std::true_type{});
          run(std::false_type{});
        },
        illumination.model());
  });
  return image;
}

Image RasterRenderer::render_passes(const Scene& scene, const SceneGeometry& geometry, const RenderRequest& request,
                                    PassBuffers& passes, Progress& progress) {
  check_geometry(scene, geometry);
  check_method_passes(request.passes, Method::raster, "passes");
  last_used_kept_factors_ = false;
  warning_ = area_light_warning(scene);
  ProgressStages stages(progress);
  // The image's share of the progress; the passes' stage takes the rest.
  const double image_end = request.passes.empty() ? 1.0 : 0.7;
  // The visibility buffer, unless the kept one is for this view.
  if (!visibility_matches(scene, geometry)) stages.enter(0.0, 0.5 * image_end);
  // Instances are drawn from their shared meshes (issue 15), in the
  // flattened copy's order, without building it.
  const RasterGeometry drawn(geometry);
  rasterize_if_needed(scene, geometry, drawn, progress);

  const Camera& cam = scene.camera;
  const Illumination illumination(scene);
  const MaterialTextures textures(scene);  // loads nothing without textures
  const TextureSplit split = split_textured_materials(scene, textures);
  const CameraModel camera(cam, cam.width, cam.height);
  const Shading shading = scene.render.shading;
  const double shade_from = last_reshaded_ ? 0.0 : 0.5 * image_end;
  const double gouraud_end = shade_from + 0.1 * (image_end - shade_from);
  if (shading == Shading::gouraud) {
    stages.enter(shade_from, gouraud_end);
    shade_gouraud_vertices(scene, drawn, illumination, camera, textures, split, progress);
  }

  // Phong re-shades keep each sample's LightFactors (see light_factor_buffer.h):
  // built on the first re-shade of a visibility buffer, so a one-shot render
  // never pays for them, and used while only materials change.
  KeptFactors kept = prepare_kept_factors(scene, illumination, textures);

  stages.enter(shading == Shading::gouraud ? gouraud_end : shade_from, image_end);
  Image image = shade_image(scene, drawn, illumination, camera, textures, split, kept, progress);
  // Only a pass that ran to the end leaves factors to keep (parallel_for
  // throws on cancel, skipping this).
  if (kept.keep) factors_.set_valid(std::move(kept.key));
  last_used_kept_factors_ = kept.use;
  if (request.passes.empty()) return image;

  stages.enter(image_end, 1.0);
  passes = PassBuffers(request.passes, cam.width, cam.height, PassFill::unset);  // every tile writes its pixels
  // The passes read the flat arrays at the visibility buffer's indices,
  // which are flattened()'s: with instances the copy is built for them
  // (only when passes are asked for).
  shade_raster_passes({scene, geometry.flattened(), illumination, camera, textures, split, visibility_}, passes,
                      progress);
  return image;
}

}  // namespace illum
