// Radiosity's cluster hierarchy over instanced scenes (issue 15: "radiosity
// clusters an instance as a whole unless it is close to a receiver"). The
// scene: the Cornell box's room (tests/scenes/cornell_box.json without its
// blocks) with a 4 x 4 grid of instances of one small sphere on the floor.
// What is held is structural (each instance's patches facing one way lie
// under a cluster of their own, and receivers link to those whole) and a
// regression net on the link counts (measured: 347,094 links before issue
// 15's clustering, 319,277 after); there is no independent reference for
// this scene's brightness, the accuracy is the Cycles tests' to hold
// (radiosity_cycles_test.cpp, whose scenes keep their hierarchy bit for bit).
#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include <gtest/gtest.h>

#include "core/geometry/scene_geometry.h"
#include "core/radiosity/radiosity_mesh.h"
#include "core/raytrace/ray_scene_registry.h"
#include "core/scene/primitives.h"
#include "core/scene/scene_io.h"

namespace illum {
namespace {

constexpr int kGrid = 4;  // instances per side

Scene instanced_room() {
  Scene s = read_scene_file(std::string(ILLUM_SOURCE_DIR) + "/tests/scenes/cornell_box.json");
  std::erase_if(s.objects, [](const Object& o) { return o.name == "short_block" || o.name == "tall_block"; });
  const std::uint32_t white = s.objects[0].materials.at(0);  // the floor's
  s.meshes.push_back({"ball", make_uv_sphere(12, 6, 30.0f)});
  for (int i = 0; i < kGrid * kGrid; ++i) {
    Object o;
    o.name = "ball." + std::to_string(i);
    o.materials = {white};
    o.instance_of = 0;
    const float x = 100.0f + 120.0f * static_cast<float>(i % kGrid), z = 100.0f + 120.0f * static_cast<float>(i / kGrid);
    o.world_from_object = glm::translate(glm::mat4(1.0f), {x, 30.0f, z});
    s.objects.push_back(o);
  }
  validate_scene(s);
  return s;
}

struct Built {
  Scene scene;
  SceneGeometry geometry;
  RadiosityMesh mesh;
};

Built build(const Scene& scene) {
  Built b{scene, build_scene_geometry(scene, NormalWeighting::equal), {}};
  const SceneGeometry& flat = b.geometry.flattened();  // what the Session hands radiosity
  Progress progress;
  const auto rays = shared_ray_scene(flat, &progress);
  b.mesh = build_radiosity_mesh(b.scene, flat, *rays, progress);
  return b;
}

// Per base patch: its object.
std::vector<std::uint32_t> base_objects(const Built& b) {
  const SceneGeometry& flat = b.geometry.flattened();
  std::vector<std::uint32_t> out;
  for (const Cell& c : b.mesh.patches.base_patches)
    out.push_back(flat.triangle_object[b.mesh.patches.roots[c.root].triangles[0]]);
  return out;
}

TEST(RadiosityInstances, EachInstanceFacingOneWayIsOneClusterSubtree) {
  const Built b = build(instanced_room());
  const std::vector<std::uint32_t> object = base_objects(b);
  // The base patches of each (object, normal group): a cluster's range in
  // bvh_order must hold exactly them (or the set is one base patch).
  std::map<std::pair<std::uint32_t, int>, std::set<std::uint32_t>> parts;
  for (std::uint32_t i = 0; i < object.size(); ++i)
    parts[{object[i], facing_cone(b.mesh.patches.roots[b.mesh.patches.base_patches[i].root].normal) / 4}].insert(i);
  std::set<std::set<std::uint32_t>> cluster_sets;
  for (const ClusterNode& c : b.mesh.clusters)
    cluster_sets.insert(std::set<std::uint32_t>(b.mesh.bvh_order.begin() + c.first,
                                                b.mesh.bvh_order.begin() + c.first + c.count));
  int instance_parts = 0;
  for (const auto& [key, patches] : parts) {
    if (!b.scene.objects[key.first].instance_of) continue;
    ++instance_parts;
    EXPECT_TRUE(patches.size() == 1 || cluster_sets.count(patches))
        << b.scene.objects[key.first].name << " group " << key.second << ": " << patches.size() << " patches";
  }
  EXPECT_EQ(instance_parts, kGrid * kGrid * 6) << "a sphere faces all six ways";
}

TEST(RadiosityInstances, FarReceiversLinkToAnInstanceWhole) {
  const Built b = build(instanced_room());
  const std::vector<std::uint32_t> object = base_objects(b);
  const RadiosityHierarchy& h = b.mesh.hierarchy;
  // Per element: the object all of whose base patches it covers, if one.
  // Clusters are numbered with their element ids in link_source; a
  // cluster's range in bvh_order gives its patches.
  std::vector<std::uint32_t> cluster_object(b.mesh.clusters.size(), kNoIndex);
  for (std::size_t c = 0; c < b.mesh.clusters.size(); ++c) {
    const ClusterNode& n = b.mesh.clusters[c];
    const std::uint32_t o = object[b.mesh.bvh_order[n.first]];
    bool one = true;
    for (std::uint32_t k = n.first; k < n.first + n.count; ++k) one &= object[b.mesh.bvh_order[k]] == o;
    if (one) cluster_object[c] = o;
  }
  // Element id -> cluster index: clusters are the elements with is_cluster,
  // numbered breadth first like the clusters' own tree (cluster 0 first).
  std::vector<std::uint32_t> element_cluster(h.element_count(), kNoIndex);
  std::vector<std::uint32_t> queue{0};
  if (!b.mesh.clusters.empty()) element_cluster[0] = 0;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::uint32_t e = queue[q];
    const ClusterNode& n = b.mesh.clusters[element_cluster[e]];
    for (std::uint32_t k = 0; k < h.child_count[e]; ++k) {
      const std::uint32_t child = h.first_child[e] + k;
      if (!h.is_cluster[child]) continue;
      element_cluster[child] = n.child[k];
      queue.push_back(child);
    }
  }
  std::size_t whole = 0, cluster_links = 0;
  for (std::size_t e = 0; e < h.element_count(); ++e)
    for (std::uint32_t k = h.link_begin[e]; k < h.link_begin[e + 1]; ++k) {
      const std::uint32_t src = h.link_source[k];
      if (!h.is_cluster[src]) continue;
      ++cluster_links;
      const std::uint32_t c = element_cluster[src];
      ASSERT_NE(c, kNoIndex);
      if (cluster_object[c] != kNoIndex && b.scene.objects[cluster_object[c]].instance_of) ++whole;
    }
  std::printf("links %zu (%zu to clusters, %zu of them to a part of one instance), clusters %zu, leaves %zu, rays %llu\n",
              b.mesh.stats.links, cluster_links, whole, b.mesh.stats.clusters, b.mesh.stats.leaves,
              static_cast<unsigned long long>(b.mesh.stats.rays));
  // Regression nets at what is measured: 24,025 links to clusters of one
  // instance among 319,277 links; 20,633 among 347,094 when the median
  // splits cut instances apart and mixed them with their neighbours (before
  // issue 15's clustering).
  EXPECT_GT(whole, 23000u);
  EXPECT_LT(b.mesh.stats.links, 330000u);
}

}  // namespace
}  // namespace illum
