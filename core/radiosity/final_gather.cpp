#include "core/radiosity/final_gather.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/util/memory_limit.h"
#include "core/util/parallel.h"

namespace illum {
namespace {

// splitmix64's finaliser (Steele, Lea and Flood 2014): a fixed, well-mixed
// function of its input, so each node's jitter is its own.
std::uint64_t mix(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// A point of the unit square to the unit disk, Shirley and Chiu (1997)'s
// concentric map (it keeps the strata compact, unlike the polar map).
glm::dvec2 concentric_disk(double u, double v) {
  const double x = 2.0 * u - 1.0, y = 2.0 * v - 1.0;
  if (x == 0.0 && y == 0.0) return glm::dvec2(0.0);
  constexpr double kQuarter = std::numbers::pi / 4.0;
  if (std::abs(x) > std::abs(y)) return x * glm::dvec2(std::cos(kQuarter * y / x), std::sin(kQuarter * y / x));
  return y * glm::dvec2(std::sin(kQuarter * x / y), std::cos(kQuarter * x / y));
}

// The point a node gathers from: its lattice point moved 1 % of the way to
// its root's centre. A node on a root's edge (a wall meeting the floor)
// would otherwise start half its rays on the neighbour's plane, where they
// may slip out of a closed scene at t ~ 0; 1 % of a root is far below the
// scale the indirect light varies on.
glm::vec3 gather_point(const PatchRoot& r, const VertexBrightness::Node& n) {
  const double L = kLatticeSize;
  const glm::dvec2 centre = r.is_quad() ? glm::dvec2(0.5 * L * r.nu, 0.5 * L * r.nv) : glm::dvec2(L / 3.0, L / 3.0);
  const glm::dvec2 q = glm::dvec2(n.a, n.b) + 0.01 * (centre - glm::dvec2(n.a, n.b));
  return glm::vec3(root_point(r, q.x, q.y));
}

struct Chunk {
  std::vector<std::uint32_t> count;  // entries per node of the chunk
  std::vector<std::uint32_t> leaf;
  std::vector<float> weight;
  std::uint64_t rays = 0;
};

// One node's side x side rays as one stream: the leaf each front-facing hit
// lands in (kNoIndex for a miss or a back face).
void trace_node(const RadiosityMesh& mesh, const VertexBrightness& layout, const RayScene& scene,
                const VertexBrightness::Node& node, int side, std::vector<Ray>& rays,
                std::vector<RayScene::Hit>& hits, std::vector<std::uint32_t>& leaves) {
  const PatchRoot& r = mesh.patches.roots[node.root];
  const glm::vec3 nrm = r.normal;
  const glm::vec3 o = scene.offset_ray_origin(gather_point(r, node), nrm, RayScene::Side::front);
  const glm::vec3 t = glm::normalize(glm::cross(nrm, std::abs(nrm.x) > 0.5f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0)));
  const glm::vec3 b = glm::cross(nrm, t);
  const std::uint64_t seed = mix((static_cast<std::uint64_t>(node.root) << 40) ^
                                 (static_cast<std::uint64_t>(node.a) << 20) ^ node.b ^
                                 (static_cast<std::uint64_t>(side) << 58));
  rays.clear();
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      const std::uint64_t h = mix(seed + static_cast<std::uint64_t>(i * side + j));
      const double u = (i + static_cast<double>(h >> 40) * 0x1.0p-24) / side;
      const double v = (j + static_cast<double>(h & 0xffffffu) * 0x1.0p-24) / side;
      const glm::dvec2 d = concentric_disk(u, v);
      const double z = std::sqrt(std::max(0.0, 1.0 - glm::dot(d, d)));
      const glm::vec3 dir = static_cast<float>(d.x) * t + static_cast<float>(d.y) * b + static_cast<float>(z) * nrm;
      rays.push_back({o, glm::normalize(dir)});
    }
  hits.resize(rays.size());
  scene.intersect(rays, hits);
  leaves.assign(rays.size(), kNoIndex);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (!hits[i].hit()) continue;
    const std::uint32_t root = mesh.patches.triangle_root[hits[i].triangle];
    if (root == kNoIndex || glm::dot(mesh.patches.roots[root].normal, rays[i].direction) >= 0.0f) continue;
    const VertexBrightness::Location l = layout.locate(mesh, root, rays[i].origin + hits[i].t * rays[i].direction);
    leaves[i] = mesh.leaves[VertexBrightness::leaf_of(l)];
  }
}

// The standard error of the mean of `importance` over the hits, relative to
// that mean (0 when the mean is 0): the plain sample variance, an upper
// bound for the stratified estimate's.
double relative_error(std::span<const std::uint32_t> leaves, std::span<const float> importance) {
  double sum = 0.0, sum2 = 0.0;
  for (std::uint32_t e : leaves) {
    const double v = e == kNoIndex ? 0.0 : importance[e];
    sum += v;
    sum2 += v * v;
  }
  const double k = static_cast<double>(leaves.size());
  const double mean = sum / k;
  if (!(mean > 0.0)) return 0.0;
  return std::sqrt(std::max(0.0, sum2 / k - mean * mean) / k) / mean;
}

// Nodes [begin, end): each traced at the pilot's side, and again at twice
// the side while the importance's relative error is above the target (up to
// the largest side); then the leaves hit, sorted and merged, with their shares.
void gather_chunk(const RadiosityMesh& mesh, const VertexBrightness& layout, const RayScene& scene,
                  const FinalGather::Settings& settings, std::span<const float> importance,
                  std::span<const float> areas, std::size_t begin,
                  std::size_t end, Chunk& out) {
  std::vector<Ray> rays;
  std::vector<RayScene::Hit> hits;
  std::vector<std::uint32_t> leaves;
  out.count.assign(end - begin, 0);
  const double patch = mesh.patches.max_patch_size;
  for (std::size_t n = begin; n < end; ++n) {
    if (layout.node_is_t_vertex(n)) continue;
    const double scaled = settings.max_side * std::sqrt(static_cast<double>(areas[n])) / patch;
    int top = std::clamp(static_cast<int>(std::lround(scaled)), settings.min_side, settings.max_side);
    int side = std::min(settings.side, top);
    // A node on an open edge (a concave corner's line, where the refinement
    // leaves small leaves) sees the neighbour's plane at close range over
    // half its hemisphere: its own value shows along the whole line, so it
    // takes at least edge_side.
    if (layout.node_on_open_edge(n)) side = top = std::max(top, settings.edge_side);
    for (;;) {
      trace_node(mesh, layout, scene, layout.node(n), side, rays, hits, leaves);
      out.rays += rays.size();
      if (side >= top || relative_error(leaves, importance) <= settings.error) break;
      side = std::min(2 * side, top);
    }
    std::sort(leaves.begin(), leaves.end());
    const float share = 1.0f / static_cast<float>(leaves.size());
    for (std::size_t s = 0; s < leaves.size();) {
      std::size_t e = s;
      while (e < leaves.size() && leaves[e] == leaves[s]) ++e;
      if (leaves[s] != kNoIndex) {
        out.leaf.push_back(leaves[s]);
        out.weight.push_back(static_cast<float>(e - s) * share);
        ++out.count[n - begin];
      }
      s = e;
    }
  }
}

}  // namespace

FinalGather::FinalGather(const RadiosityMesh& mesh, const VertexBrightness& layout, const RayScene& rays,
                         std::span<const float> importance, const Settings& settings, Progress& progress) {
  const std::size_t nodes = layout.node_count();
  // Entries: at most one per pilot ray and node on average (most nodes keep
  // the pilot), 12 bytes each.
  check_memory(nodes, static_cast<std::uint64_t>(settings.side) * settings.side * 12 + 8, "radiosity",
               "the final gather");
  constexpr std::size_t kChunk = 64;
  std::vector<Chunk> chunks((nodes + kChunk - 1) / kChunk);
  const std::vector<float> areas = layout.node_leaf_areas(mesh);
  parallel_for(chunks.size(), settings.threads, progress, [&](std::size_t c) {
    const std::size_t begin = c * kChunk, end = std::min(nodes, begin + kChunk);
    gather_chunk(mesh, layout, rays, settings, importance, areas, begin, end, chunks[c]);
  });
  node_root_.resize(nodes);
  for (std::size_t n = 0; n < nodes; ++n) node_root_[n] = layout.node(n).root;
  first_.assign(1, 0);
  first_.reserve(nodes + 1);
  for (const Chunk& c : chunks) {
    for (std::uint32_t count : c.count) first_.push_back(first_.back() + count);
    leaf_.insert(leaf_.end(), c.leaf.begin(), c.leaf.end());
    weight_.insert(weight_.end(), c.weight.begin(), c.weight.end());
    rays_ += c.rays;
  }
}

std::vector<Rgb> FinalGather::node_values(std::span<const Rgb> seen, std::span<const Rgb> root_rho,
                                          std::span<const Rgb> root_own) const {
  std::vector<Rgb> out(node_root_.size(), Rgb(0.0f));
  for (std::size_t n = 0; n < node_root_.size(); ++n) {
    if (first_[n] == first_[n + 1]) {
      out[n] = root_own[node_root_[n]];
      continue;
    }
    Rgb sum(0.0f);
    for (std::uint32_t i = first_[n]; i < first_[n + 1]; ++i) sum += weight_[i] * seen[leaf_[i]];
    out[n] = root_own[node_root_[n]] + root_rho[node_root_[n]] * sum;
  }
  return out;
}

std::size_t FinalGather::memory_bytes() const {
  return (node_root_.capacity() + first_.capacity() + leaf_.capacity() + weight_.capacity()) * 4;
}

}  // namespace illum
