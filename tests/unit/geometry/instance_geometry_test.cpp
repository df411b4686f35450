// SceneGeometry keeps instances as shared meshes plus transforms, and its
// flattened() copy is, array for array and bit for bit, what the same scene
// with each instance written as its own copy of the mesh builds. The world
// triangle of an instance equals the flattened one exactly.
#include <cstring>

#include <gtest/gtest.h>

#include "core/geometry/scene_geometry.h"
#include "tests/support/instanced_scene.h"
#include "tests/unit/scene/scene_test_util.h"

namespace illum {
namespace {

using scene_test::same_bits;

void expect_same_arrays(const SceneGeometry& a, const SceneGeometry& b) {
  EXPECT_TRUE(same_bits(a.positions, b.positions));
  EXPECT_TRUE(same_bits(a.normals, b.normals));
  EXPECT_TRUE(same_bits(a.triangles, b.triangles));
  EXPECT_TRUE(same_bits(a.face_normals, b.face_normals));
  EXPECT_EQ(a.triangle_material, b.triangle_material);
  EXPECT_EQ(a.triangle_object, b.triangle_object);
  EXPECT_EQ(a.triangle_source, b.triangle_source);
  EXPECT_TRUE(same_bits(a.corner_uvs, b.corner_uvs));
  EXPECT_EQ(a.object_first_vertex, b.object_first_vertex);
  EXPECT_EQ(a.degenerate_triangles, b.degenerate_triangles);
  EXPECT_EQ(0, std::memcmp(&a.bounds_min, &b.bounds_min, sizeof a.bounds_min));
  EXPECT_EQ(0, std::memcmp(&a.bounds_max, &b.bounds_max, sizeof a.bounds_max));
}

TEST(InstanceGeometry, FlattenedEqualsTheSceneWithCopiedMeshes) {
  for (NormalWeighting w : {NormalWeighting::equal, NormalWeighting::angle}) {
    const Scene s = test_support::instanced_scene();
    const SceneGeometry g = build_scene_geometry(s, w);
    EXPECT_EQ(g.instances.size(), 7u);
    EXPECT_EQ(g.meshes.size(), 2u);
    // Only the ground is in the flat arrays.
    EXPECT_EQ(g.triangles.size(), s.objects[0].mesh.triangles.size());
    const SceneGeometry copies = build_scene_geometry(test_support::flattened_copy(s), w);
    EXPECT_FALSE(copies.has_instances());
    expect_same_arrays(g.flattened(), copies);
    EXPECT_EQ(&g.flattened(), &g.flattened());  // kept
    EXPECT_EQ(g.flattened().generation, g.generation);
  }
}

TEST(InstanceGeometry, WorldTrianglesOfInstancesEqualTheFlattenedOnes) {
  const Scene s = test_support::instanced_scene();
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  const SceneGeometry& f = g.flattened();
  std::size_t flat = g.triangles.size();  // the instances follow the ground
  for (std::uint32_t i = 0; i < g.instances.size(); ++i) {
    const MeshGeometry& m = g.meshes[g.instances[i].mesh];
    for (std::uint32_t t = 0; t < m.triangles.size(); ++t, ++flat) {
      const WorldTriangle a = g.world_triangle(i, t);
      const WorldTriangle b = f.world_triangle(SceneGeometry::kNoInstance, static_cast<std::uint32_t>(flat));
      ASSERT_EQ(0, std::memcmp(a.positions.data(), b.positions.data(), sizeof a.positions));
      ASSERT_EQ(0, std::memcmp(a.normals.data(), b.normals.data(), sizeof a.normals));
      ASSERT_EQ(0, std::memcmp(&a.face_normal, &b.face_normal, sizeof a.face_normal));
      ASSERT_EQ(a.material, b.material);
      ASSERT_EQ(a.object, b.object);
      ASSERT_EQ(g.triangle_material_of(i, t), b.material);
    }
  }
  EXPECT_EQ(flat, f.triangles.size());
}

TEST(InstanceGeometry, MovingAnInstanceMovesOnlyIt) {
  Scene s = test_support::instanced_scene();
  SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  (void)g.flattened();
  s.objects[2].world_from_object[3][2] += 1.0f;
  update_object_transform(g, s, 2);
  expect_same_arrays(g.flattened(), build_scene_geometry(test_support::flattened_copy(s), NormalWeighting::equal));
}

}  // namespace
}  // namespace illum
