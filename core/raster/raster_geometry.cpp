#include "core/raster/raster_geometry.h"

#include <algorithm>
#include <limits>
#include <string>

#include "core/util/error.h"

namespace illum {
namespace {

// Flattened indices are 32-bit, as the copy's are; the rasterizer's bins
// take 2^31 triangles.
std::uint32_t checked_end(std::uint64_t end, const char* what) {
  if (end > std::numeric_limits<std::int32_t>::max())
    throw Error(Status::invalid_argument, "geometry",
                std::string("more than 2^31 ") + what + " in the picture (instances counted)");
  return static_cast<std::uint32_t>(end);
}

}  // namespace

RasterGeometry::RasterGeometry(const SceneGeometry& g) : geometry_(&g) {
  if (!g.has_instances()) {
    add_flat(0, checked_end(g.positions.size(), "vertices"), 0, checked_end(g.triangles.size(), "triangles"));
    return;
  }
  // flatten()'s order (scene_geometry.cpp): object by object, the flat
  // arrays' objects as they are, each instance where its object is.
  const std::size_t objects = g.object_first_vertex.empty() ? 0 : g.object_first_vertex.size() - 1;
  std::vector<std::uint32_t> instance_of_object(objects, SceneGeometry::kNoInstance);
  for (std::size_t i = 0; i < g.instances.size(); ++i)
    instance_of_object[g.instances[i].object] = static_cast<std::uint32_t>(i);
  std::uint32_t flat_triangle = 0;
  for (std::size_t o = 0; o < objects; ++o) {
    if (instance_of_object[o] != SceneGeometry::kNoInstance) {
      add_instance(instance_of_object[o]);
      continue;
    }
    std::uint32_t end = flat_triangle;
    while (end < g.triangles.size() && g.triangle_object[end] == o) ++end;
    add_flat(g.object_first_vertex[o], g.object_first_vertex[o + 1], flat_triangle, end);
    flat_triangle = end;
  }
}

void RasterGeometry::add_flat(std::uint32_t first_vertex, std::uint32_t end_vertex, std::uint32_t first_triangle,
                              std::uint32_t end_triangle) {
  const std::uint32_t vertices = end_vertex - first_vertex, triangles = end_triangle - first_triangle;
  const std::uint32_t v = vertex_count_, t = triangle_count_;
  vertex_count_ = checked_end(std::uint64_t{vertex_count_} + vertices, "vertices");
  triangle_count_ = checked_end(std::uint64_t{triangle_count_} + triangles, "triangles");
  // Objects of the flat arrays with no instance between them are contiguous
  // there too: one part.
  if (!parts_.empty() && parts_.back().instance == SceneGeometry::kNoInstance) {
    parts_.back().end_vertex = vertex_count_;
    parts_.back().end_triangle = triangle_count_;
    return;
  }
  const SceneGeometry& g = *geometry_;
  Part p;
  p.first_vertex = v;
  p.end_vertex = vertex_count_;
  p.first_triangle = t;
  p.end_triangle = triangle_count_;
  p.source_triangle = first_triangle;
  p.triangles = g.triangles.data() + first_triangle;
  p.vertex_shift = v - first_vertex;  // modulo 2^32
  p.positions = g.positions.data() + first_vertex;
  // A bare geometry (rasterizer tests) may come without normals.
  p.normals = g.normals.size() == g.positions.size() ? g.normals.data() + first_vertex : nullptr;
  parts_.push_back(p);
}

void RasterGeometry::add_instance(std::uint32_t instance) {
  const InstanceGeometry& i = geometry_->instances[instance];
  const MeshGeometry& m = geometry_->meshes[i.mesh];
  Part p;
  p.instance = instance;
  p.first_vertex = vertex_count_;
  p.first_triangle = triangle_count_;
  vertex_count_ = checked_end(std::uint64_t{vertex_count_} + m.positions.size(), "vertices");
  triangle_count_ = checked_end(std::uint64_t{triangle_count_} + m.triangles.size(), "triangles");
  p.end_vertex = vertex_count_;
  p.end_triangle = triangle_count_;
  p.triangles = m.triangles.data();
  p.vertex_shift = p.first_vertex;
  p.positions = m.positions.data();
  p.normals = m.normals.data();
  p.placement = &i.placement;
  parts_.push_back(p);
}

const RasterGeometry::Part& RasterGeometry::search_triangle_part(std::uint32_t t) const {
  return *std::upper_bound(parts_.begin(), parts_.end(), t,
                           [](std::uint32_t x, const Part& p) { return x < p.end_triangle; });
}

const RasterGeometry::Part& RasterGeometry::search_vertex_part(std::uint32_t v) const {
  return *std::upper_bound(parts_.begin(), parts_.end(), v,
                           [](std::uint32_t x, const Part& p) { return x < p.end_vertex; });
}

RasterGeometry::Triangle RasterGeometry::triangle(const Part& p, std::uint32_t t) const {
  Triangle r;
  r.corners = corners(p, t);
  r.instance = p.instance;
  r.source = source(p, t);
  r.world = geometry_->world_triangle(p.instance, r.source);
  return r;
}

}  // namespace illum
