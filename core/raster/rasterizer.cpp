#include "core/raster/rasterizer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "core/geometry/camera_model.h"
#include "core/util/progress_stages.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum {

void VisibilityBuffer::reset(int width, int height, int samples) {
  grid_ = SampleGrid(samples);
  width_ = width;
  height_ = height;
  tiles_x_ = (width + tile_size - 1) / tile_size;
  tiles_y_ = (height + tile_size - 1) / tile_size;
  const std::uint64_t count = static_cast<std::uint64_t>(tile_count()) * tile_capacity();
  check_memory(count, sizeof(VisibilitySample), "render.samples", "the raster visibility buffer");
  samples_.resize(count);
}

Tile VisibilityBuffer::pixel_tile(int t) const {
  const int x0 = (t % tiles_x_) * tile_size, y0 = (t / tiles_x_) * tile_size;
  return {x0, y0, std::min(x0 + tile_size, width_), std::min(y0 + tile_size, height_)};
}

namespace {

using ScreenVertex = Rasterizer::ScreenVertex;
using ClippedTriangle = Rasterizer::ClippedTriangle;

constexpr std::uint32_t clipped_flag = 0x80000000u;
constexpr std::int64_t one = std::int64_t{1} << Rasterizer::subpixel_bits;  // one sample
constexpr std::int64_t half = one / 2;                                      // a sample's centre
constexpr std::size_t vertex_chunk = std::size_t{1} << 15;
constexpr std::size_t min_triangle_chunk = std::size_t{1} << 14;
constexpr std::size_t max_chunks = 64;
constexpr std::uint32_t cancel_check_interval = 1024;  // triangles between polls inside one task

// Clip-space outcodes. The first six are the view volume -w <= x, y, z <= w
// (OpenGL 2.1 section 2.12): a triangle with all vertices beyond one of them
// is invisible. Near, far and the guard band make a triangle go through the
// clipper.
enum Outcode : std::uint8_t {
  out_left = 1,
  out_right = 2,
  out_bottom = 4,
  out_top = 8,
  out_near = 16,
  out_far = 32,
  out_guard = 64,
  out_invalid = 128,  // a non-finite coordinate
};
constexpr std::uint8_t frustum_bits = out_left | out_right | out_bottom | out_top | out_near | out_far;
constexpr std::uint8_t clip_bits = out_near | out_far | out_guard;

struct Viewport {
  double half_w, half_h;  // half the sample-space size, in fixed-point units
  float guard;            // clip-space guard band: |x|, |y| <= guard * w
  int width, height;      // sample-space size
};

// One function for every clip-space position, so a vertex shared by an
// unclipped and a clipped triangle lands on exactly the same fixed-point spot.
inline glm::vec4 clip_position(const glm::mat4& clip_from_world, const glm::vec3& p) {
  return clip_from_world * glm::vec4(p, 1.0f);
}

inline std::uint8_t outcode(const glm::vec4& c, float guard) {
  if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z) || !std::isfinite(c.w)) return out_invalid;
  std::uint8_t code = 0;
  if (c.x < -c.w) code |= out_left;
  if (c.x > c.w) code |= out_right;
  if (c.y < -c.w) code |= out_bottom;
  if (c.y > c.w) code |= out_top;
  if (c.z < -c.w) code |= out_near;
  if (c.z > c.w) code |= out_far;
  const float g = guard * c.w;
  if (c.x < -g || c.x > g || c.y < -g || c.y > g) code |= out_guard;
  return code;
}

// Perspective division and the viewport transform to the supersampled image
// (x right, y down, the top-left corner at 0), snapped to fixed point.
inline ScreenVertex project(const glm::vec4& c, const Viewport& vp) {
  const double inv_w = 1.0 / static_cast<double>(c.w);
  const double x = (static_cast<double>(c.x) * inv_w + 1.0) * vp.half_w;
  const double y = (1.0 - static_cast<double>(c.y) * inv_w) * vp.half_h;
  return {static_cast<std::int32_t>(std::floor(x + 0.5)), static_cast<std::int32_t>(std::floor(y + 0.5)),
          static_cast<float>(static_cast<double>(c.z) * inv_w), static_cast<float>(inv_w)};
}

inline std::int64_t floor_div_one(std::int64_t a) { return a >> Rasterizer::subpixel_bits; }
inline std::int64_t ceil_div_one(std::int64_t a) { return (a + one - 1) >> Rasterizer::subpixel_bits; }

// The samples whose centres lie in the triangle's bounding box, clamped to
// [x0, x1) x [y0, y1); empty when lo > hi.
struct SampleBounds {
  int x_lo, x_hi, y_lo, y_hi;
  bool empty() const { return x_lo > x_hi || y_lo > y_hi; }
};

inline SampleBounds sample_bounds(const std::int64_t* x, const std::int64_t* y, int x0, int y0, int x1, int y1) {
  const std::int64_t xmin = std::min({x[0], x[1], x[2]}), xmax = std::max({x[0], x[1], x[2]});
  const std::int64_t ymin = std::min({y[0], y[1], y[2]}), ymax = std::max({y[0], y[1], y[2]});
  SampleBounds b;
  b.x_lo = static_cast<int>(std::max<std::int64_t>(x0, ceil_div_one(xmin - half)));
  b.x_hi = static_cast<int>(std::min<std::int64_t>(x1 - 1, floor_div_one(xmax - half)));
  b.y_lo = static_cast<int>(std::max<std::int64_t>(y0, ceil_div_one(ymin - half)));
  b.y_hi = static_cast<int>(std::min<std::int64_t>(y1 - 1, floor_div_one(ymax - half)));
  return b;
}

inline std::int64_t signed_area(const std::int64_t* x, const std::int64_t* y) {
  return (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
}

// A triangle ready for scan conversion. c1/c2 are the original-triangle
// barycentrics of each corner divided by w, so the perspective-correct value
// at a sample is sum(e_k c_k) / sum(e_k w_k) with e_k the edge functions
// (Heckbert & Moreton, "Interpolation for Polygon Texture Mapping").
struct Setup {
  std::int64_t x[3], y[3];
  float z[3], w[3], c1[3], c2[3];
  std::uint32_t id;
};

inline void setup_vertex(Setup& s, int k, const ScreenVertex& v, float b1, float b2) {
  s.x[k] = v.x;
  s.y[k] = v.y;
  s.z[k] = v.z;
  s.w[k] = v.inv_w;
  s.c1[k] = b1 * v.inv_w;
  s.c2[k] = b2 * v.inv_w;
}

struct TileRect {
  int x0, y0, x1, y1;  // samples
  VisibilitySample* block;
  std::uint32_t* counts;  // same layout as block, or null
  int stride;
};

template <bool kCount>
void scan_triangle(Setup& s, const TileRect& r) {
  std::int64_t area = signed_area(s.x, s.y);
  if (area == 0) return;
  if (area < 0) {
    // Make the corners counter-clockwise in the y-down image so the interior
    // has positive edge functions; the attributes travel with their corners.
    std::swap(s.x[1], s.x[2]);
    std::swap(s.y[1], s.y[2]);
    std::swap(s.z[1], s.z[2]);
    std::swap(s.w[1], s.w[2]);
    std::swap(s.c1[1], s.c1[2]);
    std::swap(s.c2[1], s.c2[2]);
    area = -area;
  }
  const SampleBounds b = sample_bounds(s.x, s.y, r.x0, r.y0, r.x1, r.y1);
  if (b.empty()) return;

  // Edge k is the one opposite corner k, from corner k+1 to corner k+2:
  // e_k(p) = (b - a) x (p - a), which equals the doubled area at corner k.
  // Top-left rule: a sample exactly on an edge belongs to the triangle only
  // when that edge is a top edge (horizontal, interior below) or a left edge
  // (interior to its right); for this winding that is dy < 0, or dy == 0 and
  // dx > 0. Other edges get a bias of -1 so e == 0 fails.
  std::int64_t step_x[3], step_y[3], row[3];
  const std::int64_t px = static_cast<std::int64_t>(b.x_lo) * one + half;
  const std::int64_t py = static_cast<std::int64_t>(b.y_lo) * one + half;
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, c = (k + 2) % 3;
    const std::int64_t dx = s.x[c] - s.x[a], dy = s.y[c] - s.y[a];
    const bool top_left = dy < 0 || (dy == 0 && dx > 0);
    step_x[k] = -dy * one;
    step_y[k] = dx * one;
    row[k] = dx * (py - s.y[a]) - dy * (px - s.x[a]) + (top_left ? 0 : -1);
  }

  const float inv_area = 1.0f / static_cast<float>(area);
  const float z0 = s.z[0], dz1 = s.z[1] - s.z[0], dz2 = s.z[2] - s.z[0];
  for (int sy = b.y_lo; sy <= b.y_hi; ++sy) {
    std::int64_t e0 = row[0], e1 = row[1], e2 = row[2];
    const std::size_t line = static_cast<std::size_t>(sy - r.y0) * r.stride;
    VisibilitySample* out = r.block + line - r.x0;
    for (int sx = b.x_lo; sx <= b.x_hi; ++sx) {
      if ((e0 | e1 | e2) >= 0) {
        if constexpr (kCount) ++r.counts[line + (sx - r.x0)];
        const float f0 = static_cast<float>(e0), f1 = static_cast<float>(e1), f2 = static_cast<float>(e2);
        // NDC z is affine in screen space (OpenGL 2.1 section 3.5.1).
        const float z = z0 + (f1 * dz1 + f2 * dz2) * inv_area;
        VisibilitySample& o = out[sx];
        if (z < o.depth) {
          const float inv_den = 1.0f / (f0 * s.w[0] + f1 * s.w[1] + f2 * s.w[2]);
          o.depth = z;
          o.triangle = s.id;
          o.b1 = (f0 * s.c1[0] + f1 * s.c1[1] + f2 * s.c1[2]) * inv_den;
          o.b2 = (f0 * s.c2[0] + f1 * s.c2[1] + f2 * s.c2[2]) * inv_den;
        }
      }
      e0 += step_x[0];
      e1 += step_x[1];
      e2 += step_x[2];
    }
    row[0] += step_y[0];
    row[1] += step_y[1];
    row[2] += step_y[2];
  }
}

struct ClipVertex {
  glm::vec4 c;
  float b1, b2;
};

// Signed distance to clip plane `plane` (>= 0 inside): near, far, then the
// four guard-band planes.
inline float plane_distance(int plane, const glm::vec4& c, float guard) {
  switch (plane) {
    case 0:
      return c.z + c.w;
    case 1:
      return c.w - c.z;
    case 2:
      return guard * c.w + c.x;
    case 3:
      return guard * c.w - c.x;
    case 4:
      return guard * c.w + c.y;
    default:
      return guard * c.w - c.y;
  }
}

// Per-chunk binning context.
struct Binner {
  const Viewport& vp;
  int tile_w, tile_h, tiles_x;  // tile size in samples, tiles per row
  std::uint32_t* tile_counts;   // this chunk's counts per tile
  std::vector<Rasterizer::BinRef>& refs;

  void add(const std::int64_t* x, const std::int64_t* y, std::uint32_t entry) {
    if (signed_area(x, y) == 0) return;
    const SampleBounds b = sample_bounds(x, y, 0, 0, vp.width, vp.height);
    if (b.empty()) return;
    const int tx0 = b.x_lo / tile_w, tx1 = b.x_hi / tile_w;
    const int ty0 = b.y_lo / tile_h, ty1 = b.y_hi / tile_h;
    for (int ty = ty0; ty <= ty1; ++ty)
      for (int tx = tx0; tx <= tx1; ++tx) {
        const std::uint32_t t = static_cast<std::uint32_t>(ty * tiles_x + tx);
        refs.push_back({t, entry});
        ++tile_counts[t];
      }
  }
};

// Sutherland-Hodgman in homogeneous clip space against the planes `bits`
// asks for, then a fan of screen-space pieces. Each new vertex is computed
// from the inside vertex towards the outside one, so the two triangles
// sharing an edge get bitwise the same point (no crack along the cut).
void clip_triangle(const glm::vec4 (&c)[3], std::uint8_t bits, std::uint32_t id, const Viewport& vp,
                   std::vector<ClippedTriangle>& clipped, Binner& binner) {
  ClipVertex buf[2][12];
  int n = 3;
  ClipVertex* poly = buf[0];
  ClipVertex* next = buf[1];
  poly[0] = {c[0], 0.0f, 0.0f};
  poly[1] = {c[1], 1.0f, 0.0f};
  poly[2] = {c[2], 0.0f, 1.0f};
  for (int plane = 0; plane < 6; ++plane) {
    const bool wanted = plane == 0 ? (bits & out_near) : plane == 1 ? (bits & out_far) : (bits & out_guard);
    if (!wanted) continue;
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const ClipVertex& a = poly[i];
      const ClipVertex& b = poly[(i + 1) % n];
      const float da = plane_distance(plane, a.c, vp.guard), db = plane_distance(plane, b.c, vp.guard);
      if (da >= 0.0f) next[m++] = a;
      if ((da >= 0.0f) != (db >= 0.0f)) {
        const ClipVertex& in = da >= 0.0f ? a : b;
        const ClipVertex& out = da >= 0.0f ? b : a;
        const float d_in = da >= 0.0f ? da : db, d_out = da >= 0.0f ? db : da;
        const float t = d_in / (d_in - d_out);
        next[m++] = {in.c + t * (out.c - in.c), in.b1 + t * (out.b1 - in.b1), in.b2 + t * (out.b2 - in.b2)};
      }
    }
    std::swap(poly, next);
    n = m;
    if (n < 3) return;
  }
  // Rounding in the clipped vertices of extreme input (coordinates near
  // FLT_MAX, denormal w) can leave a vertex at w <= 0 or well outside the
  // guard band: such a piece is a sliver with no visible area, and projecting
  // it would overflow the fixed-point conversion (found by capi_mesh_fuzz).
  // Exactly clipped vertices are within guard * w, so twice that drops none.
  for (int i = 0; i < n; ++i) {
    const glm::vec4& v = poly[i].c;
    const float bound = 2.0f * vp.guard * v.w;
    if (!(v.w > 0.0f) || !(std::abs(v.x) <= bound) || !(std::abs(v.y) <= bound)) return;
  }
  ScreenVertex sv[12];
  for (int i = 0; i < n; ++i) sv[i] = project(poly[i].c, vp);
  for (int i = 1; i + 1 < n; ++i) {
    const int k[3] = {0, i, i + 1};
    ClippedTriangle piece;
    std::int64_t x[3], y[3];
    for (int j = 0; j < 3; ++j) {
      piece.v[j] = sv[k[j]];
      piece.b1[j] = poly[k[j]].b1;
      piece.b2[j] = poly[k[j]].b2;
      x[j] = sv[k[j]].x;
      y[j] = sv[k[j]].y;
    }
    piece.triangle = id;
    const std::size_t before = binner.refs.size();
    binner.add(x, y, clipped_flag | static_cast<std::uint32_t>(clipped.size()));
    if (binner.refs.size() != before) clipped.push_back(piece);
  }
}

}  // namespace

void Rasterizer::rasterize(const Camera& camera, int samples, const SceneGeometry& geometry, int threads,
                           Progress& progress, VisibilityBuffer& out) {
  run(camera, samples, RasterGeometry(geometry), threads, progress, out, nullptr);
}

void Rasterizer::rasterize(const Camera& camera, int samples, const RasterGeometry& geometry, int threads,
                           Progress& progress, VisibilityBuffer& out) {
  run(camera, samples, geometry, threads, progress, out, nullptr);
}

void Rasterizer::rasterize_counting(const Camera& camera, int samples, const SceneGeometry& geometry, int threads,
                                    Progress& progress, VisibilityBuffer& out, std::vector<std::uint32_t>& counts) {
  run(camera, samples, RasterGeometry(geometry), threads, progress, out, &counts);
}

struct Rasterizer::Pass {
  const RasterGeometry& geometry;
  int threads;
  Progress& progress;
  VisibilityBuffer& out;
  std::vector<std::uint32_t>* counts;
  Viewport vp;
  glm::mat4 clip_from_world;
  std::size_t vertex_count = 0, triangle_count = 0;
  int tile_w = 0, tile_h = 0;
  std::size_t tiles = 0, chunk_size = 0, chunk_count = 0;
  std::vector<std::uint32_t> clip_base{};  // chunk c's clipped pieces start at clip_base[c]
};

void Rasterizer::run(const Camera& camera, int samples, const RasterGeometry& geometry, int threads, Progress& progress,
                     VisibilityBuffer& out, std::vector<std::uint32_t>* counts) {
  if (camera.width < 1 || camera.height < 1)
    throw Error(Status::invalid_argument, "camera.resolution",
                "must be at least 1 x 1, got " + std::to_string(camera.width) + " x " + std::to_string(camera.height));
  if (samples < 1)
    throw Error(Status::invalid_argument, "render.samples", "must be >= 1, got " + std::to_string(samples));
  const SampleGrid grid(samples);
  const std::int64_t sample_w = static_cast<std::int64_t>(camera.width) * grid.nx;
  const std::int64_t sample_h = static_cast<std::int64_t>(camera.height) * grid.ny;
  if (sample_w > max_sample_extent || sample_h > max_sample_extent)
    throw Error(Status::invalid_argument, "render.samples",
                "the supersampled image (" + std::to_string(sample_w) + " x " + std::to_string(sample_h) +
                    ") exceeds the rasterizer's limit of " + std::to_string(max_sample_extent) + " samples per side");
  Pass pass{geometry, threads, progress, out, counts, {}, glm::mat4(1.0f)};
  pass.vertex_count = geometry.vertex_count();
  pass.triangle_count = geometry.triangle_count();
  if (pass.triangle_count >= clipped_flag) throw Error(Status::invalid_argument, "geometry", "more than 2^31 triangles");

  out.reset(camera.width, camera.height, samples);
  if (counts) counts->assign(out.size(), 0u);

  Viewport& vp = pass.vp;
  vp.width = static_cast<int>(sample_w);
  vp.height = static_cast<int>(sample_h);
  vp.half_w = 0.5 * static_cast<double>(sample_w) * static_cast<double>(one);
  vp.half_h = 0.5 * static_cast<double>(sample_h) * static_cast<double>(one);
  // |ndc| <= guard keeps |screen| <= (guard + 1) * extent / 2 = max_sample_extent samples
  // (the header's bound): fixed-point values within 2^27, edge products within 2^57.
  vp.guard = static_cast<float>(
      static_cast<double>(2 * max_sample_extent) / static_cast<double>(std::max(sample_w, sample_h)) - 1.0);

  const CameraModel model(camera, camera.width, camera.height);
  pass.clip_from_world = model.clip_from_camera() * model.camera_from_world();
  pass.tile_w = out.tile_sample_width();
  pass.tile_h = out.tile_sample_height();
  pass.tiles = static_cast<std::size_t>(out.tile_count());
  pass.chunk_size = std::max(min_triangle_chunk, (pass.triangle_count + max_chunks - 1) / max_chunks);
  pass.chunk_count = (pass.triangle_count + pass.chunk_size - 1) / pass.chunk_size;

  ProgressStages stages(progress);
  stages.enter(0.0, 0.1);
  vertex_stage(pass);
  stages.enter(0.1, 0.4);
  bin_triangles(pass);
  stages.enter(0.4, 0.5);
  prefix_sums(pass);
  stages.enter(0.5, 1.0);
  scan_convert(pass);
}

// Vertex stage: clip-space outcodes of every vertex, screen positions of
// those inside the guard band.
void Rasterizer::vertex_stage(const Pass& pass) {
  const std::size_t vertex_count = pass.vertex_count;
  check_memory(vertex_count, sizeof(ScreenVertex) + 1, "geometry.positions", "raster screen vertices");
  vertices_.resize(vertex_count);
  outcodes_.resize(vertex_count);
  const std::size_t vertex_chunks = (vertex_count + vertex_chunk - 1) / vertex_chunk;
  parallel_for(vertex_chunks, pass.threads, pass.progress, [&](std::size_t c) {
    const std::size_t end = std::min(vertex_count, (c + 1) * vertex_chunk);
    RasterGeometry::Cursor parts(pass.geometry.part_of_vertex(static_cast<std::uint32_t>(c * vertex_chunk)));
    for (std::size_t v = c * vertex_chunk; v < end; ++v) {
      const std::uint32_t index = static_cast<std::uint32_t>(v);
      const glm::vec4 p =
          clip_position(pass.clip_from_world, RasterGeometry::position(parts.vertex_part(index), index));
      const std::uint8_t code = outcode(p, pass.vp.guard);
      outcodes_[v] = code;
      if ((code & (clip_bits | out_invalid)) == 0) vertices_[v] = project(p, pass.vp);
    }
  });
}

// Binning: triangles in chunks, each chunk listing its pieces per tile in
// triangle order; chunks are concatenated in order afterwards.
void Rasterizer::bin_triangles(Pass& pass) {
  const RasterGeometry& geometry = pass.geometry;
  const std::size_t vertex_count = pass.vertex_count, triangle_count = pass.triangle_count;
  const std::size_t tiles = pass.tiles, chunk_size = pass.chunk_size, chunk_count = pass.chunk_count;
  Progress& progress = pass.progress;
  check_memory(chunk_count * tiles, sizeof(std::uint32_t), "camera.resolution", "raster tile bins");
  chunks_.resize(chunk_count);
  chunk_tile_offsets_.assign(chunk_count * tiles, 0u);
  std::atomic<std::uint64_t> total_refs{0};
  constexpr std::size_t memory_check_interval = std::size_t{1} << 20;
  parallel_for(chunk_count, pass.threads, progress, [&](std::size_t c) {
    Chunk& chunk = chunks_[c];
    chunk.refs.clear();
    chunk.clipped.clear();
    Binner binner{pass.vp, pass.tile_w, pass.tile_h, pass.out.tiles_x(), chunk_tile_offsets_.data() + c * tiles,
                  chunk.refs};
    std::size_t next_check = memory_check_interval;
    const std::size_t end = std::min(triangle_count, (c + 1) * chunk_size);
    RasterGeometry::Cursor parts(geometry.part_of_triangle(static_cast<std::uint32_t>(c * chunk_size)));
    for (std::size_t t = c * chunk_size; t < end; ++t) {
      // Huge triangles can make one chunk slow: keep cancel within 100 ms.
      if ((t & (cancel_check_interval - 1)) == 0) progress.check_cancelled();
      const RasterGeometry::Part& part = parts.triangle_part(static_cast<std::uint32_t>(t));
      const glm::uvec3 tri = RasterGeometry::corners(part, static_cast<std::uint32_t>(t));
      // Within its own part (one part without instances: the whole array),
      // so that the clipper's placement below reads the part's vertices.
      const glm::uvec3 local = tri - glm::uvec3(part.first_vertex);
      const std::uint32_t part_vertices = part.end_vertex - part.first_vertex;
      if (local.x >= part_vertices || local.y >= part_vertices || local.z >= part_vertices)
        throw Error(Status::invalid_argument, "geometry.triangles[" + std::to_string(t) + "]",
                    "refers to a vertex past the " + std::to_string(vertex_count) + " positions");
      const std::uint8_t c0 = outcodes_[tri.x], c1 = outcodes_[tri.y], c2 = outcodes_[tri.z];
      const std::uint8_t any = c0 | c1 | c2;
      if ((any & out_invalid) || (c0 & c1 & c2 & frustum_bits)) continue;
      const std::uint32_t id = static_cast<std::uint32_t>(t);
      if (any & clip_bits) {
        // The vertex stage's values: the same placement, the same product.
        const glm::vec4 clip[3] = {clip_position(pass.clip_from_world, RasterGeometry::position(part, tri.x)),
                                   clip_position(pass.clip_from_world, RasterGeometry::position(part, tri.y)),
                                   clip_position(pass.clip_from_world, RasterGeometry::position(part, tri.z))};
        clip_triangle(clip, any, id, pass.vp, chunk.clipped, binner);
      } else {
        const ScreenVertex& v0 = vertices_[tri.x];
        const ScreenVertex& v1 = vertices_[tri.y];
        const ScreenVertex& v2 = vertices_[tri.z];
        const std::int64_t x[3] = {v0.x, v1.x, v2.x}, y[3] = {v0.y, v1.y, v2.y};
        binner.add(x, y, id);
      }
      if (chunk.refs.size() >= next_check) {
        next_check += memory_check_interval;
        check_memory(total_refs.load(std::memory_order_relaxed) + chunk.refs.size(),
                     sizeof(BinRef) + sizeof(std::uint32_t), "geometry", "raster tile bins");
      }
    }
    total_refs.fetch_add(chunk.refs.size(), std::memory_order_relaxed);
  });
}

// Exclusive prefix sums, tile-major then chunk order: bins_ holds, tile by
// tile, every chunk's entries in chunk order, i.e. in triangle order.
void Rasterizer::prefix_sums(Pass& pass) {
  const std::size_t tiles = pass.tiles, chunk_count = pass.chunk_count;
  tile_begin_.resize(tiles + 1);
  std::uint64_t running = 0;
  for (std::size_t t = 0; t < tiles; ++t) {
    tile_begin_[t] = static_cast<std::uint32_t>(running);
    for (std::size_t c = 0; c < chunk_count; ++c) {
      std::uint32_t& slot = chunk_tile_offsets_[c * tiles + t];
      const std::uint32_t n = slot;
      slot = static_cast<std::uint32_t>(running);
      running += n;
    }
    if (running >= std::numeric_limits<std::uint32_t>::max())
      throw Error(Status::out_of_memory, "geometry", "more than 2^32 raster tile bin entries");
  }
  tile_begin_[tiles] = static_cast<std::uint32_t>(running);
  check_memory(running, sizeof(std::uint32_t), "geometry", "raster tile bins");
  bins_.resize(running);
  std::vector<std::uint32_t>& clip_base = pass.clip_base;
  clip_base.assign(chunk_count + 1, 0u);
  for (std::size_t c = 0; c < chunk_count; ++c)
    clip_base[c + 1] = clip_base[c] + static_cast<std::uint32_t>(chunks_[c].clipped.size());
  clipped_.resize(clip_base[chunk_count]);
  parallel_for(chunk_count, pass.threads, pass.progress, [&](std::size_t c) {
    std::uint32_t* offsets = chunk_tile_offsets_.data() + c * tiles;
    const std::uint32_t base = clip_base[c];
    for (const BinRef& ref : chunks_[c].refs) {
      const std::uint32_t e = (ref.entry & clipped_flag) ? (ref.entry + base) : ref.entry;
      bins_[offsets[ref.tile]++] = e;
    }
    std::copy(chunks_[c].clipped.begin(), chunks_[c].clipped.end(), clipped_.begin() + base);
  });
}

// Scan conversion, tile by tile; within a tile in triangle order.
void Rasterizer::scan_convert(const Pass& pass) {
  const RasterGeometry& geometry = pass.geometry;
  Progress& progress = pass.progress;
  VisibilityBuffer& out = pass.out;
  std::vector<std::uint32_t>* counts = pass.counts;
  const int tile_w = pass.tile_w, tile_h = pass.tile_h;
  const int tile_count = out.tile_count();
  const int tiles_x = out.tiles_x();
  parallel_for(static_cast<std::size_t>(tile_count), pass.threads, progress, [&](std::size_t t) {
    TileRect r;
    r.x0 = static_cast<int>(t % tiles_x) * tile_w;
    r.y0 = static_cast<int>(t / tiles_x) * tile_h;
    r.x1 = std::min(r.x0 + tile_w, pass.vp.width);
    r.y1 = std::min(r.y0 + tile_h, pass.vp.height);
    r.stride = tile_w;
    r.block = out.data() + t * out.tile_capacity();
    r.counts = counts ? counts->data() + t * out.tile_capacity() : nullptr;
    for (int y = 0; y < r.y1 - r.y0; ++y)
      std::fill_n(r.block + static_cast<std::size_t>(y) * r.stride, r.x1 - r.x0,
                  VisibilitySample{std::numeric_limits<float>::infinity(), no_triangle, 0.0f, 0.0f});
    Setup s;
    const std::uint32_t first = tile_begin_[t], last = tile_begin_[t + 1];
    // A tile's unclipped entries come in triangle order: each cursor walks
    // the parts forwards.
    RasterGeometry::Cursor parts(geometry), parts_8(geometry), parts_16(geometry);
    for (std::uint32_t i = first; i < last; ++i) {
      // A tile holding many triangles is one long task: check cancel inside.
      if (((i - first) & (cancel_check_interval - 1)) == cancel_check_interval - 1) progress.check_cancelled();
      // Small triangles make this loop latency-bound on the triangle and
      // vertex fetches: prefetch the corners a few entries ahead, and the
      // triangles further ahead so their indices are there by then.
      if (i + 16 < last && !(bins_[i + 16] & clipped_flag)) {
        const std::uint32_t ahead = bins_[i + 16];
        const RasterGeometry::Part& part = parts_16.triangle_part(ahead);
        __builtin_prefetch(&part.triangles[ahead - part.first_triangle]);
      }
      if (i + 8 < last && !(bins_[i + 8] & clipped_flag)) {
        const std::uint32_t ahead_id = bins_[i + 8];
        const glm::uvec3 ahead = RasterGeometry::corners(parts_8.triangle_part(ahead_id), ahead_id);
        __builtin_prefetch(&vertices_[ahead.x]);
        __builtin_prefetch(&vertices_[ahead.y]);
        __builtin_prefetch(&vertices_[ahead.z]);
      }
      const std::uint32_t e = bins_[i];
      if (e & clipped_flag) {
        const ClippedTriangle& piece = clipped_[e & ~clipped_flag];
        for (int k = 0; k < 3; ++k) setup_vertex(s, k, piece.v[k], piece.b1[k], piece.b2[k]);
        s.id = piece.triangle;
      } else {
        const glm::uvec3 tri = RasterGeometry::corners(parts.triangle_part(e), e);
        setup_vertex(s, 0, vertices_[tri.x], 0.0f, 0.0f);
        setup_vertex(s, 1, vertices_[tri.y], 1.0f, 0.0f);
        setup_vertex(s, 2, vertices_[tri.z], 0.0f, 1.0f);
        s.id = e;
      }
      if (counts)
        scan_triangle<true>(s, r);
      else
        scan_triangle<false>(s, r);
    }
  });
}

}  // namespace illum
