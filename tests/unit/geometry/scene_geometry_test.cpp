// SceneGeometry's generation: the key of every renderer cache built from it.
#include <gtest/gtest.h>

#include "core/geometry/scene_geometry.h"
#include "core/scene/default_scene.h"

namespace illum {
namespace {

TEST(SceneGeometry, EveryBuildAndTransformEditHasANewGeneration) {
  Scene scene = make_default_scene();
  SceneGeometry g = build_scene_geometry(scene, NormalWeighting::equal);
  const std::uint64_t first = g.generation;
  EXPECT_NE(first, 0u);
  // Rebuilt into the same object (same address, same sizes): a new key all the same.
  g = build_scene_geometry(scene, NormalWeighting::equal);
  EXPECT_GT(g.generation, first);
  const std::uint64_t second = g.generation;
  scene.objects[0].world_from_object[3][1] += 0.25f;
  update_object_transform(g, scene, 0);
  EXPECT_GT(g.generation, second);
}

}  // namespace
}  // namespace illum
