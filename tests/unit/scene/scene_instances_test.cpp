// Instancing in the scene file (extension, tests/scenes/README.md
// "Instances"): shared meshes under `meshes`, objects naming one with
// `instance_of`. The writer writes them, the reader reads them back exactly,
// every bad reference is an error naming its JSON path, and the summary
// counts the triangles in the picture.
#include <gtest/gtest.h>

#include "core/scene/scene_io.h"
#include "tests/support/instanced_scene.h"
#include "tests/unit/scene/scene_test_util.h"

namespace illum {
namespace {

using scene_test::expect_error;
using scene_test::expect_same_scene;
using scene_test::json;
using scene_test::minimal_scene;
using scene_test::TempDir;
using scene_test::text_of;

// The minimal scene with its triangle as a shared mesh and two instances.
json instanced_json() {
  json j = minimal_scene();
  j["meshes"] = json::array({{{"name", "tri"}, {"positions", {0, 0, 0, 1, 0, 0, 0, 1, 0}}, {"triangles", {0, 1, 2}}}});
  j["objects"] = json::array({{{"name", "a"}, {"material", "red"}, {"instance_of", "tri"}},
                              {{"name", "b"}, {"material", "red"}, {"instance_of", "tri"},
                               {"transform", {{1, 0, 0, 2}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}}});
  return j;
}

std::string error_of(const json& j) {
  const Error e = expect_error([&] { parse_scene(text_of(j), "."); });
  return e.what();
}

TEST(SceneInstances, ReaderResolvesSharedMeshesByName) {
  const Scene s = parse_scene(text_of(instanced_json()), ".");
  ASSERT_EQ(s.meshes.size(), 1u);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[1].instance_of, std::optional<std::uint32_t>(0));
  EXPECT_TRUE(s.objects[1].mesh.positions.empty());
  EXPECT_EQ(object_mesh(s, s.objects[1]).triangles.size(), 1u);
  EXPECT_EQ(s.objects[1].world_from_object[3][0], 2.0f);
}

TEST(SceneInstances, InlineAndBinaryRoundTripsAreExact) {
  const Scene s = test_support::instanced_scene();
  expect_same_scene(s, parse_scene(scene_to_json(s), "."));
  TempDir dir;
  write_scene_file(s, dir / "inst.json", {.binary_buffers = true});
  expect_same_scene(s, read_scene_file(dir / "inst.json"));
}

TEST(SceneInstances, SharedMeshIsWrittenOnce) {
  const Scene s = test_support::instanced_scene();
  const json j = json::parse(scene_to_json(s));
  ASSERT_EQ(j["meshes"].size(), 2u);
  EXPECT_EQ(j["objects"][1]["instance_of"], "torus");
  EXPECT_FALSE(j["objects"][1].contains("mesh"));
  // A scene without instances has no `meshes` key: format 1 as before.
  EXPECT_FALSE(json::parse(scene_to_json(test_support::flattened_copy(s))).contains("meshes"));
}

TEST(SceneInstances, AnUnknownMeshNameIsAnErrorAtItsPath) {
  json j = instanced_json();
  j["objects"][1]["instance_of"] = "x";
  EXPECT_EQ(error_of(j).rfind("objects[1].instance_of: no mesh named \"x\"", 0), 0u) << error_of(j);
}

TEST(SceneInstances, MeshAndInstanceOfTogetherIsAnError) {
  json j = instanced_json();
  j["objects"][0]["mesh"] = minimal_scene()["objects"][0]["mesh"];
  EXPECT_EQ(error_of(j).rfind("objects[0]: give mesh or instance_of, not both", 0), 0u) << error_of(j);
}

TEST(SceneInstances, BadSharedMeshesAreErrorsAtTheirPaths) {
  json j = instanced_json();
  j["meshes"][0]["triangles"] = {0, 1, 5};
  EXPECT_EQ(error_of(j).rfind("meshes[0].triangles[2]: vertex index 5 is out of range", 0), 0u) << error_of(j);
  j = instanced_json();
  j["meshes"].push_back(j["meshes"][0]);
  EXPECT_EQ(error_of(j).rfind("meshes[1].name: \"tri\" is also the name of an earlier mesh", 0), 0u) << error_of(j);
  j = instanced_json();
  j["meshes"][0]["colour"] = 1;
  EXPECT_EQ(error_of(j).rfind("meshes[0].colour", 0), 0u) << error_of(j);
  j = instanced_json();
  j["meshes"][0].erase("name");
  EXPECT_EQ(error_of(j).rfind("meshes[0].name: required", 0), 0u) << error_of(j);
  j = instanced_json();
  j["meshes"] = 3;
  EXPECT_EQ(error_of(j).rfind("meshes: expected an array", 0), 0u) << error_of(j);
}

TEST(SceneInstances, AnInstanceNeedsAMaterialForEverySlotOfItsMesh) {
  json j = instanced_json();
  j["meshes"][0]["material_indices"] = {1};
  EXPECT_EQ(error_of(j).rfind("objects[0].material: mesh \"tri\" uses material slot 1, but the object lists 1", 0),
            0u)
      << error_of(j);
  j["materials"].push_back({{"name", "green"}});
  for (json& o : j["objects"]) {
    o.erase("material");
    o["materials"] = {"green", "red"};
  }
  EXPECT_EQ(parse_scene(text_of(j), ".").scene().objects[1].materials, (std::vector<std::uint32_t>{1, 0}));
}

TEST(SceneInstances, ValidateSceneChecksCodeBuiltInstances) {
  Scene s = test_support::instanced_scene();
  s.objects[2].instance_of = 7;
  Error e = expect_error([&] { validate_scene(s); });
  EXPECT_EQ(std::string(e.what()).rfind("objects[2].instance_of: mesh index 7 is out of range", 0), 0u) << e.what();
  s = test_support::instanced_scene();
  s.objects[2].mesh = s.meshes[0].mesh;
  e = expect_error([&] { validate_scene(s); });
  EXPECT_EQ(std::string(e.what()).rfind("objects[2].mesh: is given with instance_of", 0), 0u) << e.what();
}

TEST(SceneInstances, SummaryCountsTheTrianglesInThePicture) {
  const Scene s = test_support::instanced_scene();
  const SceneSummary sum = summarize_scene(s);
  const std::size_t torus = s.meshes[0].mesh.triangles.size(), ball = s.meshes[1].mesh.triangles.size();
  const std::size_t ground = s.objects[0].mesh.triangles.size();
  EXPECT_EQ(sum.instances, 7u);
  EXPECT_EQ(sum.shared_meshes, 2u);
  EXPECT_EQ(sum.triangles, ground + 5 * torus + 2 * ball);
  EXPECT_EQ(sum.stored_triangles, ground + torus + ball);
  const SceneSummary flat = summarize_scene(test_support::flattened_copy(s));
  EXPECT_EQ(flat.triangles, sum.triangles);
  EXPECT_EQ(flat.bounds_min, sum.bounds_min);
  EXPECT_EQ(flat.bounds_max, sum.bounds_max);
  const std::string text = format_summary(sum);
  EXPECT_NE(text.find("instances: 7 of 2 shared meshes"), std::string::npos) << text;
}

}  // namespace
}  // namespace illum
