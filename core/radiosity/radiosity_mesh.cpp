#include "core/radiosity/radiosity_mesh.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <charconv>
#include <cmath>
#include <mutex>
#include <numbers>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "core/radiosity/direct_light.h"
#include "core/radiosity/emitter_light.h"
#include "core/radiosity/form_factor.h"
#include "core/util/progress_stages.h"
#include "core/shading/illumination.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum {

int facing_cone(const glm::vec3& n) {
  const glm::vec3 a = glm::abs(n);
  const int axis = a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  return (2 * axis + (n[axis] > 0.0f ? 1 : 0)) * 4 + 2 * (n[u] > 0.0f ? 1 : 0) + (n[v] > 0.0f ? 1 : 0);
}

void cell_sample_points(const PatchRoot& root, const Cell& cell, int depth, std::vector<glm::dvec3>& out) {
  if (depth == 0) {
    std::array<glm::dvec3, 4> poly;
    const int n = cell_polygon(root, cell, poly);
    glm::dvec3 c(0.0);
    for (int k = 0; k < n; ++k) c += poly[k];
    out.push_back(c / static_cast<double>(n));
    return;
  }
  for (const Cell& child : cell_children(cell, !root.is_quad())) cell_sample_points(root, child, depth - 1, out);
}

namespace {

constexpr double kPi = std::numbers::pi;

// The reflectance the refinement oracle assumes for every surface (about
// the Cornell box's mean), instead of the materials' kd: the mesh then does
// not depend on kd, so a kd edit re-solves on the kept links and gives
// exactly a fresh render's image (a kd-driven oracle refines differently for
// every kd).
constexpr double kReferenceReflectance = 0.6;

// Shadow feelers per emitter for the refinement's direct-light estimate (a
// 2 x 2 grid: it decides where to split, the display and the solve gather
// with their own).
constexpr int kEstimateFeelers = 4;

// The refinement's fixed balances (issue 16: they were settable from tests
// only). render.radiosity's link_error, max_levels, cluster_distance and
// visibility_rays are the knobs a scene sets, each with a meaning for it
// (accuracy against cost); these are not: each bounds one way the
// hierarchy's averages go wrong, relative to the same threshold the knobs
// set, and was chosen once against the exact and furnace answers of
// tests/unit/radiosity and the Cycles references of tests/radiosity.

// A patch-to-patch link whose factor exceeds this is refined however dim its
// source (Hanrahan, Salzman & Aupperle 1991's second oracle, F_eps): a large
// factor is too coarse an average for the receiver's parts. A factor is a
// share of the receiver's hemisphere, so the bound is dimensionless and the
// same for every scene.
constexpr double kMaxLinkFactor = 0.2;

// A cluster within cluster_distance is linked whole (its kernel is then
// the exact sum over its patches, Builder::cluster_kernel) when its transfer
// to the receiver is below this share of the link threshold: receivers much
// smaller than the scene (a scanned mesh's own triangles) then gather from a
// few clusters rather than from every patch near them. 0 opens every near
// cluster. Kept small because a cluster's brightness is direction-blind: a
// receiver that takes a curved object's cluster whole sees its lit and its
// shaded sides alike, so the floor under the blob of
// tests/radiosity/cornell_blob.json read up to 4.5 times Cycles' at 0.25
// (35.7 % relative RMS over the image; 14.7 % at 0.05, 6.3 % at 0.01, 4.0 %
// at 0 with five times the links). A share of link_error's threshold, so
// link_error already scales it.
constexpr double kNearClusterShare = 0.01;

// Gauss–Legendre points per direction on the receiver for patch-to-patch
// form factors (the inner integral is exact): at least kMinQuadratureOrder,
// more for receivers large beside their distance to the source, up to
// kMaxQuadratureOrder (form_factor.h, adaptive_quadrature_order). The order
// follows the pair's geometry by itself; the cap bounds the cost of the
// pairs next to a shared edge, whose integrand is singular there and which
// refinement splits instead (their parts are then farther apart beside their
// size). gauss_legendre.h's tables reach kMaxGaussLegendreOrder.
constexpr int kMinQuadratureOrder = 2;
constexpr int kMaxQuadratureOrder = 10;
static_assert(kMaxQuadratureOrder <= kMaxGaussLegendreOrder);

// A receiver is split while the point-to-source factor varies across it by
// more than kVariationError * (reference brightness) / B_source: its parts
// all take the link's average factor, so the variation is the error of
// their row sums (Hanrahan, Salzman & Aupperle 1991). Relative to the
// reference brightness, like link_error's threshold.
constexpr double kVariationError = 0.1;

// Visibility rays of a partly occluded link (render.radiosity.visibility_rays
// gives the first estimate's): a link found partly hidden is either refined
// (above a quarter of the threshold) or traced again with this many, so its
// visibility is a share in steps of 1/16 (tests/scenes/README.md,
// render.radiosity.visibility_rays, says so).
constexpr int kPartialRays = 16;

// Receivers are split where the lamps' and gathered emitters' direct light
// across them varies by more than kLampError * (reference brightness): the
// shadow boundaries of lamps (Lischinski, Tampieri & Greenberg 1992 mesh
// along them). Relative to the reference brightness, so the same for every
// scene's exposure.
constexpr double kLampError = 0.05;

// A setting's float as the decimal it was written as (0.02f -> 0.02): the
// scene file and the C ABI carry floats, while the thresholds are doubles,
// so a setting gives the mesh of its decimal on every platform (to_chars
// and from_chars ignore the locale, which Blender may have set).
double written_value(float value) {
  char text[32];
  const char* end = std::to_chars(text, text + sizeof text, value).ptr;
  double decimal = value;
  std::from_chars(text, end, decimal);
  return decimal;
}

// render.radiosity's mesh settings as the builder reads them.
struct MeshSettings {
  double link_error, cluster_distance;
  int max_levels, visibility_rays;
  explicit MeshSettings(const RadiositySettings& s)
      : link_error(written_value(s.link_error)), cluster_distance(written_value(s.cluster_distance)),
        max_levels(s.max_levels), visibility_rays(s.visibility_rays) {}
};

// A source of a link: a cluster, or a cell of any root.
struct Source {
  std::uint32_t cluster = kNoIndex;
  Cell cell;
};

struct LocalNode {
  Cell cell;
  std::uint32_t first_child = kNoIndex;  // four consecutive nodes
};

struct LocalLink {
  std::uint32_t node;
  Source source;
  float factor;
  // How much the point-to-source kernel varies over the receiver (max - min
  // at its sample points), times the visibility: a bound on how far a part
  // of the receiver's own factor can be from `factor` (push_scale).
  // kSpreadUnknown for cluster links until push_scale needs it (most of
  // their receivers are leaves: it would be wasted).
  float spread;
};
constexpr float kSpreadUnknown = -1.0f;

// What one base patch's refinement produced: its own subtree and its links.
struct ReceiverTree {
  std::vector<LocalNode> nodes;
  std::vector<LocalLink> links;
  std::uint64_t rays = 0;
};

struct CellInfo {
  std::array<glm::dvec3, 4> poly;
  int sides;
  double area;
  glm::dvec3 centre;
};

class Builder {
 public:
  Builder(const Scene& scene, const SceneGeometry& geometry, const RayScene& rays, RadiosityMesh& mesh)
      : scene_(scene), geometry_(geometry), rays_(rays), settings_(scene.render.radiosity), mesh_(mesh),
        illumination_(scene), emitters_(mesh.patches, scene.materials, kEstimateFeelers) {}

  void run(Progress& progress) {
    ProgressStages stages(progress);
    const PatchMesh& pm = mesh_.patches;
    const std::size_t nb = pm.base_patches.size();
    const int threads = scene_.render.threads;
    // The refinement's reference area is the automatic patch size squared,
    // so the accuracy does not depend on how coarse the base patches are.
    const double size = auto_patch_size(geometry_);
    const double finest = std::min<double>(size, pm.max_patch_size) / std::pow(2.0, settings_.max_levels);
    min_area_ = 0.5 * finest * finest;
    // Per base patch: area, centre and the brightness estimate E + rho H
    // (H at the centre).
    stages.enter(0.0, 0.05);
    base_area_.resize(nb);
    base_centre_.resize(nb);
    base_polygon_.resize(nb);
    base_estimate_.resize(nb);
    std::vector<std::uint64_t> chunk_rays((nb + 1023) / 1024, 0);
    parallel_for(chunk_rays.size(), threads, progress, [&](std::size_t chunk) {
      for (std::size_t i = chunk * 1024; i < std::min(nb, (chunk + 1) * 1024); ++i) {
        const Cell& c = pm.base_patches[i];
        const PatchRoot& root = pm.roots[c.root];
        const CellInfo info = cell_info(c);
        base_area_[i] = info.area;
        base_centre_[i] = info.centre;
        base_polygon_[i] = {info.poly, info.sides,
                            polygon_normal(std::span<const glm::dvec3>(info.poly.data(), info.sides))};
        const Material& m = scene_.materials[root.material];
        const Rgb h = direct_irradiance(glm::vec3(info.centre), root.normal, c.root, chunk_rays[chunk]);
        const Rgb b = m.emission + static_cast<float>(kReferenceReflectance) * h;
        base_estimate_[i] = std::max({b.x, b.y, b.z});
      }
    });
    for (std::uint64_t r : chunk_rays) mesh_.stats.rays += r;
    // The oracle's reference brightness: the area-weighted mean estimate plus
    // the classic ambient estimate of the interreflected light, rho/(1-rho)
    // times the mean (Cohen, Chen, Wallace & Greenberg 1988).
    double sum_a = 0.0, sum_ab = 0.0;
    for (std::size_t i = 0; i < nb; ++i) {
      sum_a += base_area_[i];
      sum_ab += base_area_[i] * base_estimate_[i];
    }
    const double mean = sum_a > 0.0 ? sum_ab / sum_a : 0.0;
    ambient_ = mean * kReferenceReflectance / (1.0 - kReferenceReflectance);
    reference_ = std::max(mean + ambient_, 1e-12);
    threshold_ = settings_.link_error * reference_ * size * size;
    lamp_threshold_ = kLampError * reference_;
    variation_threshold_ = kVariationError * reference_;
    // Per root, the brightest of its base patches (the oracle's B_j for cells).
    root_estimate_.assign(pm.roots.size(), 0.0f);
    for (std::size_t i = 0; i < nb; ++i) {
      float& r = root_estimate_[pm.base_patches[i].root];
      r = std::max(r, base_estimate_[i] + static_cast<float>(ambient_));
    }
    progress_ = &progress;
    build_clusters();

    // Refinement, one task per base patch: each writes only its own tree.
    stages.enter(0.05, 0.9);
    check_memory(nb, sizeof(ReceiverTree) + 64, "radiosity", "the link refinement");
    std::vector<ReceiverTree> trees(nb);
    // Links are counted as they are made, so that the memory cap stops a
    // refinement that would outgrow it long before it does.
    std::atomic<std::uint64_t> made{0};
    parallel_for(nb, threads, progress, [&](std::size_t i) {
      trees[i] = refine_receiver(static_cast<std::uint32_t>(i));
      const std::uint64_t total = made += trees[i].links.size() + trees[i].nodes.size();
      check_memory(total, sizeof(LocalLink) + 2 * sizeof(std::uint32_t) + sizeof(float), "radiosity",
                   "the links (" + std::to_string(total) + " so far; raise render.radiosity.max_patch_size or the memory limit)");
    });
    stages.enter(0.9, 1.0);
    const std::vector<float> openness = base_openness(trees);
    assemble(trees, progress);
    scale_pushes(progress);
    set_pull_weights(openness);
  }

 private:
  CellInfo cell_info(const Cell& c) const {
    CellInfo info;
    const PatchRoot& root = mesh_.patches.roots[c.root];
    info.sides = cell_polygon(root, c, info.poly);
    info.area = polygon_area(std::span<const glm::dvec3>(info.poly.data(), info.sides));
    info.centre = glm::dvec3(0.0);
    for (int k = 0; k < info.sides; ++k) info.centre += info.poly[k];
    info.centre /= info.sides;
    return info;
  }

  bool splittable(const Cell& c, double area) const {
    const PatchRoot& root = mesh_.patches.roots[c.root];
    const int base = root.is_quad() ? 0 : root.nu;
    return c.level < base + settings_.max_levels && c.level < kLatticeBits && area > min_area_;
  }

  // --- Clusters: a median-split bounding volume hierarchy of base patches ---
  void build_clusters() {
    const std::size_t nb = mesh_.patches.base_patches.size();
    set_units();
    mesh_.bvh_order.resize(nb);
    for (std::uint32_t i = 0; i < nb; ++i) mesh_.bvh_order[i] = i;
    if (nb > 1) {
      mesh_.clusters.reserve(nb);
      build_node(0, static_cast<std::uint32_t>(nb));
    }
    bvh_position_.resize(nb);
    for (std::uint32_t k = 0; k < nb; ++k) bvh_position_[mesh_.bvh_order[k]] = k;
    bvh_facing_.resize(nb);
    for (std::uint32_t k = 0; k < nb; ++k)
      bvh_facing_[k] = {glm::dvec3(base_normal(mesh_.bvh_order[k])), base_area_[mesh_.bvh_order[k]]};
  }

  std::uint32_t build_node(std::uint32_t first, std::uint32_t count) {
    const std::uint32_t index = static_cast<std::uint32_t>(mesh_.clusters.size());
    if ((index & 1023) == 0) progress_->check_cancelled();
    mesh_.clusters.emplace_back();
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    glm::vec3 clo = lo, chi = hi;
    for (std::uint32_t k = first; k < first + count; ++k) {
      const std::uint32_t b = mesh_.bvh_order[k];
      const Cell& c = mesh_.patches.base_patches[b];
      const PatchRoot& root = mesh_.patches.roots[c.root];
      std::array<glm::dvec3, 4> poly;
      const int n = cell_polygon(root, c, poly);
      for (int j = 0; j < n; ++j) {
        lo = glm::min(lo, glm::vec3(poly[j]));
        hi = glm::max(hi, glm::vec3(poly[j]));
      }
      clo = glm::min(clo, glm::vec3(base_centre_[b]));
      chi = glm::max(chi, glm::vec3(base_centre_[b]));
    }
    const std::uint32_t half = split_range(first, count, chi - clo);
    std::array<std::uint32_t, 2> child{};
    const std::uint32_t ranges[2][2] = {{first, half}, {first + half, count - half}};
    for (int s = 0; s < 2; ++s) {
      const auto [f, n] = ranges[s];
      child[s] = n == 1 ? (mesh_.bvh_order[f] | kBaseFlag) : build_node(f, n);
    }
    ClusterNode& node = mesh_.clusters[index];
    node.lo = lo;
    node.hi = hi;
    node.first = first;
    node.count = count;
    node.child = child;
    double area = 0.0, ab = 0.0;
    std::array<glm::dvec3, kFacingCones> facing{};
    for (std::uint32_t k = first; k < first + count; ++k) {
      const std::uint32_t b = mesh_.bvh_order[k];
      const glm::vec3 n = base_normal(b);
      area += base_area_[b];
      ab += base_area_[b] * base_estimate_[b];
      facing[facing_cone(n)] += base_area_[b] * glm::dvec3(n);
    }
    node.area = static_cast<float>(area);
    if (count > kExactFacing) {
      node.facing = static_cast<std::uint32_t>(mesh_.facing.size());
      FacingTable& table = mesh_.facing.emplace_back();
      for (int k = 0; k < kFacingCones; ++k) table[k] = glm::vec3(facing[k]);
    }
    node.brightness_estimate = static_cast<float>((area > 0.0 ? ab / area : 0.0) + ambient_);
    return index;
  }

  // The six groups of normals by their dominant axis and its sign.
  int normal_group(std::uint32_t b) const { return facing_cone(base_normal(b)) / 4; }

  // Reorders [first, first + count) of bvh_order and returns the size of the
  // first part. While the range mixes patches of several normal groups it is
  // split between groups, so that clusters below the top few face one way:
  // a cluster's brightness is then the mean of patches that all face a
  // receiver they can light, not diluted by back-facing or edge-on ones
  // (Sillion 1995's concern). Then at the median of the longest axis of the
  // patches' centres, a small object's patches kept together (split_units).
  // Ties are broken by index, so the split is the same on every run.
  std::uint32_t split_range(std::uint32_t first, std::uint32_t count, const glm::vec3& extent) {
    auto begin = mesh_.bvh_order.begin() + first;
    unsigned groups = 0;
    for (auto it = begin; it != begin + count; ++it) groups |= 1u << normal_group(*it);
    if (std::popcount(groups) > 1) {
      // The lower half of the groups present go first.
      int seen = 0, cut = 0;
      for (int g = 0; g < 6; ++g)
        if (groups & (1u << g) && ++seen == (std::popcount(groups) + 1) / 2) cut = g;
      const auto mid = std::stable_partition(begin, begin + count, [&](std::uint32_t b) { return normal_group(b) <= cut; });
      return static_cast<std::uint32_t>(mid - begin);
    }
    const std::uint32_t unit = base_unit_[*begin];
    if (std::any_of(begin, begin + count, [&](std::uint32_t b) { return base_unit_[b] != unit || unit == kNoIndex; }) &&
        std::any_of(begin, begin + count, [&](std::uint32_t b) { return base_unit_[b] != kNoIndex; }))
      return split_units(first, count);
    const int axis = extent.x >= extent.y ? (extent.x >= extent.z ? 0 : 2) : (extent.y >= extent.z ? 1 : 2);
    const std::uint32_t half = count / 2;
    std::nth_element(begin, begin + half, begin + count, [&](std::uint32_t a, std::uint32_t b) {
      const double ca = base_centre_[a][axis], cb = base_centre_[b][axis];
      return ca < cb || (ca == cb && a < b);
    });
    return half;
  }

  // Small objects (box diagonal at most kWholeObjectShare of the scene's)
  // are units: within a normal group their patches stay together, so each
  // instance's (issue 15: Blender's collection instances, particles,
  // scatter) patches facing one way lie under one cluster of their own. A
  // receiver beyond cluster_distance of it then links to that part whole,
  // and a near one opens it (cluster_case), instead of to clusters that cut
  // instances apart and mix them with their neighbours (Smits, Arvo &
  // Greenberg 1994 build clusters from the scene's objects too). Measured
  // on radiosity_instances_test.cpp's room with 16 instances: 347,094 ->
  // 319,277 links, mesh 5.9 -> 5.2 s. The rules are an object's, so an
  // instance and a copy of its mesh cluster alike (instancing_test.cpp).
  // Not units, because measured worse against Cycles (radiosity_cycles_test
  // .cpp): large objects (walls, a floor, the 20,480-triangle blob of
  // cornell_blob.json at half the scene's diagonal), split patch by patch
  // as before: with every object kept whole in each group the ceiling over
  // the blob read 7.1 % relative RMS (mean -6.1 %) against 5.0 %; and
  // emitting patches, whose light is gathered per leaf as area lights
  // (EmitterLight) anyway: keeping the lamp quad whole moved the blob
  // scene's image from 5.86 to 6.00 % RMS. Both Cycles scenes thus keep
  // their hierarchy bit for bit.
  static constexpr double kWholeObjectShare = 0.25;
  void set_units() {
    const PatchMesh& pm = mesh_.patches;
    const SceneGeometry& g = geometry_;
    const double scene = glm::length(glm::dvec3(g.bounds_max - g.bounds_min));
    std::vector<std::uint32_t> object_unit(g.object_first_vertex.empty() ? 0 : g.object_first_vertex.size() - 1,
                                           kNoIndex);
    for (std::uint32_t o = 0; o < object_unit.size(); ++o) {
      const std::uint32_t v0 = g.object_first_vertex[o], v1 = g.object_first_vertex[o + 1];
      if (v0 == v1) continue;
      glm::vec3 lo = g.positions[v0], hi = lo;
      for (std::uint32_t v = v0; v < v1; ++v) {
        lo = glm::min(lo, g.positions[v]);
        hi = glm::max(hi, g.positions[v]);
      }
      if (glm::length(glm::dvec3(hi - lo)) <= kWholeObjectShare * scene) object_unit[o] = o;
    }
    base_unit_.resize(pm.base_patches.size());
    for (std::size_t i = 0; i < pm.base_patches.size(); ++i) {
      const PatchRoot& root = pm.roots[pm.base_patches[i].root];
      const bool emits = glm::any(glm::greaterThan(scene_.materials[root.material].emission, Rgb(0.0f)));
      base_unit_[i] = emits ? kNoIndex : object_unit[g.triangle_object[root.triangles[0]]];
    }
  }

  // Splits a range of one normal group that holds a small object's patches
  // and others: at the median patch along the longest axis of the centres of
  // its items (each small object one item at the centre of its patches'
  // box, every other patch its own), no small object cut. Reorders the range
  // (stably) and returns the first part's size.
  std::uint32_t split_units(std::uint32_t first, std::uint32_t count) {
    auto begin = mesh_.bvh_order.begin() + first;
    struct Item {
      std::uint64_t key;  // a small object's index with the top bit set, or a base patch's
      glm::dvec3 lo, hi;
      std::uint32_t patches;
    };
    const auto key_of = [&](std::uint32_t b) {
      return base_unit_[b] == kNoIndex ? std::uint64_t{b} : (std::uint64_t{1} << 63) | base_unit_[b];
    };
    std::vector<Item> items;
    std::unordered_map<std::uint64_t, std::uint32_t> slot;  // key -> index in `items`
    for (auto it = begin; it != begin + count; ++it) {
      const auto [at, fresh] = slot.emplace(key_of(*it), static_cast<std::uint32_t>(items.size()));
      if (fresh) items.push_back({key_of(*it), base_centre_[*it], base_centre_[*it], 0});
      Item& item = items[at->second];
      item.lo = glm::min(item.lo, base_centre_[*it]);
      item.hi = glm::max(item.hi, base_centre_[*it]);
      ++item.patches;
    }
    glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    for (const Item& item : items) {
      lo = glm::min(lo, item.lo + item.hi);
      hi = glm::max(hi, item.lo + item.hi);
    }
    const glm::dvec3 extent = hi - lo;
    const int axis = extent.x >= extent.y ? (extent.x >= extent.z ? 0 : 2) : (extent.y >= extent.z ? 1 : 2);
    std::sort(items.begin(), items.end(), [&](const Item& a, const Item& b) {
      const double ca = a.lo[axis] + a.hi[axis], cb = b.lo[axis] + b.hi[axis];
      return ca < cb || (ca == cb && a.key < b.key);
    });
    // The first items holding half the patches, at least one item a side.
    std::size_t cut = 0;
    for (std::uint32_t below = 0; cut + 1 < items.size() && (cut == 0 || 2 * below < count); ++cut)
      below += items[cut].patches;
    std::unordered_set<std::uint64_t> lower;
    for (std::size_t k = 0; k < cut; ++k) lower.insert(items[k].key);
    const auto mid = std::stable_partition(begin, begin + count, [&](std::uint32_t b) { return lower.count(key_of(b)) != 0; });
    return static_cast<std::uint32_t>(mid - begin);
  }

  glm::vec3 base_normal(std::uint32_t b) const {
    return mesh_.patches.roots[mesh_.patches.base_patches[b].root].normal;
  }

  // Projected area of cluster c seen from direction d (unit, from the
  // cluster towards the viewer): sum over its patches of A max(0, n . d),
  // exactly for small clusters, by normal cones for large ones.
  double facing_area(const ClusterNode& c, const glm::dvec3& d) const {
    double sum = 0.0;
    if (c.facing == kNoIndex) {
      for (std::uint32_t k = c.first; k < c.first + c.count; ++k)
        sum += bvh_facing_[k].area * std::max(0.0, glm::dot(bvh_facing_[k].normal, d));
      return sum;
    }
    for (const glm::vec3& n : mesh_.facing[c.facing]) sum += std::max(0.0, glm::dot(glm::dvec3(n), d));
    return sum;
  }

  // --- Refinement of one receiver ---
  // cluster_kernel's values at one receiver point, by cluster: opening a
  // near cluster asks again for the kernels of the children its own sum
  // has just computed, at every level it is opened at. key[c] names the
  // point the value is for (kernel_key); 0 is no point.
  struct KernelMemo {
    std::vector<double> value;
    std::vector<std::uint64_t> key;
  };

  // --- Refinement of one receiver ---
  struct Task {
    ReceiverTree tree;
    std::vector<glm::dvec3> pa, pb;
    KernelMemo* memo = nullptr;  // lent by lend_memo for the task's duration
  };

  // The memos are lent to one task at a time, as many as tasks run at once.
  std::unique_ptr<KernelMemo> lend_memo() {
    const std::lock_guard<std::mutex> lock(memo_mutex_);
    if (memos_.empty()) {
      auto memo = std::make_unique<KernelMemo>();
      memo->value.assign(mesh_.clusters.size(), 0.0);
      memo->key.assign(mesh_.clusters.size(), 0);
      return memo;
    }
    std::unique_ptr<KernelMemo> memo = std::move(memos_.back());
    memos_.pop_back();
    return memo;
  }
  void return_memo(std::unique_ptr<KernelMemo> memo) {
    const std::lock_guard<std::mutex> lock(memo_mutex_);
    memos_.push_back(std::move(memo));
  }
  // The memo key of receiver node `node` of base patch `base`'s tree (its
  // centre is the kernel's point): unique within the build, never 0.
  static std::uint64_t kernel_key(std::uint32_t base, std::uint32_t node) {
    return ((static_cast<std::uint64_t>(base) << 32) | node) + 1;
  }

  // A receiver node with what refinement asks of it again and again, for
  // every source it meets.
  struct Receiver {
    std::uint32_t node;
    Cell cell;
    CellInfo info;
    bool can_split;
    std::array<std::vector<glm::dvec3>, 4> points;  // sample points by depth, made on first use
  };

  Receiver receiver(const Task& t, std::uint32_t node) const {
    Receiver r{node, t.tree.nodes[node].cell, {}, false, {}};
    r.info = cell_info(r.cell);
    r.can_split = splittable(r.cell, r.info.area);
    return r;
  }

  ReceiverTree refine_receiver(std::uint32_t base) {
    Task t;
    std::unique_ptr<KernelMemo> memo = lend_memo();
    t.memo = memo.get();
    const Cell& cell = mesh_.patches.base_patches[base];
    t.tree.nodes.push_back({cell, kNoIndex});
    if (!illumination_.lights().empty() || !emitters_.empty()) refine_lamps(t, 0);
    Source top;
    if (!mesh_.clusters.empty()) top.cluster = 0;
    else top.cell = cell;  // a single base patch: nothing to link to
    if (top.cluster != kNoIndex) {
      Receiver r = receiver(t, 0);
      refine(t, r, top, base);
    }
    return_memo(std::move(memo));
    return std::move(t.tree);
  }

  void split(Task& t, std::uint32_t node) {
    if (t.tree.nodes[node].first_child != kNoIndex) return;
    const Cell c = t.tree.nodes[node].cell;
    const bool tri = !mesh_.patches.roots[c.root].is_quad();
    const std::uint32_t first = static_cast<std::uint32_t>(t.tree.nodes.size());
    for (const Cell& ch : cell_children(c, tri)) t.tree.nodes.push_back({ch, kNoIndex});
    t.tree.nodes[node].first_child = first;
  }

  // The light arriving at p straight from the lamps and from the emitting
  // patches the display gathers as area lights (EmitterLight): what the
  // brightness estimate and the shadow-boundary refinement follow. Without
  // the emitters a scene lit only by a glowing patch (the Cornell box) had
  // no shadow refinement at all, and every surface the same estimate, so
  // the floor in a block's shadow was one coarse leaf whose mean, lit part
  // included, lit the block's foot (Hanrahan, Salzman & Aupperle 1991
  // refine on the sources' brightness; Lischinski, Tampieri & Greenberg
  // 1992 mesh along the shadow boundaries of area lights).
  Rgb direct_irradiance(const glm::vec3& p, const glm::vec3& normal, std::uint32_t root, std::uint64_t& rays) const {
    Rgb h = lamp_irradiance(illumination_, rays_, p, normal, rays);
    if (emitters_.empty()) return h;
    const EmitterLight::Receiver r{p, normal, root};
    Rgb e(0.0f);
    emitters_.irradiance(rays_, std::span(&r, 1), std::span(&e, 1), rays);
    return h + e;
  }

  // Splits receivers where the direct light (lamps and gathered emitters)
  // varies across them.
  void refine_lamps(Task& t, std::uint32_t node) {
    const Cell c = t.tree.nodes[node].cell;
    const PatchRoot& root = mesh_.patches.roots[c.root];
    const CellInfo info = cell_info(c);
    if (!splittable(c, info.area)) return;
    t.pa.clear();
    cell_sample_points(root, c, 1, t.pa);
    float lo = std::numeric_limits<float>::max(), hi = 0.0f;
    for (const glm::dvec3& p : t.pa) {
      const Rgb b = static_cast<float>(kReferenceReflectance) *
                    direct_irradiance(glm::vec3(p), root.normal, c.root, t.tree.rays);
      const float v = std::max({b.x, b.y, b.z});
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (hi - lo <= lamp_threshold_) return;
    split(t, node);
    const std::uint32_t first = t.tree.nodes[node].first_child;
    for (std::uint32_t k = 0; k < 4; ++k) refine_lamps(t, first + k);
  }

  // The fraction of rays from receiver points to source points that arrive.
  double visibility(Task& t, Receiver& r, const Source& s, int depth) {
    const PatchRoot& rroot = mesh_.patches.roots[r.cell.root];
    const glm::vec3 nr = rroot.normal;
    if (r.points[depth].empty()) cell_sample_points(rroot, r.cell, depth, r.points[depth]);
    const std::vector<glm::dvec3>& pa = r.points[depth];
    t.pb.clear();
    std::vector<glm::vec3> target_normals;
    const std::size_t n = pa.size();
    if (s.cluster == kNoIndex) {
      cell_sample_points(mesh_.patches.roots[s.cell.root], s.cell, depth, t.pb);
    } else {
      // Representative base patches spread over the cluster's range.
      // Representative base patches spread over the cluster's range, each
      // the first from its spot on that faces the receiver (the facing area
      // already accounts for the others).
      const ClusterNode& c = mesh_.clusters[s.cluster];
      const glm::dvec3 rc = pa[0];
      for (std::size_t k = 0; k < n; ++k) {
        std::uint32_t at = c.first + static_cast<std::uint32_t>((k * 2 + 1) * c.count / (2 * n));
        for (std::uint32_t step = 0; step < 8 && at + 1 < c.first + c.count; ++step, ++at) {
          const std::uint32_t b = mesh_.bvh_order[at];
          const glm::vec3 bn = mesh_.patches.roots[mesh_.patches.base_patches[b].root].normal;
          if (glm::dot(glm::dvec3(bn), rc - base_centre_[b]) > 0.0) break;
        }
        const std::uint32_t b = mesh_.bvh_order[at];
        t.pb.push_back(base_centre_[b]);
        target_normals.push_back(mesh_.patches.roots[mesh_.patches.base_patches[b].root].normal);
      }
    }
    const glm::vec3 ns = s.cluster == kNoIndex ? mesh_.patches.roots[s.cell.root].normal : glm::vec3(0.0f);
    // Receiver point k looks at source point (7k + 5) mod n: the pairs cover
    // both patches without lining up.
    std::size_t visible = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t j = n == 1 ? 0 : (7 * k + 5) % n;
      const glm::vec3 o = rays_.offset_ray_origin(glm::vec3(pa[k]), nr, RayScene::Side::front);
      const glm::vec3 tn = s.cluster == kNoIndex ? ns : target_normals[j];
      const glm::vec3 e = rays_.offset_ray_origin(glm::vec3(t.pb[j]), tn, RayScene::Side::front);
      ++t.tree.rays;
      float t_max = 1.0f;
      if (s.cluster != kNoIndex) {
        // Only what lies between the receiver and the cluster's box occludes:
        // occlusion inside a cluster already darkens its patches' brightness.
        const ClusterNode& c = mesh_.clusters[s.cluster];
        const glm::vec3 d = e - o;
        float t_enter = 0.0f;
        for (int a = 0; a < 3; ++a) {
          if (d[a] == 0.0f) continue;
          const float t0 = (c.lo[a] - o[a]) / d[a], t1 = (c.hi[a] - o[a]) / d[a];
          t_enter = std::max(t_enter, std::min(t0, t1));
        }
        t_max = std::clamp(t_enter, 0.0f, 1.0f);
      }
      if (!rays_.occluded(o, e - o, t_max)) ++visible;
    }
    return static_cast<double>(visible) / static_cast<double>(n);
  }

  int depth_for(int rays) const {
    int d = 0;
    while ((1 << (2 * d)) < rays && d < 3) ++d;
    return d;
  }

  // Refines receiver r's link with s: links them, or recurses on the
  // children of one side.
  void refine(Task& t, Receiver& rs, const Source& s, std::uint32_t base) {
    if (s.cluster != kNoIndex) refine_cluster_link(t, rs, s, base);
    else refine_patch_link(t, rs, s, base);
  }

  void split_receiver(Task& t, Receiver& rs, const Source& s, std::uint32_t base) {
    split(t, rs.node);
    const std::uint32_t first = t.tree.nodes[rs.node].first_child;
    for (std::uint32_t k = 0; k < 4; ++k) {
      Receiver child = receiver(t, first + k);
      refine(t, child, s, base);
    }
  }

  // Refines the larger side of a patch pair (the receiver when it can be split).
  void descend_pair(Task& t, Receiver& rs, const Source& s, std::uint32_t base, double source_area, bool can_s) {
    if (rs.can_split && (!can_s || rs.info.area >= source_area)) {
      split_receiver(t, rs, s, base);
      return;
    }
    const bool tri = !mesh_.patches.roots[s.cell.root].is_quad();
    for (const Cell& ch : cell_children(s.cell, tri)) refine(t, rs, Source{kNoIndex, ch}, base);
  }

  // How a receiver must take a cluster: opened (it holds the receiver's own
  // base patch, or lies beside or behind it beyond where cluster_kernel
  // sums its children exactly), near (within cluster_distance radii plus
  // the receiver's size: opened unless its transfer is below
  // kNearClusterShare of the threshold, which small receivers such as a
  // scanned mesh's triangles are: they link to the cluster, whose kernel is
  // exact there, instead of to each of its patches), or far.
  enum class ClusterCase { open, near, far };
  ClusterCase cluster_case(const Receiver& rs, const ClusterNode& c, const glm::dvec3& nr, std::uint32_t base) const {
    const glm::dvec3 centre = 0.5 * (glm::dvec3(c.lo) + glm::dvec3(c.hi));
    const double radius = 0.5 * glm::length(glm::dvec3(c.hi - c.lo));
    const glm::dvec3 d = centre - rs.info.centre;
    const double dist = glm::length(d);
    const std::uint32_t at = bvh_position_[base];
    if (at >= c.first && at < c.first + c.count) return ClusterCase::open;
    const double cos_r = dist > 0.0 ? glm::dot(d, nr) / dist : 0.0;
    const bool exact_kernel = dist < kKernelDistance * radius;
    if (cos_r <= 0.0 && !exact_kernel) return ClusterCase::open;
    if (dist < settings_.cluster_distance * radius + std::sqrt(rs.info.area) || cos_r <= 0.0) return ClusterCase::near;
    return ClusterCase::far;
  }

  void refine_cluster_link(Task& t, Receiver& rs, const Source& s, std::uint32_t base) {
    const ClusterNode& c = mesh_.clusters[s.cluster];
    const CellInfo& r = rs.info;
    const glm::dvec3 nr(mesh_.patches.roots[rs.cell.root].normal);
    // Entirely behind the receiver's plane: nothing to exchange.
    double front = -std::numeric_limits<double>::max();
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 corner(k & 1 ? c.hi.x : c.lo.x, k & 2 ? c.hi.y : c.lo.y, k & 4 ? c.hi.z : c.lo.z);
      front = std::max(front, glm::dot(corner - r.centre, nr));
    }
    if (front <= 0.0) return;
    const ClusterCase kind = cluster_case(rs, c, nr, base);
    bool open = kind == ClusterCase::open;
    double f = 0.0;
    if (kind == ClusterCase::near) {
      f = cluster_kernel(r.centre, nr, s.cluster, t.memo, kernel_key(base, rs.node));
      // Nothing at the receiver's centre: open it, as a part may still see it.
      open = !(f > 0.0) || c.brightness_estimate * f * r.area > kNearClusterShare * threshold_;
    } else if (kind == ClusterCase::far) {
      f = cluster_kernel(r.centre, nr, s.cluster, t.memo, kernel_key(base, rs.node));
      const bool too_much = c.brightness_estimate * f * r.area > threshold_;
      open = too_much && (c.area >= r.area || !rs.can_split);
      if (!open && too_much) {
        split_receiver(t, rs, s, base);
        return;
      }
    }
    if (open) {
      for (std::uint32_t ch : c.child) {
        Source cs;
        if (ch & kBaseFlag) cs.cell = mesh_.patches.base_patches[ch & ~kBaseFlag];
        else cs.cluster = ch;
        refine(t, rs, cs, base);
      }
      return;
    }
    const double v = visibility(t, rs, s, depth_for(settings_.visibility_rays));
    if (v > 0.0)
      t.tree.links.push_back({rs.node, s, static_cast<float>(std::min(1.0, f * v)),
                              kSpreadUnknown});
  }

  // Whether the pair fails culling: the source wholly behind the receiver's
  // plane, or the receiver wholly behind the source's (patches are
  // one-sided), or both parts of one root.
  bool pair_culled(const CellInfo& r, const glm::dvec3& nr, const Cell& rc, const CellInfo& si, const Cell& sc) const {
    if (sc.root == rc.root) return true;
    const glm::dvec3 ns(mesh_.patches.roots[sc.root].normal);
    bool any_front = false, any_facing = false;
    for (int k = 0; k < si.sides; ++k) any_front |= glm::dot(si.poly[k] - r.centre, nr) > 0.0;
    for (int k = 0; k < r.sides; ++k) any_facing |= glm::dot(r.poly[k] - si.poly[0], ns) > 0.0;
    return !any_front || !any_facing;
  }

  // What a pair's factor and its spread over the receiver ask for.
  enum class PairStep { link, descend, split_receiver };
  PairStep pair_step(const FactorSpread& spread, double brightness, double area, bool can_r, bool can_s,
                     double margin) const {
    // Hanrahan et al.'s two tests: the transfer, and the factor itself (a
    // large factor is too coarse an average for the receiver's leaves,
    // however dim the source).
    if ((brightness * spread.mean * area > margin * threshold_ || spread.mean > margin * kMaxLinkFactor) &&
        (can_r || can_s))
      return PairStep::descend;
    // The receiver's parts would all take the average factor: split it
    // while the kernel varies across it by more than its share of the error.
    if (can_r && brightness * (spread.max - spread.min) > variation_threshold_) return PairStep::split_receiver;
    return PairStep::link;
  }

  void refine_patch_link(Task& t, Receiver& rs, const Source& s, std::uint32_t base) {
    const CellInfo& r = rs.info;
    const glm::dvec3 nr(mesh_.patches.roots[rs.cell.root].normal);
    const CellInfo si = cell_info(s.cell);
    if (pair_culled(r, nr, rs.cell, si, s.cell)) return;
    const std::span<const glm::dvec3> rpoly(r.poly.data(), r.sides), spoly(si.poly.data(), si.sides);
    const bool can_r = rs.can_split, can_s = splittable(s.cell, si.area);
    const double brightness = root_estimate_[s.cell.root];
    const int order =
        adaptive_quadrature_order(rpoly, spoly, kMinQuadratureOrder, kMaxQuadratureOrder);
    // Most pairs near the top of the hierarchy are refined anyway: a 2 x 2
    // estimate over the limits by twice, or whose kernel already varies too
    // much at its four points (which can only understate the variation),
    // decides that without the full adaptive rule.
    PairStep step = PairStep::link;
    if (order > 3) step = pair_step(polygon_form_factor_spread(rpoly, spoly, 3), brightness, r.area, can_r, can_s, 1.5);
    FactorSpread spread;
    if (step == PairStep::link) {
      spread = polygon_form_factor_spread(rpoly, spoly, order);
      if (spread.mean <= 0.0) return;
      step = pair_step(spread, brightness, r.area, can_r, can_s, 1.0);
    }
    if (step == PairStep::descend) return descend_pair(t, rs, s, base, si.area, can_s);
    if (step == PairStep::split_receiver) return split_receiver(t, rs, s, base);
    const double bfa = brightness * spread.mean * r.area;
    double v = visibility(t, rs, s, depth_for(settings_.visibility_rays));
    if (v > 0.0 && v < 1.0) {
      if (bfa * v > 0.25 * threshold_ && (can_r || can_s)) return descend_pair(t, rs, s, base, si.area, can_s);
      v = visibility(t, rs, s, depth_for(kPartialRays));
    }
    if (v > 0.0)
      t.tree.links.push_back({rs.node, s, static_cast<float>(spread.mean * v),
                              static_cast<float>(v * (spread.max - spread.min))});
  }

  // --- Assembly of the global hierarchy ---
  void assemble(std::vector<ReceiverTree>& trees, Progress& progress) {
    std::size_t link_total = 0;
    for (const ReceiverTree& t : trees) {
      link_total += t.links.size();
      mesh_.stats.rays += t.rays;
    }
    check_memory(link_total, 2 * sizeof(std::uint32_t) + sizeof(float), "radiosity",
                 std::to_string(link_total) + " links");
    const std::unordered_set<Cell, CellHash> needed = needed_cells(trees, progress);
    Numbering ids = number_elements(needed, progress);
    set_areas();
    const PatchMesh& pm = mesh_.patches;
    RadiosityHierarchy& h = mesh_.hierarchy;
    // Inner cells keep their exact area too (sums of exact children agree up
    // to rounding); receivers are the base patches in index order.
    h.receivers.resize(pm.base_patches.size());
    for (std::uint32_t i = 0; i < pm.base_patches.size(); ++i) h.receivers[i] = ids.cell.at(pm.base_patches[i]);
    link_rows(trees, ids, link_total);
    record_stats(link_total);
  }

  // Cells below the base patches that must exist: each receiver's own
  // refinement and every deeper cell some link takes light from. With a
  // cell, all its ancestors are in the set.
  std::unordered_set<Cell, CellHash> needed_cells(const std::vector<ReceiverTree>& trees, Progress& progress) const {
    const PatchMesh& pm = mesh_.patches;
    std::unordered_set<Cell, CellHash> needed;
    std::size_t node_total = 0;
    for (const ReceiverTree& t : trees) node_total += t.nodes.size();
    needed.reserve(node_total);
    for (const ReceiverTree& t : trees)
      for (std::size_t k = 1; k < t.nodes.size(); ++k) needed.insert(t.nodes[k].cell);
    for (std::uint32_t i = 0; i < trees.size(); ++i) {
      if ((i & 1023) == 0) progress.check_cancelled();
      for (const LocalLink& l : trees[i].links) {
        if (l.source.cluster != kNoIndex) continue;
        Cell c = l.source.cell;
        const bool tri = !pm.roots[c.root].is_quad();
        const int base_level = tri ? pm.roots[c.root].nu : 0;
        while (c.level > base_level && needed.insert(c).second) c = cell_parent(c, tri);
      }
    }
    return needed;
  }

  // Element ids of the cells and clusters.
  struct Numbering {
    std::unordered_map<Cell, std::uint32_t, CellHash> cell;
    std::vector<std::uint32_t> cluster;
  };

  // Element ids breadth first from the top, so that every element's
  // children are consecutive; sets the hierarchy's tree and the leaves.
  Numbering number_elements(const std::unordered_set<Cell, CellHash>& needed, Progress& progress) {
    const PatchMesh& pm = mesh_.patches;
    const std::size_t nb = pm.base_patches.size();
    RadiosityHierarchy& h = mesh_.hierarchy;
    Numbering ids;
    ids.cluster.assign(mesh_.clusters.size(), kNoIndex);
    struct Item {
      std::uint32_t cluster;  // kNoIndex for a cell
      Cell cell;
    };
    std::vector<Item> order;
    order.reserve(nb * 2);
    if (!mesh_.clusters.empty()) order.push_back({0, Cell{}});
    else
      for (std::uint32_t i = 0; i < nb; ++i) order.push_back({kNoIndex, pm.base_patches[i]});
    h.parent.assign(order.size(), RadiosityHierarchy::kNone);
    for (std::size_t k = 0; k < order.size(); ++k) {
      if ((k & 4095) == 0) progress.check_cancelled();
      const Item it = order[k];
      const std::uint32_t id = static_cast<std::uint32_t>(k);
      h.first_child.push_back(static_cast<std::uint32_t>(order.size()));
      if (it.cluster != kNoIndex) {
        ids.cluster[it.cluster] = id;
        element_cluster_.resize(id + 1, kNoIndex);
        element_cluster_[id] = it.cluster;
        h.child_count.push_back(2);
        h.is_cluster.push_back(1);
        mesh_.element_cell.push_back(Cell{kNoIndex, 0, false, 0, 0});
        for (std::uint32_t ch : mesh_.clusters[it.cluster].child) {
          if (ch & kBaseFlag) order.push_back({kNoIndex, pm.base_patches[ch & ~kBaseFlag]});
          else order.push_back({ch, Cell{}});
          h.parent.push_back(id);
        }
        continue;
      }
      ids.cell.emplace(it.cell, id);
      h.is_cluster.push_back(0);
      mesh_.element_cell.push_back(it.cell);
      const std::array<Cell, 4> children = cell_children(it.cell, !pm.roots[it.cell.root].is_quad());
      bool any = false;
      for (const Cell& ch : children) any |= needed.count(ch) != 0;
      if (!any || it.cell.level >= kLatticeBits) {
        h.child_count.push_back(0);
        mesh_.leaves.push_back(id);
        continue;
      }
      h.child_count.push_back(4);
      for (const Cell& ch : children) {
        order.push_back({kNoIndex, ch});
        h.parent.push_back(id);
      }
    }
    check_memory(order.size(), 64, "radiosity", std::to_string(order.size()) + " elements");
    return ids;
  }

  // Areas bottom-up (children have larger ids): leaves exactly, inner
  // elements the sums.
  void set_areas() {
    RadiosityHierarchy& h = mesh_.hierarchy;
    const std::size_t n = h.parent.size();
    std::vector<double> area(n, 0.0);
    for (std::size_t k = n; k-- > 0;) {
      if (h.child_count[k] == 0) area[k] = cell_info(mesh_.element_cell[k]).area;
      if (h.parent[k] != RadiosityHierarchy::kNone) area[h.parent[k]] += area[k];
    }
    h.area.resize(n);
    for (std::size_t k = 0; k < n; ++k) h.area[k] = static_cast<float>(area[k]);
  }

  // The links in compressed rows by receiver, in tree order; frees the trees.
  void link_rows(std::vector<ReceiverTree>& trees, const Numbering& ids, std::size_t link_total) {
    RadiosityHierarchy& h = mesh_.hierarchy;
    const std::size_t n = h.element_count();
    std::vector<std::uint32_t> count(n + 1, 0);
    for (const ReceiverTree& t : trees)
      for (const LocalLink& l : t.links) ++count[ids.cell.at(t.nodes[l.node].cell) + 1];
    for (std::size_t k = 0; k < n; ++k) count[k + 1] += count[k];
    h.link_begin = count;
    h.link_source.resize(link_total);
    h.link_factor.resize(link_total);
    link_spread_.resize(link_total);
    std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
    for (ReceiverTree& t : trees) {
      for (const LocalLink& l : t.links) {
        const std::uint32_t r = ids.cell.at(t.nodes[l.node].cell);
        const std::uint32_t src = l.source.cluster != kNoIndex ? ids.cluster[l.source.cluster] : ids.cell.at(l.source.cell);
        const std::uint32_t at = fill[r]++;
        h.link_source[at] = src;
        h.link_factor[at] = l.factor;
        link_spread_[at] = l.spread;
      }
      t = ReceiverTree{};
    }
  }

  void record_stats(std::size_t link_total) {
    const PatchMesh& pm = mesh_.patches;
    const RadiosityHierarchy& h = mesh_.hierarchy;
    mesh_.stats.base_patches = pm.base_patches.size();
    mesh_.stats.clusters = mesh_.clusters.size();
    mesh_.stats.elements = h.element_count();
    mesh_.stats.leaves = mesh_.leaves.size();
    mesh_.stats.links = link_total;
    mesh_.stats.memory_bytes = h.memory_bytes() + mesh_.element_cell.capacity() * sizeof(Cell) +
                               mesh_.leaves.capacity() * 4 + mesh_.clusters.capacity() * sizeof(ClusterNode) +
                               mesh_.facing.capacity() * sizeof(FacingTable) +
                               mesh_.bvh_order.capacity() * 4 + pm.base_patches.capacity() * sizeof(Cell) +
                               pm.roots.capacity() * sizeof(PatchRoot) + pm.triangle_root.capacity() * 4;
  }

  // --- Cluster weights ---

  // Per base patch: its area-weighted row sum (how much of the scene it
  // exchanges light with, visibility included), mapped to a weight in
  // [0, 1] that is 1 from half a hemisphere up.
  std::vector<float> base_openness(const std::vector<ReceiverTree>& trees) const {
    std::vector<float> out(trees.size(), 1.0f);
    for (std::size_t i = 0; i < trees.size(); ++i) {
      double sum = 0.0;
      for (const LocalLink& l : trees[i].links) sum += l.factor * cell_info(trees[i].nodes[l.node].cell).area;
      out[i] = static_cast<float>(std::clamp(2.0 * sum / base_area_[i], 0.0, 1.0));
    }
    return out;
  }

  void set_pull_weights(const std::vector<float>& openness) {
    RadiosityHierarchy& h = mesh_.hierarchy;
    h.pull_weight = h.area;
    for (std::size_t i = 0; i < h.receivers.size(); ++i) h.pull_weight[h.receivers[i]] *= openness[i];
    // Clusters bottom-up (children have larger ids); cells keep their area.
    for (std::size_t k = h.element_count(); k-- > 0;) {
      if (!h.is_cluster[k]) continue;
      float sum = 0.0f;
      for (std::uint32_t c = h.first_child[k]; c < h.first_child[k] + h.child_count[k]; ++c) sum += h.pull_weight[c];
      h.pull_weight[k] = sum;
    }
  }

  // --- Leaves' share of their ancestors' links ---

  // The point-source factor from a receiver to a cluster at its centre,
  // bounded like a disk's of the same area seen face on, A / (pi d^2 + A),
  // so it never exceeds 1 near the cluster.
  // Within kKernelDistance radii the sum over the cluster's children is
  // taken instead (base patches exactly, point to polygon), so the kernel
  // stays accurate where the point-source approximation is not.
  static constexpr double kKernelDistance = 6.0;
  // With a memo, the values of `index` and of the clusters below it that
  // its sum takes are kept there under `key` (the point's), and read back
  // from it: the same doubles, summed in the same order.
  double cluster_kernel(const glm::dvec3& p, const glm::dvec3& nr, std::uint32_t index, KernelMemo* memo = nullptr,
                        std::uint64_t key = 0) const {
    if (memo && memo->key[index] == key) return memo->value[index];
    const double f = cluster_kernel_at(p, nr, index, memo, key);
    if (memo) {
      memo->key[index] = key;
      memo->value[index] = f;
    }
    return f;
  }
  double cluster_kernel_at(const glm::dvec3& p, const glm::dvec3& nr, std::uint32_t index, KernelMemo* memo,
                           std::uint64_t key) const {
    const ClusterNode& c = mesh_.clusters[index];
    const glm::dvec3 d = 0.5 * (glm::dvec3(c.lo) + glm::dvec3(c.hi)) - p;
    const double dist = glm::length(d);
    if (dist < kKernelDistance * 0.5 * glm::length(glm::dvec3(c.hi - c.lo))) {
      double sum = 0.0;
      for (std::uint32_t ch : c.child) {
        if (!(ch & kBaseFlag)) {
          sum += cluster_kernel(p, nr, ch, memo, key);
          continue;
        }
        // The three-argument point_polygon_form_factor would compute the
        // same Newell normal each time.
        const BasePolygon& b = base_polygon_[ch & ~kBaseFlag];
        sum += point_polygon_form_factor(p, nr, std::span<const glm::dvec3>(b.poly.data(), b.sides), b.normal);
      }
      return sum;
    }
    const double cos_r = dist > 0.0 ? glm::dot(d, nr) / dist : 0.0;
    if (cos_r <= 0.0) return 0.0;
    const double projected = facing_area(c, -d / dist);
    return cos_r * projected / (kPi * dist * dist + projected);
  }

  // The cluster kernel's variation over a receiver: max - min over its
  // corners and centre.
  double cluster_kernel_spread(const CellInfo& r, const glm::dvec3& nr, std::uint32_t c) const {
    double lo = cluster_kernel(r.centre, nr, c), hi = lo;
    for (int k = 0; k < r.sides; ++k) {
      const double f = cluster_kernel(r.poly[k], nr, c);
      lo = std::min(lo, f);
      hi = std::max(hi, f);
    }
    return hi - lo;
  }

  // --- push_scale: how a leaf shares its ancestors' links ---
  //
  // A leaf scales each ancestor link (R, S) by k_L / k_R, its own kernel
  // towards S over R's, both the point-to-polygon factor integrated by an
  // adaptive rule of at most kScaleOrder points a side (lower than the
  // links': their common quadrature error mostly cancels in the ratio), or
  // for cluster sources the cluster kernel at the centres. A link may be
  // taken more cheaply where that cannot move the leaf's row sum by more
  // than kScaleBudget in all, the cheapest first: unscaled, when the kernel
  // varies over R so little that the ratio is within spread / factor of 1
  // (LocalLink::spread); or with k_L read off a quadratic interpolant of
  // the kernel over R (quadratic), through its values at 9 (quads) or 6
  // (triangles) nodes of R that all R's leaves share (interpolated_ratio):
  // the error is taken as kInterpolationSafety times the interpolant's
  // largest miss at R's own quadrature points (for a cluster, at R's
  // centre and a 2 x 2 rule's points), over k_R, times the factor
  // (Pushed::interpolation_error). Only the rest integrate their own k_L:
  // of the Cornell box's 2.9 M (leaf, ancestor link) pairs 2.5 M did
  // before the interpolant (80 % of its point-polygon factors), 0.6 M now.
  static constexpr int kScaleOrder = 4;
  static constexpr double kScaleBudget = 3e-3;
  static constexpr double kInterpolationSafety = 2.0;
  // Links whose spread is below this share of the budget are never
  // interpolated (being left unscaled costs them almost nothing).
  static constexpr double kTinySpread = kScaleBudget / 64.0;

  struct Pushed {
    std::uint32_t receiver;  // the element the link belongs to
    std::uint32_t source;
    float factor;            // with visibility, as linked
    float spread;            // LocalLink::spread
    double kernel = -1.0;    // k_R, once computed
    // The kernel at R's interpolation nodes (interpolation_nodes) and the
    // row-sum error of taking k_L from their interpolant: factor / k_R
    // times kInterpolationSafety times the interpolant's largest miss at
    // R's quadrature points; -1 until computed.
    std::array<double, 9> node{};
    double interpolation_error = -1.0;
    // The least error of the cheap ways (min(spread, interpolation_error)).
    double cheap_error = -1.0;
  };

  double scale_kernel(const CellInfo& r, const glm::dvec3& nr, std::uint32_t source) const {
    const std::uint32_t cluster = source_cluster(source);
    if (cluster != kNoIndex) return cluster_kernel(r.centre, nr, cluster);
    const CellInfo si = cell_info(mesh_.element_cell[source]);
    const std::span<const glm::dvec3> rpoly(r.poly.data(), r.sides), spoly(si.poly.data(), si.sides);
    return polygon_form_factor(rpoly, spoly,
                               adaptive_quadrature_order(rpoly, spoly, kMinQuadratureOrder, kScaleOrder));
  }
  std::uint32_t source_cluster(std::uint32_t source) const {
    return source < element_cluster_.size() ? element_cluster_[source] : kNoIndex;
  }

  double own_ratio(const CellInfo& leaf, const glm::dvec3& nr, Pushed& p) const {
    if (p.kernel < 0.0) p.kernel = scale_kernel(cell_info(mesh_.element_cell[p.receiver]), nr, p.source);
    return p.kernel > 0.0 ? scale_kernel(leaf, nr, p.source) / p.kernel : 1.0;
  }

  // The quadratic interpolant over R through kernel values at its nodes
  // (interpolation_nodes), at R's parameters (u, v) of
  // for_each_quadrature_point's maps: biquadratic over a quad (the bilinear
  // map's 3 x 3 grid of corners, edge midpoints and centre, node i + 3 j at
  // (i / 2, j / 2)), quadratic over a triangle in barycentric coordinates
  // (corners 0-2, then the midpoints of edges 01, 12, 20).
  static double quadratic(const std::array<double, 9>& f, int sides, double u, double v) {
    if (sides == 3) return quadratic_triangle(f, 1.0 - u, u * (1.0 - v), u * v);
    const auto basis = [](double x) {
      return std::array<double, 3>{2.0 * (x - 0.5) * (x - 1.0), -4.0 * x * (x - 1.0), 2.0 * x * (x - 0.5)};
    };
    const std::array<double, 3> bu = basis(u), bv = basis(v);
    double sum = 0.0;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) sum += bu[i] * bv[j] * f[i + 3 * j];
    return sum;
  }
  static double quadratic_triangle(const std::array<double, 9>& f, double l0, double l1, double l2) {
    return l0 * (2.0 * l0 - 1.0) * f[0] + l1 * (2.0 * l1 - 1.0) * f[1] + l2 * (2.0 * l2 - 1.0) * f[2] +
           4.0 * (l0 * l1 * f[3] + l1 * l2 * f[4] + l2 * l0 * f[5]);
  }
  static int interpolation_nodes(const CellInfo& r, std::array<glm::dvec3, 9>& out) {
    const auto& q = r.poly;
    if (r.sides == 3) {
      out = {q[0], q[1], q[2], 0.5 * (q[0] + q[1]), 0.5 * (q[1] + q[2]), 0.5 * (q[2] + q[0])};
      return 6;
    }
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        const double u = 0.5 * i, v = 0.5 * j;
        out[i + 3 * j] = (1.0 - u) * (1.0 - v) * q[0] + u * (1.0 - v) * q[1] + u * v * q[2] + (1.0 - u) * v * q[3];
      }
    return 9;
  }

  // Sets p.kernel (as own_ratio would), p.node and p.interpolation_error.
  void prepare_interpolation(Pushed& p, const glm::dvec3& nr) const {
    const CellInfo r = cell_info(mesh_.element_cell[p.receiver]);
    const std::span<const glm::dvec3> rpoly(r.poly.data(), r.sides);
    std::array<glm::dvec3, 9> nodes;
    const int count = interpolation_nodes(r, nodes);
    double miss = 0.0;
    const std::uint32_t cluster = source_cluster(p.source);
    if (cluster != kNoIndex) {
      if (p.kernel < 0.0) p.kernel = cluster_kernel(r.centre, nr, cluster);
      for (int k = 0; k < count; ++k) p.node[k] = cluster_kernel(nodes[k], nr, cluster);
      // Checked at the centre and a 2 x 2 rule's points.
      miss = std::abs(p.kernel - (r.sides == 3 ? quadratic_triangle(p.node, 1.0 / 3, 1.0 / 3, 1.0 / 3)
                                               : quadratic(p.node, 4, 0.5, 0.5)));
      const GaussLegendreRule rule = gauss_legendre(2);
      int at = 0;
      for_each_quadrature_point(rpoly, 2, [&](const glm::dvec3& x, double) {
        const double u = rule.nodes[at / 2], v = rule.nodes[at % 2];
        miss = std::max(miss, std::abs(cluster_kernel(x, nr, cluster) - quadratic(p.node, r.sides, u, v)));
        ++at;
      });
    } else {
      const CellInfo si = cell_info(mesh_.element_cell[p.source]);
      const std::span<const glm::dvec3> spoly(si.poly.data(), si.sides);
      const glm::dvec3 ns = polygon_normal(spoly);
      for (int k = 0; k < count; ++k) p.node[k] = point_polygon_form_factor(nodes[k], nr, spoly, ns);
      // k_R as polygon_form_factor sums it (the same points and order, so
      // the same bits as scale_kernel's), and the interpolant's misses.
      const int order = adaptive_quadrature_order(rpoly, spoly, kMinQuadratureOrder, kScaleOrder);
      const GaussLegendreRule rule = gauss_legendre(order);
      const glm::dvec3 n = polygon_normal(rpoly);
      double integral = 0.0, area = 0.0;
      int at = 0;
      for_each_quadrature_point(rpoly, order, [&](const glm::dvec3& x, double w) {
        const double f = point_polygon_form_factor(x, n, spoly, ns);
        integral += w * f;
        area += w;
        const double u = rule.nodes[at / order], v = rule.nodes[at % order];
        miss = std::max(miss, std::abs(f - quadratic(p.node, r.sides, u, v)));
        ++at;
      });
      if (p.kernel < 0.0) p.kernel = area > 0.0 ? integral / area : 0.0;
    }
    p.interpolation_error = p.kernel > 0.0 ? kInterpolationSafety * p.factor * miss / p.kernel
                                           : 0.0;  // own_ratio takes such a link unscaled anyway
  }

  // The corners of `leaf` (a cell below p's receiver R) in coordinates
  // along R's first and last edges ((0, 0) at R's corner 0, (1, 0) at its
  // corner 1, (0, 1) at its last): affine in the lattice, so exactly R's
  // parameters of the interpolant. Returns the corner count.
  int leaf_corners(const Cell& leaf, const Pushed& p, std::array<glm::dvec2, 4>& q) const {
    const Cell& rc = mesh_.element_cell[p.receiver];
    const bool tri = !mesh_.patches.roots[rc.root].is_quad();
    std::array<glm::u64vec2, 4> rl, ll;
    const int n = cell_lattice_corners(rc, tri, rl);
    cell_lattice_corners(leaf, tri, ll);
    const glm::dvec2 o(rl[0]), e1 = glm::dvec2(rl[1]) - o, e2 = glm::dvec2(rl[n - 1]) - o;
    const double det = e1.x * e2.y - e1.y * e2.x;
    for (int k = 0; k < n; ++k) {
      const glm::dvec2 d = glm::dvec2(ll[k]) - o;
      q[k] = {(d.x * e2.y - d.y * e2.x) / det, (e1.x * d.y - e1.y * d.x) / det};
    }
    return n;
  }

  // Leaf `leaf`'s k_L / k_R by the interpolant over R (p prepared). For a
  // patch source the interpolant's mean over the leaf over its mean over R.
  // Both means are exact (over a quad from the basis' means, over a
  // triangle from the edge midpoints, exact for quadratics), so the
  // leaves of R, weighted by area, share its link exactly (for cells that
  // are parallelograms or triangles), as the integrated kernels do: the
  // interpolant's centre value over k_R instead moved the furnace tests'
  // means by up to 0.5 %. A cluster's kernels are point values at the
  // centres (the link's factor is R's): the interpolant at the leaf's
  // centre over k_R, as the exact ratio (either mean instead moved the
  // Cornell box's ceiling against Cycles 5.30 -> 5.31 % and the furnace
  // cube's mean at max_patch_size 0.1, rho 0.9, 0.12 -> 0.48 %).
  double interpolated_ratio(const Cell& leaf, const Pushed& p) const {
    if (!(p.kernel > 0.0)) return 1.0;  // as own_ratio
    std::array<glm::dvec2, 4> q;
    const int n = leaf_corners(leaf, p, q);
    const bool quad = n == 4;
    if (source_cluster(p.source) != kNoIndex) {
      glm::dvec2 c(0.0);  // the leaf's centre (its corners' mean, as cell_info's)
      for (int k = 0; k < n; ++k) c += q[k];
      c /= static_cast<double>(n);
      const double f = quad ? quadratic(p.node, 4, c.x, c.y) : quadratic_triangle(p.node, 1.0 - c.x - c.y, c.x, c.y);
      return std::max(0.0, f) / p.kernel;
    }
    double leaf_mean = 0.0, whole_mean = 0.0;
    if (quad) {
      // The means of quadratic's 1-D basis over [a, b], from those of x and x^2.
      const auto basis_mean = [](double a, double b) {
        const double m1 = 0.5 * (a + b), m2 = (a * a + a * b + b * b) / 3.0;
        return std::array<double, 3>{2.0 * m2 - 3.0 * m1 + 1.0, 4.0 * (m1 - m2), 2.0 * m2 - m1};
      };
      const std::array<double, 3> bu = basis_mean(q[0].x, q[2].x), bv = basis_mean(q[0].y, q[2].y);
      const std::array<double, 3> w{1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0};  // basis_mean(0, 1)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
          leaf_mean += bu[i] * bv[j] * p.node[i + 3 * j];
          whole_mean += w[i] * w[j] * p.node[i + 3 * j];
        }
    } else {
      for (int k = 0; k < 3; ++k) {
        const glm::dvec2 mid = 0.5 * (q[k] + q[(k + 1) % 3]);
        leaf_mean += quadratic_triangle(p.node, 1.0 - mid.x - mid.y, mid.x, mid.y) / 3.0;
      }
      whole_mean = (p.node[3] + p.node[4] + p.node[5]) / 3.0;
    }
    return whole_mean > 0.0 ? std::max(0.0, leaf_mean) / whole_mean : 1.0;
  }

  double cheap_error(Pushed& p, const glm::dvec3& nr) const {
    if (p.cheap_error >= 0.0) return p.cheap_error;
    if (p.spread > kTinySpread) prepare_interpolation(p, nr);
    p.cheap_error = p.interpolation_error >= 0.0 ? std::min<double>(p.spread, p.interpolation_error) : p.spread;
    return p.cheap_error;
  }

  float leaf_scale(std::uint32_t e, std::vector<Pushed>& above, std::vector<std::uint32_t>& order) const {
    const Cell& cell = mesh_.element_cell[e];
    const CellInfo info = cell_info(cell);
    const glm::dvec3 nr(mesh_.patches.roots[cell.root].normal);
    order.resize(above.size());
    for (std::uint32_t k = 0; k < order.size(); ++k) {
      order[k] = k;
      cheap_error(above[k], nr);
    }
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return above[a].cheap_error < above[b].cheap_error || (above[a].cheap_error == above[b].cheap_error && a < b);
    });
    double pushed = 0.0, own = 0.0, spent = 0.0;
    for (std::uint32_t k : order) {
      Pushed& p = above[k];
      pushed += p.factor;
      spent += p.cheap_error;
      if (spent > kScaleBudget) own += p.factor * own_ratio(info, nr, p);
      else if (p.interpolation_error >= 0.0 && p.interpolation_error < p.spread)
        own += p.factor * interpolated_ratio(cell, p);
      else own += p.factor;
    }
    return pushed > 0.0 ? static_cast<float>(own / pushed) : 1.0f;
  }

  // LocalLink::spread of link k of element e, computed for cluster links.
  float link_spread(std::uint32_t e, std::uint32_t k) const {
    if (link_spread_[k] != kSpreadUnknown) return link_spread_[k];
    const RadiosityHierarchy& h = mesh_.hierarchy;
    const Cell& cell = mesh_.element_cell[e];
    const CellInfo info = cell_info(cell);
    const glm::dvec3 nr(mesh_.patches.roots[cell.root].normal);
    const std::uint32_t c = element_cluster_[h.link_source[k]];
    const double f = cluster_kernel(info.centre, nr, c);  // the link's factor before visibility
    return static_cast<float>(f > 0.0 ? h.link_factor[k] * cluster_kernel_spread(info, nr, c) / f : h.link_factor[k]);
  }

  // Sets push_scale for the leaves below element e, `above` holding the
  // links of e's ancestors.
  void scale_subtree(std::uint32_t e, std::vector<Pushed>& above, std::vector<std::uint32_t>& order) {
    RadiosityHierarchy& h = mesh_.hierarchy;
    if (h.child_count[e] == 0) {
      h.push_scale[e] = leaf_scale(e, above, order);
      return;
    }
    const std::size_t mark = above.size();
    for (std::uint32_t k = h.link_begin[e]; k < h.link_begin[e + 1]; ++k)
      above.push_back({e, h.link_source[k], h.link_factor[k], link_spread(e, k)});
    for (std::uint32_t c = h.first_child[e]; c < h.first_child[e] + h.child_count[e]; ++c)
      scale_subtree(c, above, order);
    above.resize(mark);
  }

  void scale_pushes(Progress& progress) {
    RadiosityHierarchy& h = mesh_.hierarchy;
    h.push_scale.assign(h.element_count(), 1.0f);
    parallel_for(h.receivers.size(), scene_.render.threads, progress, [&](std::size_t i) {
      std::vector<Pushed> above;
      std::vector<std::uint32_t> order;
      scale_subtree(h.receivers[i], above, order);
    });
  }

  const Scene& scene_;
  const SceneGeometry& geometry_;
  const RayScene& rays_;
  const MeshSettings settings_;
  RadiosityMesh& mesh_;
  Illumination illumination_;
  EmitterLight emitters_;
  std::vector<double> base_area_;
  std::vector<glm::dvec3> base_centre_;
  // Per base patch: its polygon and Newell normal (polygon_normal), for the
  // cluster kernel's exact sums.
  struct BasePolygon {
    std::array<glm::dvec3, 4> poly;
    int sides;
    glm::dvec3 normal;
  };
  std::vector<BasePolygon> base_polygon_;
  std::mutex memo_mutex_;
  std::vector<std::unique_ptr<KernelMemo>> memos_;  // not lent now
  std::vector<float> base_estimate_;
  std::vector<float> root_estimate_;
  std::vector<std::uint32_t> bvh_position_;  // inverse of bvh_order
  std::vector<std::uint32_t> base_unit_;     // per base patch: its small object, or kNoIndex (set_units)
  // Per position in bvh_order: its base patch's normal and area, in the
  // order facing_area reads them (the kernel's hottest loop).
  struct FacingPatch {
    glm::dvec3 normal;
    double area;
  };
  std::vector<FacingPatch> bvh_facing_;
  std::vector<std::uint32_t> element_cluster_;  // per element id: its cluster, kNoIndex for cells
  std::vector<float> link_spread_;              // per link of the hierarchy: LocalLink::spread
  Progress* progress_ = nullptr;
  double min_area_ = 0.0, ambient_ = 0.0, reference_ = 1.0, threshold_ = 0.0, lamp_threshold_ = 0.0;
  double variation_threshold_ = 0.0;
};

}  // namespace

RadiosityMesh build_radiosity_mesh(const Scene& scene, const SceneGeometry& geometry, const RayScene& rays,
                                   Progress& progress) {
  RadiosityMesh mesh;
  ProgressStages stages(progress);
  stages.enter(0.0, 0.02);
  mesh.patches = build_patch_mesh(geometry, scene.render.radiosity.max_patch_size, progress);
  stages.enter(0.02, 1.0);
  Builder(scene, geometry, rays, mesh).run(progress);
  return mesh;
}

}  // namespace illum
