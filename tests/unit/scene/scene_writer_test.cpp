// Writing scenes back: exact round trips (inline arrays and binary buffers),
// atomic files, validate_scene on scenes built in code, and the summary.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/scene/look_at.h"
#include "core/scene/scene_io.h"
#include "tests/unit/scene/scene_test_util.h"

namespace illum {
namespace {

using scene_test::expect_error;
using scene_test::expect_same_scene;
using scene_test::TempDir;

// A scene that sets every field to something other than its default, with
// floats that have no short decimal form (1/3, 0.1, a denormal, -0).
Scene rich_scene() {
  Scene s;
  s.camera.projection = Camera::Projection::orthographic;
  s.camera.world_from_camera = look_at_matrix({1.0f / 3.0f, 2.7f, -5.1f}, {0.2f, 0.1f, 0.3f}, {0.1f, 0.9f, 0.2f});
  s.camera.fov_y = 33.3f;
  s.camera.ortho_height = 7.77f;
  s.camera.width = 123;
  s.camera.height = 45;
  s.camera.near = 0.123f;
  s.camera.far = 999.9f;
  s.ambient = {0.1f, 0.2f, 1.0f / 3.0f};
  s.background = {0.7f, 0.0f, 1.0f};

  Material a;
  a.name = "glass \"clear\"";
  a.kd = {0.1f, 0.2f, 0.3f};
  a.ks = {0.9f, 0.8f, 0.7f};
  a.n = 123.456f;
  a.ka = Rgb{0.01f, 0.02f, 0.03f};
  a.emission = {17.0f, 12.5f, 4.25f};
  a.reflect = Rgb(0.15f);
  a.transmit = 0.85f;
  a.ior = 1.52f;
  a.tint = {0.9f, 0.95f, 1.0f};
  a.fresnel = true;
  Material b;
  b.name = "matte";
  s.materials = {a, b};

  Light point;
  point.kind = PointLight{{1.5f, -2.25f, 3.125f}};
  point.color = {0.3f, 0.6f, 0.9f};
  point.ambient = {0.05f, 0.05f, 0.05f};
  point.diffuse = Rgb{0.4f, 0.5f, 0.6f};
  point.attenuation = {1.0f, 0.01f, 0.001f};
  point.falloff = Falloff::linear;
  Light sun;
  sun.kind = DirectionalLight{glm::normalize(glm::vec3(0.3f, -0.4f, -0.5f))};
  sun.specular = Rgb{1.0f, 0.9f, 0.8f};
  sun.eye_space = true;
  Light spot;
  spot.kind = SpotLight{{0.0f, 4.0f, 0.0f}, glm::normalize(glm::vec3(0.1f, -1.0f, 0.05f)), 22.5f, 12.0f};
  s.lights = {point, sun, spot};

  Object quad;
  quad.name = "quad";
  quad.materials = {1, 0};
  quad.world_from_object = glm::mat4(1.0f);
  quad.world_from_object[0] = {2.0f, 0.0f, 0.1f, 0.0f};
  quad.world_from_object[1] = {0.0f, 0.5f, 0.0f, 0.0f};
  quad.world_from_object[2] = {0.3f, 0.0f, 1.5f, 0.0f};
  quad.world_from_object[3] = {10.0f, -1.0f / 7.0f, 0.2f, 1.0f};
  quad.mesh.positions = {{0.0f, 0.0f, -0.0f},
                         {1.0f / 3.0f, 0.0f, 0.1f},
                         {std::numeric_limits<float>::denorm_min(), 1.0f, 1e-30f},
                         {3.4e38f, -2.0f / 3.0f, 16777217.0f}};
  quad.mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
  quad.mesh.normals = {{0, 0, 1}, {0, 0, 1}, {0.6f, 0.0f, 0.8f}, {0, -1, 0}};
  quad.mesh.material_indices = {1, 0};
  Object tri;
  tri.name = "tri";
  tri.materials = {0};
  tri.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  tri.mesh.triangles = {{0, 1, 2}};
  Object slots_without_indices;  // a materials list but every triangle in slot 0
  slots_without_indices.name = "";
  slots_without_indices.materials = {1};
  slots_without_indices.mesh = tri.mesh;
  slots_without_indices.mesh.material_indices = {0};
  s.objects = {quad, tri, slots_without_indices};

  s.render.method = Method::radiosity;
  s.render.model = Model::opengl;
  s.render.shading = Shading::flat;
  s.render.local_viewer = true;
  s.render.two_sided = true;
  s.render.samples = 3;
  s.render.max_depth = 9;
  s.render.threads = 2;
  s.render.normal_weighting = NormalWeighting::area;
  s.render.radiosity = {0.37f, 2.5e-4f, 77};
  s.render.radiosity.link_error = 0.0123f;
  s.render.radiosity.max_levels = 7;
  s.render.radiosity.cluster_distance = 5.5f;
  s.render.radiosity.visibility_rays = 16;
  return s;
}

TEST(SceneWriter, InlineRoundTripIsExact) {
  TempDir dir;
  const Scene original = rich_scene();
  write_scene_file(original, dir / "rich.json");
  const Scene back = read_scene_file(dir / "rich.json");
  expect_same_scene(original, back);
  EXPECT_EQ(scene_to_json(back), scene_to_json(original));
}

TEST(SceneWriter, BinaryRoundTripIsExact) {
  TempDir dir;
  const Scene original = rich_scene();
  write_scene_file(original, dir / "rich.json", {.binary_buffers = true});
  ASSERT_TRUE(std::filesystem::exists(dir / "rich.bin"));
  const std::string text = scene_test::read_text(dir / "rich.json");
  EXPECT_NE(text.find("\"uri\": \"rich.bin\""), std::string::npos);
  // positions + triangles + normals + material indices of every object, 4 bytes a value
  std::size_t values = 0;
  for (const Object& o : original.objects)
    values += 3 * (o.mesh.positions.size() + o.mesh.triangles.size() + o.mesh.normals.size()) +
              o.mesh.material_indices.size();
  EXPECT_EQ(std::filesystem::file_size(dir / "rich.bin"), values * 4);
  expect_same_scene(original, read_scene_file(dir / "rich.json"));
}

TEST(SceneWriter, ParsedTextRoundTrips) {
  const Scene original = rich_scene();
  expect_same_scene(original, parse_scene(scene_to_json(original), "."));
}

TEST(SceneWriter, LongInlineArraysRoundTripExactly) {
  // Long arrays take the reader's compact path; odd floats must survive it.
  Scene s = rich_scene();
  Mesh& mesh = s.objects[1].mesh;
  mesh.positions.clear();
  mesh.triangles.clear();
  for (int i = 0; i < 40; ++i)
    mesh.positions.emplace_back(1.0f / float(i + 1), i % 2 ? -0.0f : 3e38f / float(i + 1),
                                std::ldexp(1.0f, -140 + i));  // denormals, then tiny normals
  for (std::uint32_t t = 0; t + 2 < 40; ++t) mesh.triangles.emplace_back(t, t + 1, t + 2);
  mesh.normals.assign(40, glm::vec3(0.0f, 0.6f, -0.8f));
  expect_same_scene(s, parse_scene(scene_to_json(s), "."));
}

TEST(SceneWriter, NegativeZeroKeepsItsSign) {
  Scene s = rich_scene();
  const Scene back = parse_scene(scene_to_json(s), ".");
  EXPECT_TRUE(std::signbit(back.objects[0].mesh.positions[0].z));
}

TEST(SceneWriter, FloatsUseTheShortestExactDigits) {
  Scene s = rich_scene();
  s.materials[1].reflect = Rgb(0.1f);
  const std::string text = scene_to_json(s);
  EXPECT_NE(text.find("\"reflect\": 0.1,"), std::string::npos);
}

TEST(SceneWriter, CameraIsWrittenAsAMatrix) {
  const std::string text = scene_to_json(rich_scene());
  EXPECT_NE(text.find("\"matrix\""), std::string::npos);
  EXPECT_EQ(text.find("\"look_at\""), std::string::npos);
}

TEST(SceneWriter, InvalidSceneWritesNothing) {
  TempDir dir;
  Scene s = rich_scene();
  write_scene_file(s, dir / "keep.json");
  const std::string before = scene_test::read_text(dir / "keep.json");
  s.objects[0].mesh.positions[1].y = std::nanf("");
  const Error e = expect_error([&] { write_scene_file(s, dir / "keep.json", {.binary_buffers = true}); });
  EXPECT_EQ(e.status(), Status::invalid_argument);
  EXPECT_STREQ(e.what(), "objects[0].mesh.positions[4]: not a finite number (nan)");
  EXPECT_EQ(scene_test::read_text(dir / "keep.json"), before);
  EXPECT_FALSE(std::filesystem::exists(dir / "keep.bin"));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u);  // no temporary file left behind
}

TEST(SceneWriter, UnwritableFolderIsAnIoErrorAndLeavesNoFile) {
  TempDir dir;
  const Error e = expect_error([&] { write_scene_file(rich_scene(), dir / "no/such/folder/s.json"); });
  EXPECT_EQ(e.status(), Status::io_error);
  EXPECT_NE(std::string(e.what()).find("s.json"), std::string::npos) << e.what();
  EXPECT_FALSE(std::filesystem::exists(dir / "no"));
}

TEST(SceneWriter, BinaryWriteRefusesToOverwriteItsOwnBuffer) {
  TempDir dir;
  const Error e = expect_error([&] { write_scene_file(rich_scene(), dir / "s.bin", {.binary_buffers = true}); });
  EXPECT_EQ(e.status(), Status::invalid_argument);
}

// ---- validate_scene --------------------------------------------------------

Scene one_triangle() {
  Scene s;
  Material m;
  m.name = "m";
  s.materials = {m};
  Object o;
  o.name = "o";
  o.materials = {0};
  o.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  o.mesh.triangles = {{0, 1, 2}};
  s.objects = {o};
  return s;
}

void expect_invalid(const Scene& s, const std::string& message) {
  const Error e = expect_error([&] { validate_scene(s); });
  EXPECT_EQ(e.status(), Status::invalid_argument);
  EXPECT_EQ(std::string(e.what()).rfind(message, 0), 0u) << e.what();
}

TEST(ValidateScene, AcceptsAValidScene) {
  EXPECT_NO_THROW(validate_scene(one_triangle()));
  EXPECT_NO_THROW(validate_scene(rich_scene()));
}

TEST(ValidateScene, UsesTheFilesPathsForCodeBuiltScenes) {
  Scene s = one_triangle();
  s.objects[0].mesh.positions[1].z = std::numeric_limits<float>::infinity();
  expect_invalid(s, "objects[0].mesh.positions[5]: not a finite number (inf)");

  s = one_triangle();
  s.objects[0].mesh.triangles[0].z = 7;
  expect_invalid(s, "objects[0].mesh.triangles[2]: vertex index 7 is out of range (the mesh has 3 vertices)");

  s = one_triangle();
  s.objects[0].materials = {4};
  expect_invalid(s, "objects[0].material: material index 4 is out of range (the scene has 1 materials)");

  s = one_triangle();
  s.objects[0].materials.clear();
  expect_invalid(s, "objects[0].material: required but missing");

  s = one_triangle();
  s.materials[0].kd.g = 1.5f;
  expect_invalid(s, "materials[0].kd[1]: 1.5 is outside [0, 1]");

  s = one_triangle();
  s.camera.world_from_camera[0] *= 2.0f;
  expect_invalid(s, "camera.matrix: is not a rigid transform");

  s = one_triangle();
  Light light;
  light.kind = DirectionalLight{{0, 0, -2}};
  s.lights.push_back(light);
  expect_invalid(s, "lights[0].direction: is not a unit vector (its length is 2)");

  s = one_triangle();
  s.objects[0].mesh.normals = {{0, 0, 1}};
  expect_invalid(s, "objects[0].mesh.normals: 3 values for 9 position values");

  s = one_triangle();
  s.version = 3;
  const Error e = expect_error([&] { validate_scene(s); });
  EXPECT_EQ(e.status(), Status::unsupported);
  EXPECT_STREQ(e.what(), "illum: format version 3 is newer than this build supports (1)");
}

TEST(RigidCameraMatrix, LeavesARigidMatrixBitForBit) {
  const glm::mat4 m = look_at_matrix({1, 2, 3}, {-0.3f, 0.2f, 0.1f}, {0, 0, 1});
  EXPECT_TRUE(scene_test::same_bits(rigid_camera_matrix(m), m));
}

TEST(RigidCameraMatrix, SingularIsAnError) {
  glm::mat4 m(1.0f);
  m[1] = m[2];
  const Error e = expect_error([&] { rigid_camera_matrix(m); });
  EXPECT_EQ(e.status(), Status::invalid_argument);
  EXPECT_EQ(std::string(e.what()).rfind("camera.matrix: is singular", 0), 0u) << e.what();
}

// ---- summary ---------------------------------------------------------------

TEST(SceneSummary, CountsAndWorldBounds) {
  Scene s = one_triangle();
  Object moved = s.objects[0];
  // Scaled by 2 and moved by (10, 0, -1): its vertices land on (10,0,-1),
  // (12,0,-1) and (10,2,-1).
  moved.world_from_object = glm::mat4(2.0f);
  moved.world_from_object[3] = {10.0f, 0.0f, -1.0f, 1.0f};
  s.objects.push_back(moved);
  Light light;
  light.kind = PointLight{{0, 0, 5}};
  s.lights.push_back(light);
  const SceneSummary sum = summarize_scene(s);
  EXPECT_EQ(sum.objects, 2u);
  EXPECT_EQ(sum.materials, 1u);
  EXPECT_EQ(sum.lights, 1u);
  EXPECT_EQ(sum.vertices, 6u);
  EXPECT_EQ(sum.triangles, 2u);
  EXPECT_EQ(sum.bounds_min, glm::vec3(0, 0, -1));
  EXPECT_EQ(sum.bounds_max, glm::vec3(12, 2, 0));
  const std::string text = format_summary(sum);
  EXPECT_NE(text.find("triangles: 2"), std::string::npos) << text;
  EXPECT_NE(text.find("[0, 0, -1] to [12, 2, 0]"), std::string::npos) << text;
}

TEST(SceneSummary, EmptySceneHasNoBounds) {
  Scene s;
  const SceneSummary sum = summarize_scene(s);
  EXPECT_EQ(sum.vertices, 0u);
  EXPECT_NE(format_summary(sum).find("(no geometry)"), std::string::npos);
}

}  // namespace
}  // namespace illum
