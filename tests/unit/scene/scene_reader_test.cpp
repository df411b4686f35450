// Reading valid scene files: every default of the format, the camera's two
// forms, references by name, inline arrays and binary buffers.
#include <cmath>

#include <gtest/gtest.h>

#include "core/scene/look_at.h"
#include "core/scene/scene_io.h"
#include "core/util/memory_limit.h"
#include "tests/unit/scene/scene_test_util.h"

namespace illum {
namespace {

using scene_test::json;
using scene_test::minimal_scene;
using scene_test::TempDir;
using scene_test::text_of;

Scene parse(const json& j, const std::filesystem::path& base = ".") { return parse_scene(text_of(j), base); }

void expect_vec3(const glm::vec3& v, float x, float y, float z) {
  EXPECT_FLOAT_EQ(v.x, x);
  EXPECT_FLOAT_EQ(v.y, y);
  EXPECT_FLOAT_EQ(v.z, z);
}

TEST(SceneReader, MinimalSceneGetsEveryDefault) {
  const Scene s = parse(minimal_scene());
  EXPECT_EQ(s.version, 1);
  // camera
  EXPECT_EQ(s.camera.projection, Camera::Projection::perspective);
  EXPECT_EQ(s.camera.fov_y, 40.0f);
  EXPECT_EQ(s.camera.ortho_height, 2.0f);
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_EQ(s.camera.height, 480);
  EXPECT_EQ(s.camera.near, 0.01f);
  EXPECT_EQ(s.camera.far, 1e4f);
  // top level
  expect_vec3(s.ambient, 0, 0, 0);
  expect_vec3(s.background, 0, 0, 0);
  EXPECT_TRUE(s.lights.empty());
  // material: everything but kd is a default
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_EQ(m.name, "red");
  expect_vec3(m.kd, 1, 0, 0);
  expect_vec3(m.ks, 0, 0, 0);
  EXPECT_EQ(m.n, 1.0f);
  EXPECT_FALSE(m.ka.has_value());
  expect_vec3(m.ambient_reflectivity(), 1, 0, 0);  // ka = kd
  expect_vec3(m.emission, 0, 0, 0);
  EXPECT_EQ(m.reflect, Rgb(0.0f));
  EXPECT_EQ(m.transmit, 0.0f);
  EXPECT_EQ(m.ior, 1.0f);
  expect_vec3(m.tint, 1, 1, 1);
  EXPECT_FALSE(m.fresnel);
  // object
  ASSERT_EQ(s.objects.size(), 1u);
  const Object& o = s.objects[0];
  EXPECT_EQ(o.name, "tri");
  EXPECT_EQ(o.materials, std::vector<std::uint32_t>{0});
  EXPECT_EQ(o.world_from_object, glm::mat4(1.0f));
  ASSERT_EQ(o.mesh.positions.size(), 3u);
  expect_vec3(o.mesh.positions[1], 1, 0, 0);
  ASSERT_EQ(o.mesh.triangles.size(), 1u);
  EXPECT_EQ(o.mesh.triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_TRUE(o.mesh.normals.empty());
  EXPECT_TRUE(o.mesh.material_indices.empty());
  // render
  EXPECT_EQ(s.render.method, Method::raster);
  EXPECT_EQ(s.render.model, Model::phong);
  EXPECT_EQ(s.render.shading, Shading::gouraud);
  EXPECT_FALSE(s.render.local_viewer);
  EXPECT_FALSE(s.render.two_sided);
  EXPECT_EQ(s.render.samples, 1);
  EXPECT_EQ(s.render.max_depth, 5);
  EXPECT_EQ(s.render.threads, 0);
  EXPECT_EQ(s.render.normal_weighting, NormalWeighting::equal);
  EXPECT_EQ(s.render.radiosity.max_patch_size, 0.0f);
  EXPECT_EQ(s.render.radiosity.tolerance, 1e-3f);
  EXPECT_EQ(s.render.radiosity.max_iterations, 1000);
  // The radiosity mesh's knobs (issue 16) default to what the renderer used
  // before they were settable.
  EXPECT_EQ(s.render.radiosity.link_error, 0.02f);
  EXPECT_EQ(s.render.radiosity.max_levels, 4);
  EXPECT_EQ(s.render.radiosity.cluster_distance, 3.0f);
  EXPECT_EQ(s.render.radiosity.visibility_rays, 4);
}

TEST(SceneReader, LightDefaultsPerType) {
  json j = minimal_scene();
  j["lights"] = json::parse(R"([
    {"type": "point", "position": [1, 2, 3]},
    {"type": "directional", "direction": [0, 0, -1]},
    {"type": "spot", "position": [0, 0, 4], "direction": [0, 0, -1], "cutoff": 30}
  ])");
  const Scene s = parse(j);
  ASSERT_EQ(s.lights.size(), 3u);
  for (const Light& l : s.lights) {
    expect_vec3(l.color, 1, 1, 1);
    expect_vec3(l.ambient, 0, 0, 0);
    EXPECT_FALSE(l.diffuse.has_value());
    EXPECT_FALSE(l.specular.has_value());
    expect_vec3(l.diffuse_color(), 1, 1, 1);  // = color
    expect_vec3(l.attenuation, 1, 0, 0);
    EXPECT_EQ(l.falloff, Falloff::none);
    EXPECT_FALSE(l.eye_space);
  }
  expect_vec3(std::get<PointLight>(s.lights[0].kind).position, 1, 2, 3);
  expect_vec3(std::get<DirectionalLight>(s.lights[1].kind).direction, 0, 0, -1);
  const SpotLight& spot = std::get<SpotLight>(s.lights[2].kind);
  EXPECT_EQ(spot.cutoff, 30.0f);
  EXPECT_EQ(spot.exponent, 0.0f);
}

TEST(SceneReader, EveryFieldIsRead) {
  json j = minimal_scene();
  j["ambient"] = {0.1, 0.2, 0.3};
  j["background"] = {0.25, 0.5, 0.75};
  j["camera"]["type"] = "orthographic";
  j["camera"]["fov_y"] = 55;
  j["camera"]["ortho_height"] = 3.5;
  j["camera"]["resolution"] = {320, 200};
  j["camera"]["near"] = 0.5;
  j["camera"]["far"] = 50;
  j["materials"][0] = json::parse(R"({"name": "glass", "kd": [0.1, 0.2, 0.3], "ks": [0.4, 0.5, 0.6], "n": 80,
      "ka": [0.05, 0.06, 0.07], "emission": [17, 12, 4], "reflect": 0.1, "transmit": 0.9, "ior": 1.5,
      "tint": [0.9, 1, 0.8], "fresnel": true})");
  j["objects"][0]["material"] = "glass";
  j["lights"] = json::parse(R"([{"type": "point", "position": [1, 2, 3], "color": [0.5, 0.6, 0.7],
      "ambient": [0.1, 0.1, 0.1], "diffuse": [0.2, 0.3, 0.4], "specular": [0.9, 0.8, 0.7],
      "attenuation": [1, 0.5, 0.25], "falloff": "linear", "eye_space": true}])");
  j["render"] = json::parse(R"({"method": "raytrace", "model": "opengl", "shading": "phong", "local_viewer": true,
      "two_sided": true, "samples": 4, "max_depth": 7, "threads": 2, "normal_weighting": "angle",
      "radiosity": {"max_patch_size": 0.25, "tolerance": 0.01, "max_iterations": 50, "link_error": 0.005,
                    "max_levels": 6, "cluster_distance": 8, "visibility_rays": 16}})");
  const Scene s = parse(j);
  expect_vec3(s.ambient, 0.1f, 0.2f, 0.3f);
  expect_vec3(s.background, 0.25f, 0.5f, 0.75f);
  EXPECT_EQ(s.camera.projection, Camera::Projection::orthographic);
  EXPECT_EQ(s.camera.fov_y, 55.0f);
  EXPECT_EQ(s.camera.ortho_height, 3.5f);
  EXPECT_EQ(s.camera.width, 320);
  EXPECT_EQ(s.camera.height, 200);
  EXPECT_EQ(s.camera.near, 0.5f);
  EXPECT_EQ(s.camera.far, 50.0f);
  const Material& m = s.materials[0];
  expect_vec3(m.ks, 0.4f, 0.5f, 0.6f);
  EXPECT_EQ(m.n, 80.0f);
  ASSERT_TRUE(m.ka.has_value());
  expect_vec3(*m.ka, 0.05f, 0.06f, 0.07f);
  expect_vec3(m.emission, 17, 12, 4);  // emission is not limited to 1
  EXPECT_EQ(m.reflect, Rgb(0.1f));
  EXPECT_EQ(m.transmit, 0.9f);
  EXPECT_EQ(m.ior, 1.5f);
  expect_vec3(m.tint, 0.9f, 1, 0.8f);
  EXPECT_TRUE(m.fresnel);
  const Light& l = s.lights[0];
  expect_vec3(l.color, 0.5f, 0.6f, 0.7f);
  expect_vec3(l.ambient, 0.1f, 0.1f, 0.1f);
  expect_vec3(l.diffuse_color(), 0.2f, 0.3f, 0.4f);
  expect_vec3(l.specular_color(), 0.9f, 0.8f, 0.7f);
  expect_vec3(l.attenuation, 1, 0.5f, 0.25f);
  EXPECT_EQ(l.falloff, Falloff::linear);
  EXPECT_TRUE(l.eye_space);
  EXPECT_EQ(s.render.method, Method::raytrace);
  EXPECT_EQ(s.render.model, Model::opengl);
  EXPECT_EQ(s.render.shading, Shading::phong);
  EXPECT_TRUE(s.render.local_viewer);
  EXPECT_TRUE(s.render.two_sided);
  EXPECT_EQ(s.render.samples, 4);
  EXPECT_EQ(s.render.max_depth, 7);
  EXPECT_EQ(s.render.threads, 2);
  EXPECT_EQ(s.render.normal_weighting, NormalWeighting::angle);
  EXPECT_EQ(s.render.radiosity.max_patch_size, 0.25f);
  EXPECT_EQ(s.render.radiosity.tolerance, 0.01f);
  EXPECT_EQ(s.render.radiosity.max_iterations, 50);
  EXPECT_EQ(s.render.radiosity.link_error, 0.005f);
  EXPECT_EQ(s.render.radiosity.max_levels, 6);
  EXPECT_EQ(s.render.radiosity.cluster_distance, 8.0f);
  EXPECT_EQ(s.render.radiosity.visibility_rays, 16);
}

// reflect: a number is grey, an RGB triple a coloured reflection (issue 14);
// the writer gives back what it read.
TEST(SceneReader, ReflectIsANumberOrAnRgbTriple) {
  json j = minimal_scene();
  j["materials"][0]["reflect"] = json::array({1.0, 0.766, 0.336});
  const Scene gold = parse(j);
  expect_vec3(gold.materials[0].reflect, 1.0f, 0.766f, 0.336f);
  const json written = json::parse(scene_to_json(gold));
  EXPECT_TRUE(written["materials"][0]["reflect"].is_array());
  EXPECT_EQ(parse(written).materials[0].reflect, gold.materials[0].reflect);
  j["materials"][0]["reflect"] = 0.5;
  const Scene grey = parse(j);
  EXPECT_EQ(grey.materials[0].reflect, Rgb(0.5f));
  EXPECT_EQ(json::parse(scene_to_json(grey))["materials"][0]["reflect"], 0.5);
  j["materials"][0]["reflect"] = json::array({1.0, 1.5, 0.0});
  try {
    parse(j);
    FAIL() << "expected a range error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("materials[0].reflect"), std::string::npos) << e.what();
  }
}

TEST(SceneReader, LookAtCameraLooksDownMinusZWithUpAsY) {
  // Blender-style Z-up: eye on +X looking at the origin. Worked by hand: the
  // camera's +Z (backward) is +X, its +Y is world +Z, its +X is z cross x = +Y.
  json j = minimal_scene();
  j["camera"] = json::parse(R"({"position": [3, 0, 0], "look_at": [0, 0, 0], "up": [0, 0, 1]})");
  const glm::mat4 m = parse(j).camera.world_from_camera;
  expect_vec3(glm::vec3(m[0]), 0, 1, 0);
  expect_vec3(glm::vec3(m[1]), 0, 0, 1);
  expect_vec3(glm::vec3(m[2]), 1, 0, 0);
  expect_vec3(glm::vec3(m[3]), 3, 0, 0);
  EXPECT_EQ(m[3][3], 1.0f);
}

TEST(SceneReader, LookAtUpNeedNotBePerpendicular) {
  json j = minimal_scene();
  j["camera"] = json::parse(R"({"position": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 3, 1]})");
  const glm::mat4 m = parse(j).camera.world_from_camera;
  expect_vec3(glm::vec3(m[1]), 0, 1, 0);  // (0,3,1) without its part along the view axis
  expect_vec3(glm::vec3(m[2]), 0, 0, 1);
}

TEST(SceneReader, CameraMatrixRowsActOnColumnVectors) {
  // Translation is the last column of the written rows: m[3] in glm.
  json j = minimal_scene();
  j["camera"] = json::parse(R"({"matrix": [[1, 0, 0, 4], [0, 1, 0, 5], [0, 0, 1, 6], [0, 0, 0, 1]]})");
  const glm::mat4 m = parse(j).camera.world_from_camera;
  expect_vec3(glm::vec3(m[3]), 4, 5, 6);
  expect_vec3(glm::vec3(m[0]), 1, 0, 0);
}

TEST(SceneReader, CameraMatrixLosesScaleAndShearKeepsViewAxis) {
  // A rotation of 90 degrees about Z, scaled by 2, with the Y column sheared
  // towards Z. Rows: x column (0,2,0), y column (-2,0,2), z column (0,0,2).
  json j = minimal_scene();
  j["camera"] = json::parse(R"({"matrix": [[0, -2, 0, 1], [2, 0, 0, 2], [0, 2, 2, 3], [0, 0, 0, 1]]})");
  const glm::mat4 m = parse(j).camera.world_from_camera;
  expect_vec3(glm::vec3(m[2]), 0, 0, 1);   // view axis kept, unit
  expect_vec3(glm::vec3(m[1]), -1, 0, 0);  // shear removed
  expect_vec3(glm::vec3(m[0]), 0, 1, 0);   // right-handed
  expect_vec3(glm::vec3(m[3]), 1, 2, 3);
}

TEST(SceneReader, ObjectTransformRowsGoToColumns) {
  json j = minimal_scene();
  j["objects"][0]["transform"] = json::parse(R"([[2, 0, 0, 7], [0, 3, 0, 8], [0, 0, 4, 9], [0, 0, 0, 1]])");
  const glm::mat4 m = parse(j).objects[0].world_from_object;
  EXPECT_EQ(m[0][0], 2.0f);
  EXPECT_EQ(m[1][1], 3.0f);
  EXPECT_EQ(m[2][2], 4.0f);
  expect_vec3(glm::vec3(m[3]), 7, 8, 9);
}

TEST(SceneReader, LightDirectionsAreNormalized) {
  json j = minimal_scene();
  j["lights"] = json::parse(R"([{"type": "directional", "direction": [0, 0, -2]},
      {"type": "spot", "position": [0, 0, 0], "direction": [3, 4, 0], "cutoff": 10}])");
  const Scene s = parse(j);
  expect_vec3(std::get<DirectionalLight>(s.lights[0].kind).direction, 0, 0, -1);
  expect_vec3(std::get<SpotLight>(s.lights[1].kind).direction, 0.6f, 0.8f, 0);
}

TEST(SceneReader, MaterialsByNameBecomeSceneIndices) {
  json j = minimal_scene();
  j["materials"] = json::parse(R"([{"name": "a"}, {"name": "b"}, {"name": "c"}])");
  j["objects"][0] = json::parse(R"({"name": "two", "materials": ["c", "a"],
      "mesh": {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0], "triangles": [0, 1, 2, 1, 3, 2],
               "material_indices": [1, 0]}})");
  const Scene s = parse(j);
  const Object& o = s.objects[0];
  EXPECT_EQ(o.materials, (std::vector<std::uint32_t>{2, 0}));
  EXPECT_EQ(o.mesh.material_indices, (std::vector<std::uint32_t>{1, 0}));
}

TEST(SceneReader, IntegralNumbersCountAsIntegers) {
  // JSON has a single number type: 4.0 is the integer 4, and 1 is the float 1.
  json j = minimal_scene();
  j["render"]["samples"] = 4.0;
  j["objects"][0]["mesh"]["triangles"] = {0.0, 1.0, 2.0};
  const Scene s = parse(j);
  EXPECT_EQ(s.render.samples, 4);
  EXPECT_EQ(s.objects[0].mesh.triangles[0], glm::uvec3(0, 1, 2));
}

TEST(SceneReader, ExtensionKeysAreAcceptedEverywhere) {
  json j = minimal_scene();
  j["x_exporter"] = "blender 3.4";
  j["camera"]["x_lens_mm"] = 50;
  j["materials"][0]["x_node_tree"] = {{"anything", {1, 2}}};
  j["objects"][0]["x_id"] = 7;
  j["objects"][0]["mesh"]["x_uv"] = {0, 1};
  j["lights"] = json::parse(R"([{"type": "point", "position": [0, 0, 1], "x_size": 0.1}])");
  j["render"] = json::parse(R"({"x_denoise": true, "radiosity": {"x_note": "hi"}})");
  EXPECT_NO_THROW(parse(j));
}

TEST(SceneReader, ManyExtensionKeysInOneObject) {
  json j = minimal_scene();
  for (int i = 0; i < 50000; ++i) j["materials"][0]["x_" + std::to_string(i)] = i;
  EXPECT_EQ(parse(j).materials[0].name, "red");
}

TEST(SceneReader, NormalsAreRead) {
  json j = minimal_scene();
  j["objects"][0]["mesh"]["normals"] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  const Scene s = parse(j);
  const Mesh& mesh = s.objects[0].mesh;
  ASSERT_EQ(mesh.normals.size(), 3u);
  expect_vec3(mesh.normals[2], 0, 0, 1);
}

TEST(SceneReader, BinaryBuffersAtAnyOffsetEvenMisaligned) {
  TempDir dir;
  std::filesystem::create_directories(dir / "data");
  const std::vector<float> positions{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  const std::vector<std::uint32_t> triangles{0, 1, 2, 1, 3, 2};
  const std::vector<float> normals{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  const std::vector<std::uint32_t> slots{1, 0};
  std::vector<unsigned char> bytes{0xAB, 0xCD, 0xEF};  // 3 bytes of padding: everything after is misaligned
  scene_test::append_values(bytes, positions);
  scene_test::append_values(bytes, triangles);
  scene_test::append_values(bytes, normals);
  scene_test::append_values(bytes, slots);
  scene_test::write_bytes(dir / "data/mesh.bin", bytes);

  json j = minimal_scene();
  j["materials"] = json::parse(R"([{"name": "a"}, {"name": "b"}])");
  j["objects"][0] = json::parse(R"({"name": "quad", "materials": ["a", "b"], "mesh": {
      "positions": {"uri": "data/mesh.bin", "byte_offset": 3, "count": 12},
      "triangles": {"uri": "data/../data/mesh.bin", "byte_offset": 51, "count": 6},
      "normals": {"uri": "data/mesh.bin", "byte_offset": 75, "count": 12},
      "material_indices": {"uri": "data/mesh.bin", "byte_offset": 123, "count": 2}}})");
  scene_test::write_text(dir / "scene.json", text_of(j));
  const Mesh mesh = read_scene_file(dir / "scene.json").scene().objects[0].mesh;
  ASSERT_EQ(mesh.positions.size(), 4u);
  expect_vec3(mesh.positions[3], 1, 1, 0);
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_EQ(mesh.triangles[1], glm::uvec3(1, 3, 2));
  ASSERT_EQ(mesh.normals.size(), 4u);
  expect_vec3(mesh.normals[0], 0, 0, 1);
  EXPECT_EQ(mesh.material_indices, slots);
}

TEST(SceneReader, ByteOffsetDefaultsToZero) {
  TempDir dir;
  std::vector<unsigned char> bytes;
  scene_test::append_values(bytes, std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0});
  scene_test::write_bytes(dir / "p.bin", bytes);
  json j = minimal_scene();
  j["objects"][0]["mesh"]["positions"] = {{"uri", "p.bin"}, {"count", 9}};
  const Scene s = parse_scene(text_of(j), dir.path());
  expect_vec3(s.objects[0].mesh.positions[2], 0, 1, 0);
}

TEST(SceneReader, BuffersResolveAgainstTheSceneFileNotTheWorkingFolder) {
  TempDir dir;
  std::filesystem::create_directories(dir / "scenes");
  std::vector<unsigned char> bytes;
  scene_test::append_values(bytes, std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0});
  scene_test::write_bytes(dir / "scenes/p.bin", bytes);
  json j = minimal_scene();
  j["objects"][0]["mesh"]["positions"] = {{"uri", "p.bin"}, {"byte_offset", 0}, {"count", 9}};
  scene_test::write_text(dir / "scenes/s.json", text_of(j));
  EXPECT_EQ(read_scene_file(dir / "scenes/s.json").scene().objects[0].mesh.positions.size(), 3u);
}

TEST(SceneReader, EmptyListsAreFine) {
  json j = minimal_scene();
  j["objects"] = json::array();
  j["materials"] = json::array();
  j["lights"] = json::array();
  const Scene s = parse(j);
  EXPECT_TRUE(s.objects.empty());
  EXPECT_TRUE(s.materials.empty());
}

TEST(SceneReader, TheFormatDocumentsExampleReads) {
  // The example at the end of tests/scenes/README.md, with its cube.bin made
  // here: 8 corners of the unit cube and its 12 triangles.
  const std::string doc = scene_test::read_text(std::filesystem::path(ILLUM_SOURCE_DIR) / "tests/scenes/README.md");
  const std::size_t heading = doc.find("## An example");
  ASSERT_NE(heading, std::string::npos);
  const std::size_t begin = doc.find("```json\n", heading) + 8;
  const std::size_t end = doc.find("```", begin);
  ASSERT_LT(begin, end);
  TempDir dir;
  std::vector<float> corners;
  for (int i = 0; i < 8; ++i)
    for (int axis = 0; axis < 3; ++axis) corners.push_back(float((i >> axis) & 1) - 0.5f);
  const std::vector<std::uint32_t> faces{0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                                         2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  std::vector<unsigned char> bytes;
  scene_test::append_values(bytes, corners);
  scene_test::append_values(bytes, faces);
  scene_test::write_bytes(dir / "cube.bin", bytes);
  scene_test::write_text(dir / "example.json", doc.substr(begin, end - begin));
  const Scene s = read_scene_file(dir / "example.json");
  EXPECT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[1].mesh.triangles.size(), 12u);
  EXPECT_EQ(s.objects[1].materials, std::vector<std::uint32_t>{1});
  EXPECT_EQ(s.render.shading, Shading::phong);
}

TEST(SceneReader, JsonTextOverTheMemoryCapIsRefusedBeforeParsing) {
  const std::uint64_t saved = memory_limit_bytes();
  set_memory_limit_bytes(1 << 20);
  json j = minimal_scene();
  j["x_padding"] = std::string(200000, ' ');
  const std::string text = text_of(j);
  const Error e = scene_test::expect_error([&] { parse_scene(text, ".", "big.json"); });
  set_memory_limit_bytes(saved);
  EXPECT_EQ(e.status(), Status::out_of_memory);
  EXPECT_EQ(std::string(e.what()).rfind("big.json: parsing " + std::to_string(text.size()) + " bytes of JSON", 0), 0u)
      << e.what();
}

TEST(SceneNames, NamesRoundTrip) {
  for (Method m : {Method::raster, Method::raytrace, Method::radiosity})
    EXPECT_EQ(method_from_name(method_name(m)), m);
  for (Model m : {Model::phong, Model::opengl}) EXPECT_EQ(model_from_name(model_name(m)), m);
  for (Shading s : {Shading::flat, Shading::gouraud, Shading::phong}) EXPECT_EQ(shading_from_name(shading_name(s)), s);
  for (NormalWeighting w : {NormalWeighting::equal, NormalWeighting::area, NormalWeighting::angle})
    EXPECT_EQ(normal_weighting_from_name(normal_weighting_name(w)), w);
  EXPECT_STREQ(method_name(Method::raytrace), "raytrace");
  EXPECT_STREQ(model_name(Model::opengl), "opengl");
  EXPECT_STREQ(shading_name(Shading::gouraud), "gouraud");
  EXPECT_FALSE(method_from_name("Raster").has_value());
  EXPECT_FALSE(shading_from_name("").has_value());
}

TEST(LookAt, MatchesHandComputedFrame) {
  const glm::mat4 m = look_at_matrix({0, 0, 5}, {0, 0, 0}, {0, 1, 0});
  glm::mat4 expected(1.0f);  // no rotation: already looking down -Z with +Y up
  expected[3] = glm::vec4(0, 0, 5, 1);
  EXPECT_EQ(m, expected);
}

}  // namespace
}  // namespace illum
