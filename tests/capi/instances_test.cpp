// Instances through the C ABI (illum.h "instances", issue 15): a shared mesh
// added once and shown by several objects renders as the same objects added
// with their own copies (illum_add_mesh), is counted per instance, saves as
// `meshes` + `instance_of`, and bad instance descs are refused whole with a
// message naming the desc.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "illum/illum.h"

namespace {

std::string last_error() { return illum_get_last_error(); }

// A 4 x 4 grid of quads in z = 0 over [-0.5, 0.5]^2, facing +Z.
struct Tile {
  std::vector<float> positions;
  std::vector<uint32_t> triangles;
  Tile() {
    const int n = 4;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) positions.insert(positions.end(), {-0.5f + 1.0f * i / n, -0.5f + 1.0f * j / n, 0.0f});
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
        triangles.insert(triangles.end(), {a, b, d, a, d, c});
      }
  }
  void fill(IllumMeshDesc& d) const {
    illum_init_mesh_desc(&d);
    d.name = "tile";
    d.positions = positions.data();
    d.vertex_count = static_cast<uint32_t>(positions.size() / 3);
    d.triangles = triangles.data();
    d.triangle_count = static_cast<uint32_t>(triangles.size() / 3);
  }
};

// Rows of a transform: rotated about Z by `angle`, moved to (x, y, 0).
void placement(float* rows, float x, float y, float angle) {
  const float c = std::cos(angle), s = std::sin(angle);
  const float m[16] = {c, -s, 0, x, s, c, 0, y, 0, 0, 1, 0, 0, 0, 0, 1};
  std::memcpy(rows, m, sizeof m);
}

// Apart enough that no two tiles overlap (coplanar overlaps would leave
// the nearest of equal hits to Embree).
constexpr int kCount = 3;
constexpr float kX[kCount] = {-1.6f, 0.0f, 1.6f}, kAngle[kCount] = {0.3f, -0.7f, 1.2f};

// Camera, light and two materials; the objects are added by the caller.
IllumScene stage(uint32_t materials[2]) {
  IllumScene scene = nullptr;
  EXPECT_EQ(illum_new_scene(&scene), ILLUM_STATUS_OK) << last_error();
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  const float eye[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 4, 0, 0, 0, 1};
  std::memcpy(camera.world_from_camera, eye, sizeof eye);
  camera.width = 96;
  camera.height = 48;
  EXPECT_EQ(illum_set_camera(scene, &camera), ILLUM_STATUS_OK) << last_error();
  for (int k = 0; k < 2; ++k) {
    IllumMaterialDesc m;
    illum_init_material_desc(&m);
    m.name = k == 0 ? "red" : "green";
    m.kd[0] = k == 0 ? 0.8f : 0.1f;
    m.kd[1] = k == 0 ? 0.1f : 0.7f;
    m.ks[0] = m.ks[1] = m.ks[2] = 0.4f;
    m.n = 20.0f;
    EXPECT_EQ(illum_add_material(scene, &m, &materials[k]), ILLUM_STATUS_OK) << last_error();
  }
  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.position[0] = 1.0f;
  light.position[2] = 3.0f;
  EXPECT_EQ(illum_add_light(scene, &light, nullptr), ILLUM_STATUS_OK) << last_error();
  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  EXPECT_EQ(illum_get_render_settings(scene, &settings), ILLUM_STATUS_OK) << last_error();
  settings.method = ILLUM_METHOD_RAYTRACE;
  EXPECT_EQ(illum_set_render_settings(scene, &settings), ILLUM_STATUS_OK) << last_error();
  return scene;
}

std::vector<float> render(IllumScene scene) {
  std::vector<float> rgba(96 * 48 * 4, -1.0f);
  IllumRenderOptions options;
  illum_init_render_options(&options);
  EXPECT_EQ(illum_render_image(scene, &options, rgba.data(), rgba.size()), ILLUM_STATUS_OK) << last_error();
  return rgba;
}

IllumScene instanced_scene() {
  uint32_t materials[2];
  IllumScene scene = stage(materials);
  const Tile tile;
  IllumMeshDesc mesh;
  tile.fill(mesh);
  uint32_t shared = 99;
  EXPECT_EQ(illum_add_shared_mesh(scene, &mesh, &shared), ILLUM_STATUS_OK) << last_error();
  EXPECT_EQ(shared, 0u);
  IllumInstanceDesc descs[kCount];
  for (int i = 0; i < kCount; ++i) {
    illum_init_instance_desc(&descs[i]);
    descs[i].name = "tile instance";
    descs[i].shared_mesh = shared;
    placement(descs[i].world_from_object, kX[i], 0.0f, kAngle[i]);
    descs[i].materials = &materials[i % 2];
    descs[i].material_count = 1;
  }
  uint32_t first = 99;
  EXPECT_EQ(illum_add_instances(scene, descs, kCount, &first), ILLUM_STATUS_OK) << last_error();
  EXPECT_EQ(first, 0u);
  return scene;
}

TEST(CapiInstances, RenderAsCopiesOfTheMeshAndCountPerInstance) {
  IllumScene instanced = instanced_scene();
  uint32_t materials[2];
  IllumScene copies = stage(materials);
  const Tile tile;
  for (int i = 0; i < kCount; ++i) {
    IllumMeshDesc mesh;
    tile.fill(mesh);
    placement(mesh.world_from_object, kX[i], 0.0f, kAngle[i]);
    mesh.materials = &materials[i % 2];
    mesh.material_count = 1;
    ASSERT_EQ(illum_add_mesh(copies, &mesh, nullptr), ILLUM_STATUS_OK) << last_error();
  }
  const std::vector<float> a = render(instanced), b = render(copies);
  float max_difference = 0.0f;
  int lit = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    max_difference = std::max(max_difference, std::fabs(a[i] - b[i]));
    lit += i % 4 == 3 && b[i] > 0.5f ? 1 : 0;
  }
  EXPECT_GT(lit, 500);  // the tiles cover much of the image
  // Embree intersects instances in object space: rounding only (see
  // tests/unit/core/instancing_test.cpp).
  EXPECT_LT(max_difference, 1e-4f);
  IllumSceneInfo info;
  illum_init_scene_info(&info);
  ASSERT_EQ(illum_get_scene_info(instanced, &info), ILLUM_STATUS_OK) << last_error();
  EXPECT_EQ(info.object_count, 3u);
  EXPECT_EQ(info.triangle_count, 3u * 32u);
  illum_release_scene(instanced);
  illum_release_scene(copies);
}

TEST(CapiInstances, SaveWritesTheSharedMeshOnce) {
  IllumScene scene = instanced_scene();
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("illum_capi_instances_" + std::to_string(::getpid()) + ".json");
  ASSERT_EQ(illum_save_scene(scene, path.c_str(), 0), ILLUM_STATUS_OK) << last_error();
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("\"meshes\""), std::string::npos);
  std::size_t uses = 0;
  for (std::size_t at = 0; (at = text.find("\"instance_of\": \"tile\"", at)) != std::string::npos; ++at) ++uses;
  EXPECT_EQ(uses, 3u);
  IllumScene again = nullptr;
  ASSERT_EQ(illum_load_scene(path.c_str(), &again), ILLUM_STATUS_OK) << last_error();
  IllumSceneInfo info;
  illum_init_scene_info(&info);
  ASSERT_EQ(illum_get_scene_info(again, &info), ILLUM_STATUS_OK) << last_error();
  EXPECT_EQ(info.triangle_count, 3u * 32u);
  std::filesystem::remove(path);
  illum_release_scene(again);
  illum_release_scene(scene);
}

TEST(CapiInstances, BadDescsAreRefusedWholeNamingTheDesc) {
  IllumScene scene = instanced_scene();
  uint32_t material = 0;
  IllumInstanceDesc descs[2];
  for (IllumInstanceDesc& d : descs) {
    illum_init_instance_desc(&d);
    d.name = "x";
    d.materials = &material;
    d.material_count = 1;
  }
  descs[1].shared_mesh = 7;
  EXPECT_EQ(illum_add_instances(scene, descs, 2, nullptr), ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_NE(last_error().find("objects[4].instance_of: mesh index 7 is out of range"), std::string::npos)
      << last_error();
  descs[1].shared_mesh = 0;
  descs[1].material_count = 0;
  EXPECT_EQ(illum_add_instances(scene, descs, 2, nullptr), ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_NE(last_error().find("descs[1].material_count"), std::string::npos) << last_error();
  IllumSceneInfo info;
  illum_init_scene_info(&info);
  ASSERT_EQ(illum_get_scene_info(scene, &info), ILLUM_STATUS_OK) << last_error();
  EXPECT_EQ(info.object_count, 3u);  // neither call added anything
  IllumMeshDesc mesh;
  const Tile tile;
  tile.fill(mesh);
  EXPECT_EQ(illum_add_shared_mesh(scene, &mesh, nullptr), ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_NE(last_error().find("meshes[1].name: \"tile\" is also the name of meshes[0]"), std::string::npos)
      << last_error();
  illum_release_scene(scene);
}

}  // namespace
