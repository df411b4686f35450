// The C ABI of libillum.so, used only through illum.h as a C caller (the
// Blender add-on through ctypes) would: errors are statuses with messages,
// never exceptions or crashes; cancellation; arrays vs files; row order.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "illum/illum.h"

namespace fs = std::filesystem;

namespace {

std::string last_error() { return illum_get_last_error(); }

#define EXPECT_ERROR(call, status, ...)                                          \
  do {                                                                           \
    EXPECT_EQ((call), (status));                                                 \
    for (const char* part : {__VA_ARGS__})                                       \
      EXPECT_NE(last_error().find(part), std::string::npos)                      \
          << "message \"" << last_error() << "\" lacks \"" << part << "\"";      \
  } while (0)

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("illum_capi_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A grid of n x n quads in the z = 0 plane, [-1,1]^2, facing +Z.
struct Grid {
  std::vector<float> positions;
  std::vector<uint32_t> triangles;
  explicit Grid(int n) {
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        positions.push_back(-1.0f + 2.0f * i / n);
        positions.push_back(-1.0f + 2.0f * j / n);
        positions.push_back(0.0f);
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
        triangles.insert(triangles.end(), {a, b, d, a, d, c});
      }
  }
  uint32_t vertex_count() const { return static_cast<uint32_t>(positions.size() / 3); }
  uint32_t triangle_count() const { return static_cast<uint32_t>(triangles.size() / 3); }
};

const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

class Scene {
 public:
  Scene() { EXPECT_EQ(illum_new_scene(&handle), ILLUM_STATUS_OK) << last_error(); }
  ~Scene() {
    if (handle) illum_release_scene(handle);
  }
  IllumScene handle = nullptr;
};

// The camera 3 units in front of the origin (looking down -Z), a shiny
// material (index 0) and a point light: everything of build_test_scene but
// its mesh.
void build_test_stage(IllumScene scene, uint32_t width, uint32_t height) {
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  std::memcpy(camera.world_from_camera, identity, sizeof identity);
  camera.world_from_camera[11] = 3.0f;
  camera.width = width;
  camera.height = height;
  camera.fov_y = 45.0f;
  ASSERT_EQ(illum_set_camera(scene, &camera), ILLUM_STATUS_OK) << last_error();

  IllumWorldDesc world;
  illum_init_world_desc(&world);
  world.ambient[0] = world.ambient[1] = world.ambient[2] = 0.1f;
  world.background[2] = 0.2f;
  ASSERT_EQ(illum_set_world(scene, &world), ILLUM_STATUS_OK) << last_error();

  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "shiny";
  material.kd[0] = 0.7f, material.kd[1] = 0.3f, material.kd[2] = 0.2f;
  material.ks[0] = material.ks[1] = material.ks[2] = 0.5f;
  material.n = 20.0f;
  uint32_t material_index = 99;
  ASSERT_EQ(illum_add_material(scene, &material, &material_index), ILLUM_STATUS_OK) << last_error();
  ASSERT_EQ(material_index, 0u);

  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.position[0] = 0.5f, light.position[1] = 1.0f, light.position[2] = 2.0f;
  ASSERT_EQ(illum_add_light(scene, &light, nullptr), ILLUM_STATUS_OK) << last_error();
}

// The grid seen by build_test_stage's camera, lit with a highlight and
// background around it.
void build_test_scene(IllumScene scene, const Grid& grid, uint32_t width = 64, uint32_t height = 48) {
  build_test_stage(scene, width, height);
  uint32_t material_index = 0;
  IllumMeshDesc mesh;
  illum_init_mesh_desc(&mesh);
  mesh.name = "grid";
  mesh.positions = grid.positions.data();
  mesh.vertex_count = grid.vertex_count();
  mesh.triangles = grid.triangles.data();
  mesh.triangle_count = grid.triangle_count();
  mesh.materials = &material_index;
  mesh.material_count = 1;
  // Tilt it a little (rotation about X by 20 degrees, row-major).
  const float c = std::cos(20.0f * 3.14159265f / 180.0f), s = std::sin(20.0f * 3.14159265f / 180.0f);
  const float tilt[16] = {1, 0, 0, 0, 0, c, -s, 0, 0, s, c, 0, 0, 0, 0, 1};
  std::memcpy(mesh.world_from_object, tilt, sizeof tilt);
  uint32_t mesh_index = 99;
  ASSERT_EQ(illum_add_mesh(scene, &mesh, &mesh_index), ILLUM_STATUS_OK) << last_error();
  ASSERT_EQ(mesh_index, 0u);
}

std::vector<float> render(IllumScene scene, int32_t row_order = ILLUM_ROWS_TOP_DOWN) {
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  EXPECT_EQ(illum_get_camera(scene, &camera), ILLUM_STATUS_OK) << last_error();
  std::vector<float> rgba(static_cast<std::size_t>(camera.width) * camera.height * 4, -1.0f);
  IllumRenderOptions options;
  illum_init_render_options(&options);
  options.row_order = row_order;
  EXPECT_EQ(illum_render_image(scene, &options, rgba.data(), rgba.size()), ILLUM_STATUS_OK) << last_error();
  return rgba;
}

// A mesh description valid for a scene with one material (index 0).
struct MeshArgs {
  Grid grid{1};
  uint32_t material = 0;
  IllumMeshDesc desc;
  MeshArgs() {
    illum_init_mesh_desc(&desc);
    desc.name = "m";
    desc.positions = grid.positions.data();
    desc.vertex_count = grid.vertex_count();
    desc.triangles = grid.triangles.data();
    desc.triangle_count = grid.triangle_count();
    desc.materials = &material;
    desc.material_count = 1;
  }
};

void add_default_material(IllumScene scene) {
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "m";
  ASSERT_EQ(illum_add_material(scene, &material, nullptr), ILLUM_STATUS_OK) << last_error();
}

}  // namespace

TEST(CApi, VersionMatchesTheHeader) {
  EXPECT_EQ(illum_get_version(),
            (uint32_t{ILLUM_VERSION_MAJOR} << 16) | (uint32_t{ILLUM_VERSION_MINOR} << 8) | ILLUM_VERSION_PATCH);
}

TEST(CApi, InitFunctionsFillStructSizeAndTheDocumentedDefaults) {
  IllumCameraDesc camera;
  std::memset(&camera, 0xAB, sizeof camera);
  illum_init_camera_desc(&camera);
  EXPECT_EQ(camera.struct_size, sizeof(IllumCameraDesc));
  EXPECT_EQ(camera.width, 640u);
  EXPECT_EQ(camera.height, 480u);
  EXPECT_FLOAT_EQ(camera.fov_y, 40.0f);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(camera.world_from_camera[i], identity[i]);

  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  EXPECT_EQ(material.struct_size, sizeof(IllumMaterialDesc));
  EXPECT_FLOAT_EQ(material.kd[1], 0.8f);
  EXPECT_FLOAT_EQ(material.ks[0], 0.0f);
  EXPECT_FLOAT_EQ(material.n, 1.0f);
  EXPECT_FLOAT_EQ(material.ior, 1.0f);
  EXPECT_FLOAT_EQ(material.tint[2], 1.0f);
  EXPECT_EQ(material.has_ka, 0);

  IllumLightDesc light;
  illum_init_light_desc(&light);
  EXPECT_EQ(light.type, ILLUM_LIGHT_POINT);
  EXPECT_FLOAT_EQ(light.direction[2], -1.0f);
  EXPECT_FLOAT_EQ(light.attenuation[0], 1.0f);
  EXPECT_FLOAT_EQ(light.cutoff, 45.0f);

  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  EXPECT_EQ(settings.method, ILLUM_METHOD_RASTER);
  EXPECT_EQ(settings.model, ILLUM_MODEL_PHONG);
  EXPECT_EQ(settings.shading, ILLUM_SHADING_GOURAUD);
  EXPECT_EQ(settings.samples, 1u);
  EXPECT_EQ(settings.max_depth, 5u);
  EXPECT_FLOAT_EQ(settings.radiosity_link_error, 0.02f);
  EXPECT_EQ(settings.radiosity_max_levels, 4u);
  EXPECT_FLOAT_EQ(settings.radiosity_cluster_distance, 3.0f);
  EXPECT_EQ(settings.radiosity_visibility_rays, 4u);

  IllumRenderOptions options;
  illum_init_render_options(&options);
  EXPECT_EQ(options.struct_size, sizeof(IllumRenderOptions));
  EXPECT_EQ(options.method, ILLUM_METHOD_DEFAULT);
  EXPECT_EQ(options.row_order, ILLUM_ROWS_TOP_DOWN);
  EXPECT_EQ(options.progress, nullptr);

  IllumMeshDesc mesh;
  illum_init_mesh_desc(&mesh);
  EXPECT_EQ(mesh.positions, nullptr);
  EXPECT_EQ(mesh.world_from_object[5], 1.0f);
}

TEST(CApi, NullHandlesAreInvalidHandleNotACrash) {
  EXPECT_ERROR(illum_release_scene(nullptr), ILLUM_STATUS_INVALID_HANDLE, "illum_release_scene", "NULL");
  IllumSceneInfo info;
  illum_init_scene_info(&info);
  EXPECT_ERROR(illum_get_scene_info(nullptr, &info), ILLUM_STATUS_INVALID_HANDLE, "illum_get_scene_info", "scene");
  float rgba[4];
  EXPECT_ERROR(illum_render_image(nullptr, nullptr, rgba, 4), ILLUM_STATUS_INVALID_HANDLE, "illum_render_image");
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "x";
  EXPECT_ERROR(illum_add_material(nullptr, &material, nullptr), ILLUM_STATUS_INVALID_HANDLE, "illum_add_material");
  EXPECT_ERROR(illum_save_scene(nullptr, "/tmp/x.json", 0), ILLUM_STATUS_INVALID_HANDLE, "illum_save_scene");
}

TEST(CApi, ReleasedAndMadeUpHandlesAreRejected) {
  IllumScene scene = nullptr;
  ASSERT_EQ(illum_new_scene(&scene), ILLUM_STATUS_OK);
  ASSERT_NE(scene, nullptr);
  ASSERT_EQ(illum_release_scene(scene), ILLUM_STATUS_OK);
  EXPECT_ERROR(illum_release_scene(scene), ILLUM_STATUS_INVALID_HANDLE, "not a live scene");
  IllumSceneInfo info;
  illum_init_scene_info(&info);
  EXPECT_ERROR(illum_get_scene_info(scene, &info), ILLUM_STATUS_INVALID_HANDLE, "not a live scene");
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  EXPECT_ERROR(illum_set_camera(scene, &camera), ILLUM_STATUS_INVALID_HANDLE, "illum_set_camera");

  // A later scene never takes over the released handle.
  IllumScene next = nullptr;
  ASSERT_EQ(illum_new_scene(&next), ILLUM_STATUS_OK);
  EXPECT_NE(next, scene);
  EXPECT_EQ(illum_get_scene_info(scene, &info), ILLUM_STATUS_INVALID_HANDLE);
  EXPECT_EQ(illum_release_scene(next), ILLUM_STATUS_OK);

  // Garbage that was never a handle is looked up, not dereferenced.
  IllumScene garbage = reinterpret_cast<IllumScene>(static_cast<uintptr_t>(0xdeadbeef0));
  EXPECT_ERROR(illum_get_scene_info(garbage, &info), ILLUM_STATUS_INVALID_HANDLE, "not a live scene");
}

TEST(CApi, NullOutPointersAreInvalidArguments) {
  EXPECT_ERROR(illum_new_scene(nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "illum_new_scene", "out_scene", "NULL");
  IllumScene scene = nullptr;
  EXPECT_ERROR(illum_load_scene(nullptr, &scene), ILLUM_STATUS_INVALID_ARGUMENT, "path", "NULL");
  EXPECT_EQ(scene, nullptr);
  EXPECT_ERROR(illum_get_memory_limit(nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "bytes");
  Scene s;
  EXPECT_ERROR(illum_set_camera(s.handle, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "desc", "NULL");
  EXPECT_ERROR(illum_get_scene_info(s.handle, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "info", "NULL");
}

TEST(CApi, StructSizeTooSmallNamesTheStructAndLargerIsAccepted) {
  Scene s;
  add_default_material(s.handle);
  MeshArgs m;
  m.desc.struct_size = 8;
  EXPECT_ERROR(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "illum_add_mesh",
               "desc.struct_size", "IllumMeshDesc", "illum_init_mesh_desc");

  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  camera.struct_size = sizeof(IllumCameraDesc) - 4;
  EXPECT_ERROR(illum_set_camera(s.handle, &camera), ILLUM_STATUS_INVALID_ARGUMENT, "IllumCameraDesc");
  IllumRenderOptions options;
  illum_init_render_options(&options);
  options.struct_size = 0;
  float rgba[4];
  EXPECT_ERROR(illum_render_image(s.handle, &options, rgba, 4), ILLUM_STATUS_INVALID_ARGUMENT, "IllumRenderOptions");
  IllumSceneInfo info;
  illum_init_scene_info(&info);
  info.struct_size = 4;
  EXPECT_ERROR(illum_get_scene_info(s.handle, &info), ILLUM_STATUS_INVALID_ARGUMENT, "IllumSceneInfo");

  // A newer caller's struct (fields appended) is accepted.
  struct NewerMeshDesc {
    IllumMeshDesc v1;
    uint64_t future_field;
  } newer;
  MeshArgs fresh;
  newer.v1 = fresh.desc;
  newer.v1.struct_size = sizeof(NewerMeshDesc);
  newer.future_field = 42;
  EXPECT_EQ(illum_add_mesh(s.handle, &newer.v1, nullptr), ILLUM_STATUS_OK) << last_error();
}

TEST(CApi, NullArraysWithNonZeroCountsNameTheField) {
  Scene s;
  add_default_material(s.handle);
  {
    MeshArgs m;
    m.desc.positions = nullptr;
    EXPECT_ERROR(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
                 "illum_add_mesh: desc.positions: is NULL but desc.vertex_count is 4");
  }
  {
    MeshArgs m;
    m.desc.triangles = nullptr;
    EXPECT_ERROR(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "desc.triangles",
                 "NULL");
  }
  {
    MeshArgs m;
    m.desc.materials = nullptr;
    EXPECT_ERROR(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "desc.materials",
                 "NULL");
  }
  {
    MeshArgs m;
    m.desc.name = nullptr;
    EXPECT_ERROR(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "desc.name");
  }
  {
    MeshArgs m;
    m.desc.material_count = 0;
    EXPECT_ERROR(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "desc.material_count");
  }
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  EXPECT_ERROR(illum_add_material(s.handle, &material, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "desc.name", "NULL");
  // Nothing half-added.
  IllumSceneInfo info;
  illum_init_scene_info(&info);
  ASSERT_EQ(illum_get_scene_info(s.handle, &info), ILLUM_STATUS_OK) << last_error();
  EXPECT_EQ(info.object_count, 0u);
  EXPECT_EQ(info.material_count, 1u);
}

TEST(CApi, NanAndInfinityNameTheElement) {
  Scene s;
  add_default_material(s.handle);
  {
    MeshArgs m;
    m.grid.positions[4] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_ERROR(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
                 "illum_add_mesh: objects[0].mesh.positions[4]: not a finite number (nan)");
  }
  {
    MeshArgs m;
    std::vector<float> normals(m.grid.positions.size(), 0.0f);
    for (std::size_t i = 2; i < normals.size(); i += 3) normals[i] = 1.0f;
    normals[7] = std::numeric_limits<float>::infinity();
    m.desc.normals = normals.data();
    EXPECT_ERROR(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
                 "objects[0].mesh.normals[7]: not a finite number (inf)");
  }
  {
    MeshArgs m;
    m.desc.world_from_object[3] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_ERROR(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
                 "desc.world_from_object[3]: is NaN");
  }
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  camera.world_from_camera[7] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_ERROR(illum_set_camera(s.handle, &camera), ILLUM_STATUS_INVALID_ARGUMENT, "desc.world_from_camera[7]");
  float bad[16];
  std::memcpy(bad, identity, sizeof bad);
  bad[0] = std::numeric_limits<float>::quiet_NaN();
  MeshArgs m;
  ASSERT_EQ(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_OK) << last_error();
  EXPECT_ERROR(illum_set_mesh_transform(s.handle, 0, bad), ILLUM_STATUS_INVALID_ARGUMENT,
               "illum_set_mesh_transform", "world_from_object[0]: is NaN");
}

TEST(CApi, IndicesOutOfRangeNameTheFieldAndTheBound) {
  Scene s;
  add_default_material(s.handle);
  {
    MeshArgs m;
    m.grid.triangles[5] = 912;
    EXPECT_ERROR(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
                 "illum_add_mesh: objects[0].mesh.triangles[5]: vertex index 912 is out of range (the mesh has 4 vertices)");
  }
  {
    MeshArgs m;
    m.material = 3;
    EXPECT_ERROR(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
                 "objects[0].material: material index 3 is out of range (the scene has 1 materials)");
  }
  {
    MeshArgs m;
    const uint32_t slots[2] = {0, 1};
    m.desc.material_indices = slots;
    EXPECT_ERROR(illum_add_mesh(s.handle, &m.desc, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
                 "objects[0].mesh.material_indices[1]: material slot 1 is out of range (the object lists 1 materials)");
  }
  float m[16];
  std::memcpy(m, identity, sizeof m);
  EXPECT_ERROR(illum_set_mesh_transform(s.handle, 0, m), ILLUM_STATUS_INVALID_ARGUMENT,
               "objects[0]: is out of range (the scene has 0 objects)");
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "other";
  EXPECT_ERROR(illum_set_material(s.handle, 4, &material), ILLUM_STATUS_INVALID_ARGUMENT,
               "materials[4]: is out of range (the scene has 1 materials)");
  IllumLightDesc light;
  illum_init_light_desc(&light);
  EXPECT_ERROR(illum_set_light(s.handle, 0, &light), ILLUM_STATUS_INVALID_ARGUMENT, "lights[0]", "out of range");
}

// A texture's (u, v) transform (Blender's Mapping node): read back as set,
// the identity as unset, and a bad one refused naming the field.
TEST(CApi, TextureUvTransformReadsBackAndABadOneIsNamed) {
  Scene s;
  const fs::path image = scratch("uv_transform") / "image.png";
  std::ofstream(image) << "not decoded until a render opens it";
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  EXPECT_EQ(material.kd_uv_transform.set, 0);
  material.name = "mapped";
  const std::string file = image.string();
  material.kd_texture.file = file.c_str();
  material.ks_texture.file = file.c_str();
  material.kd_uv_transform.set = 1;
  const float m[6] = {0.0f, -3.0f, 0.5f, 2.0f, 0.0f, 0.25f};
  std::copy(m, m + 6, material.kd_uv_transform.m);
  uint32_t index = 0;
  ASSERT_EQ(illum_add_material(s.handle, &material, &index), ILLUM_STATUS_OK) << last_error();
  IllumMaterialDesc back;
  illum_init_material_desc(&back);
  ASSERT_EQ(illum_get_material(s.handle, index, &back), ILLUM_STATUS_OK) << last_error();
  EXPECT_EQ(back.kd_uv_transform.set, 1);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(back.kd_uv_transform.m[k], m[k]) << k;
  EXPECT_EQ(back.ks_uv_transform.set, 0);
  EXPECT_EQ(back.ks_uv_transform.m[0], 1.0f);
  EXPECT_EQ(back.ks_uv_transform.m[4], 1.0f);

  material.kd_uv_transform.set = 2;
  EXPECT_ERROR(illum_set_material(s.handle, index, &material), ILLUM_STATUS_INVALID_ARGUMENT,
               "desc.kd_uv_transform.set", "not 0 or 1");
  material.kd_uv_transform.set = 1;
  material.kd_uv_transform.m[4] = 0.0f;
  material.kd_uv_transform.m[3] = 0.0f;  // v' = 0.25 everywhere: singular
  EXPECT_ERROR(illum_set_material(s.handle, index, &material), ILLUM_STATUS_INVALID_ARGUMENT, "kd_texture.uv_transform",
               "singular");
}

TEST(CApi, OutOfRangeValuesAndBadEnumsAreRejected) {
  Scene s;
  add_default_material(s.handle);
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "too bright";
  material.kd[1] = 1.5f;
  EXPECT_ERROR(illum_add_material(s.handle, &material, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               "illum_add_material", "kd");
  material.kd[1] = 0.5f;
  material.name = "m";  // already taken
  EXPECT_ERROR(illum_add_material(s.handle, &material, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "m");

  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.type = 7;
  EXPECT_ERROR(illum_add_light(s.handle, &light, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "desc.type", "7");
  light.type = ILLUM_LIGHT_DIRECTIONAL;
  light.direction[0] = light.direction[1] = light.direction[2] = 0.0f;
  EXPECT_ERROR(illum_add_light(s.handle, &light, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "desc.direction");

  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  settings.method = 9;
  EXPECT_ERROR(illum_set_render_settings(s.handle, &settings), ILLUM_STATUS_INVALID_ARGUMENT, "settings.method",
               "9");
  illum_init_render_settings(&settings);
  settings.samples = 0;
  EXPECT_ERROR(illum_set_render_settings(s.handle, &settings), ILLUM_STATUS_INVALID_ARGUMENT, "samples");
  // The radiosity mesh's settings: the scene file's paths and ranges.
  const std::pair<void (*)(IllumRenderSettings&), const char*> radiosity_cases[] = {
      {[](IllumRenderSettings& r) { r.radiosity_max_levels = 11; }, "render.radiosity.max_levels: is 11, at most 10"},
      {[](IllumRenderSettings& r) { r.radiosity_link_error = 0.0f; }, "render.radiosity.link_error: 0 is outside"},
      {[](IllumRenderSettings& r) { r.radiosity_cluster_distance = 0.5f; },
       "render.radiosity.cluster_distance: 0.5 is outside [1, 100]"},
      {[](IllumRenderSettings& r) { r.radiosity_visibility_rays = 0; }, "render.radiosity.visibility_rays"},
  };
  for (const auto& [spoil, message] : radiosity_cases) {
    illum_init_render_settings(&settings);
    spoil(settings);
    EXPECT_ERROR(illum_set_render_settings(s.handle, &settings), ILLUM_STATUS_INVALID_ARGUMENT, message);
  }

  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  camera.fov_y = 190.0f;
  EXPECT_ERROR(illum_set_camera(s.handle, &camera), ILLUM_STATUS_INVALID_ARGUMENT, "fov_y");
  illum_init_camera_desc(&camera);
  camera.width = 0;
  EXPECT_ERROR(illum_set_camera(s.handle, &camera), ILLUM_STATUS_INVALID_ARGUMENT, "resolution");

  IllumRenderOptions options;
  illum_init_render_options(&options);
  options.shading = 5;
  float rgba[4];
  EXPECT_ERROR(illum_render_image(s.handle, &options, rgba, 4), ILLUM_STATUS_INVALID_ARGUMENT, "options.shading");
  illum_init_render_options(&options);
  options.row_order = 2;
  EXPECT_ERROR(illum_render_image(s.handle, &options, rgba, 4), ILLUM_STATUS_INVALID_ARGUMENT, "options.row_order");
}

TEST(CApi, TooShortOrNullOutputBufferIsRejected) {
  Scene s;
  Grid grid(2);
  build_test_scene(s.handle, grid, 20, 10);
  std::vector<float> rgba(20 * 10 * 4);
  EXPECT_ERROR(illum_render_image(s.handle, nullptr, rgba.data(), rgba.size() - 1), ILLUM_STATUS_INVALID_ARGUMENT,
               "illum_render_image: float_count: 799 floats is too short for a 20 x 10 RGBA image (800 floats)");
  EXPECT_ERROR(illum_render_image(s.handle, nullptr, nullptr, rgba.size()), ILLUM_STATUS_INVALID_ARGUMENT, "rgba");
  // The override's size counts, not the camera's.
  IllumRenderOptions options;
  illum_init_render_options(&options);
  options.width = 40;
  EXPECT_ERROR(illum_render_image(s.handle, &options, rgba.data(), rgba.size()), ILLUM_STATUS_INVALID_ARGUMENT,
               "40 x 10");
  options.width = 10;
  EXPECT_EQ(illum_render_image(s.handle, &options, rgba.data(), rgba.size()), ILLUM_STATUS_OK) << last_error();
}

TEST(CApi, LastErrorIsPerThreadAndKeptUntilTheNextFailure) {
  EXPECT_EQ(illum_release_scene(nullptr), ILLUM_STATUS_INVALID_HANDLE);
  const std::string mine = last_error();
  std::string other = "unset";
  std::thread([&] {
    other = illum_get_last_error();
    IllumScene s = nullptr;
    illum_new_scene(&s);
    illum_release_scene(s);
    EXPECT_EQ(illum_new_scene(nullptr), ILLUM_STATUS_INVALID_ARGUMENT);
  }).join();
  EXPECT_EQ(other, "");
  EXPECT_EQ(last_error(), mine);
  EXPECT_EQ(illum_get_version(), illum_get_version());
  EXPECT_EQ(last_error(), mine);
}

TEST(CApi, MemoryLimitGetSetAndEnforced) {
  uint64_t original = 0;
  ASSERT_EQ(illum_get_memory_limit(&original), ILLUM_STATUS_OK);
  EXPECT_GT(original, 0u);
  EXPECT_ERROR(illum_set_memory_limit(0), ILLUM_STATUS_INVALID_ARGUMENT, "illum_set_memory_limit", "bytes");
  Scene s;
  Grid grid(2);
  build_test_scene(s.handle, grid, 1000, 1000);

  ASSERT_EQ(illum_set_memory_limit(1u << 20), ILLUM_STATUS_OK);
  uint64_t now = 0;
  ASSERT_EQ(illum_get_memory_limit(&now), ILLUM_STATUS_OK);
  EXPECT_EQ(now, 1u << 20);
  std::vector<float> rgba(1000 * 1000 * 4);
  EXPECT_ERROR(illum_render_image(s.handle, nullptr, rgba.data(), rgba.size()), ILLUM_STATUS_OUT_OF_MEMORY,
               "illum_render_image", "memory limit");
  ASSERT_EQ(illum_set_memory_limit(original), ILLUM_STATUS_OK);
}

TEST(CApi, RendersSomethingLitOnABackground) {
  Scene s;
  Grid grid(4);
  build_test_scene(s.handle, grid);
  const std::vector<float> rgba = render(s.handle);
  int hit = 0, background = 0;
  for (std::size_t i = 0; i < rgba.size(); i += 4) {
    if (rgba[i + 3] == 1.0f) {
      ++hit;
      EXPECT_GT(rgba[i], 0.0f);
    } else if (rgba[i + 3] == 0.0f) {
      ++background;
      EXPECT_FLOAT_EQ(rgba[i + 2], 0.2f);
    }
    for (int c = 0; c < 4; ++c) {
      EXPECT_GE(rgba[i + c], 0.0f);
      EXPECT_LE(rgba[i + c], 1.0f);
    }
  }
  EXPECT_GT(hit, 100);
  EXPECT_GT(background, 100);
}

TEST(CApi, BottomUpIsTheVerticalFlipOfTopDown) {
  Scene s;
  Grid grid(3);
  build_test_scene(s.handle, grid, 33, 21);
  const std::vector<float> top = render(s.handle, ILLUM_ROWS_TOP_DOWN);
  const std::vector<float> bottom = render(s.handle, ILLUM_ROWS_BOTTOM_UP);
  ASSERT_EQ(top.size(), bottom.size());
  const std::size_t row = 33 * 4;
  bool differs_from_unflipped = false;
  for (std::size_t y = 0; y < 21; ++y)
    for (std::size_t i = 0; i < row; ++i) {
      EXPECT_EQ(bottom[y * row + i], top[(20 - y) * row + i]) << y << " " << i;
      if (bottom[y * row + i] != top[y * row + i]) differs_from_unflipped = true;
    }
  EXPECT_TRUE(differs_from_unflipped) << "the test image is symmetric; it cannot show a flip";
}

TEST(CApi, SceneFromArraysRendersLikeTheSameSceneSavedAndLoaded) {
  const fs::path dir = scratch("save_load");
  Scene s;
  Grid grid(5);
  build_test_scene(s.handle, grid);
  const std::vector<float> direct = render(s.handle);
  for (int binary : {0, 1}) {
    const fs::path file = dir / (binary ? "binary.json" : "inline.json");
    ASSERT_EQ(illum_save_scene(s.handle, file.c_str(), binary), ILLUM_STATUS_OK) << last_error();
    if (binary) {
      EXPECT_TRUE(fs::exists(dir / "binary.bin"));
    }
    IllumScene loaded = nullptr;
    ASSERT_EQ(illum_load_scene(file.c_str(), &loaded), ILLUM_STATUS_OK) << last_error();
    const std::vector<float> again = render(loaded);
    ASSERT_EQ(again.size(), direct.size());
    std::size_t different = 0;
    for (std::size_t i = 0; i < direct.size(); ++i)
      if (again[i] != direct[i]) ++different;
    EXPECT_EQ(different, 0u) << (binary ? "binary" : "inline") << " buffers";
    EXPECT_EQ(illum_release_scene(loaded), ILLUM_STATUS_OK);
  }
}

TEST(CApi, SceneInfoCountsAndBounds) {
  Scene s;
  add_default_material(s.handle);
  // A unit quad plus one degenerate triangle, moved by (10, 0, -2).
  const float positions[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 2, 0};
  const uint32_t triangles[] = {0, 1, 2, 0, 2, 3, 4, 4, 4};
  uint32_t material = 0;
  IllumMeshDesc mesh;
  illum_init_mesh_desc(&mesh);
  mesh.name = "quad";
  mesh.positions = positions;
  mesh.vertex_count = 5;
  mesh.triangles = triangles;
  mesh.triangle_count = 3;
  mesh.materials = &material;
  mesh.material_count = 1;
  mesh.world_from_object[3] = 10.0f;
  mesh.world_from_object[11] = -2.0f;
  ASSERT_EQ(illum_add_mesh(s.handle, &mesh, nullptr), ILLUM_STATUS_OK) << last_error();
  IllumLightDesc light;
  illum_init_light_desc(&light);
  ASSERT_EQ(illum_add_light(s.handle, &light, nullptr), ILLUM_STATUS_OK);

  IllumSceneInfo info;
  illum_init_scene_info(&info);
  ASSERT_EQ(illum_get_scene_info(s.handle, &info), ILLUM_STATUS_OK) << last_error();
  EXPECT_EQ(info.object_count, 1u);
  EXPECT_EQ(info.material_count, 1u);
  EXPECT_EQ(info.light_count, 1u);
  EXPECT_EQ(info.vertex_count, 5u);
  EXPECT_EQ(info.triangle_count, 3u);
  EXPECT_EQ(info.degenerate_triangle_count, 1u);
  EXPECT_FLOAT_EQ(info.bounds_min[0], 10.0f);
  EXPECT_FLOAT_EQ(info.bounds_min[1], 0.0f);
  EXPECT_FLOAT_EQ(info.bounds_min[2], -2.0f);
  EXPECT_FLOAT_EQ(info.bounds_max[0], 12.0f);
  EXPECT_FLOAT_EQ(info.bounds_max[1], 2.0f);
  EXPECT_FLOAT_EQ(info.bounds_max[2], -2.0f);
}

TEST(CApi, SettingsAndCameraReadBackAsSet) {
  Scene s;
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  camera.orthographic = 1;
  camera.ortho_height = 5.0f;
  camera.width = 123;
  camera.world_from_camera[3] = 4.0f;
  ASSERT_EQ(illum_set_camera(s.handle, &camera), ILLUM_STATUS_OK) << last_error();
  IllumCameraDesc back;
  illum_init_camera_desc(&back);
  ASSERT_EQ(illum_get_camera(s.handle, &back), ILLUM_STATUS_OK);
  EXPECT_EQ(back.orthographic, 1);
  EXPECT_FLOAT_EQ(back.ortho_height, 5.0f);
  EXPECT_EQ(back.width, 123u);
  EXPECT_FLOAT_EQ(back.world_from_camera[3], 4.0f);

  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  settings.shading = ILLUM_SHADING_PHONG;
  settings.samples = 4;
  settings.radiosity_link_error = 0.01f;
  settings.radiosity_max_levels = 6;
  settings.radiosity_cluster_distance = 5.0f;
  settings.radiosity_visibility_rays = 16;
  ASSERT_EQ(illum_set_render_settings(s.handle, &settings), ILLUM_STATUS_OK) << last_error();
  IllumRenderSettings settings_back;
  illum_init_render_settings(&settings_back);
  ASSERT_EQ(illum_get_render_settings(s.handle, &settings_back), ILLUM_STATUS_OK);
  EXPECT_EQ(settings_back.shading, ILLUM_SHADING_PHONG);
  EXPECT_EQ(settings_back.samples, 4u);
  EXPECT_EQ(settings_back.radiosity_link_error, 0.01f);
  EXPECT_EQ(settings_back.radiosity_max_levels, 6u);
  EXPECT_EQ(settings_back.radiosity_cluster_distance, 5.0f);
  EXPECT_EQ(settings_back.radiosity_visibility_rays, 16u);
}

TEST(CApi, MaterialReadsBackAsSetAndANullNameKeepsItsName) {
  Scene s;
  Grid grid(4);
  build_test_scene(s.handle, grid);
  const std::vector<float> before = render(s.handle);

  IllumMaterialDesc m;
  illum_init_material_desc(&m);
  ASSERT_EQ(illum_get_material(s.handle, 0, &m), ILLUM_STATUS_OK) << last_error();
  EXPECT_EQ(m.name, nullptr);
  // Written back unchanged (name NULL): same scene, same image.
  ASSERT_EQ(illum_set_material(s.handle, 0, &m), ILLUM_STATUS_OK) << last_error();
  EXPECT_EQ(render(s.handle), before);

  // A slider edit: only kd changes, the rest (ks, n, the name) stays.
  const float ks = m.ks[0], n = m.n;
  m.kd[0] = 0.05f;
  ASSERT_EQ(illum_set_material(s.handle, 0, &m), ILLUM_STATUS_OK) << last_error();
  IllumMaterialDesc back;
  illum_init_material_desc(&back);
  ASSERT_EQ(illum_get_material(s.handle, 0, &back), ILLUM_STATUS_OK) << last_error();
  EXPECT_FLOAT_EQ(back.kd[0], 0.05f);
  EXPECT_FLOAT_EQ(back.ks[0], ks);
  EXPECT_FLOAT_EQ(back.n, n);
  EXPECT_NE(render(s.handle), before);
  const fs::path path = scratch("material_read_back") / "scene.json";
  ASSERT_EQ(illum_save_scene(s.handle, path.c_str(), 0), ILLUM_STATUS_OK) << last_error();
  std::ifstream saved(path);
  const std::string text((std::istreambuf_iterator<char>(saved)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"shiny\""), std::string::npos) << "the name was kept: " << text.substr(0, 400);

  EXPECT_EQ(illum_get_material(s.handle, 7, &back), ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_NE(std::string(last_error()).find("materials"), std::string::npos) << last_error();
  EXPECT_EQ(illum_get_material(s.handle, 0, nullptr), ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_EQ(illum_get_material(nullptr, 0, &back), ILLUM_STATUS_INVALID_HANDLE);
}

TEST(CApi, FileErrorsAreReportedWithThePath) {
  const fs::path dir = scratch("file_errors");
  IllumScene scene = nullptr;
  const fs::path missing = dir / "missing.json";
  EXPECT_ERROR(illum_load_scene(missing.c_str(), &scene), ILLUM_STATUS_IO_ERROR, "illum_load_scene", "missing.json");
  EXPECT_EQ(scene, nullptr);
  const fs::path broken = dir / "broken.json";
  std::ofstream(broken) << "{\"illum\": 1, \"camera\": ";
  EXPECT_EQ(illum_load_scene(broken.c_str(), &scene), ILLUM_STATUS_PARSE_ERROR) << last_error();
  EXPECT_NE(last_error().find("broken.json"), std::string::npos) << last_error();

  Scene s;
  const fs::path nowhere = dir / "no" / "folder" / "scene.json";
  EXPECT_ERROR(illum_save_scene(s.handle, nowhere.c_str(), 0), ILLUM_STATUS_IO_ERROR, "illum_save_scene");
  EXPECT_FALSE(fs::exists(nowhere));
  EXPECT_ERROR(illum_save_scene(s.handle, (dir / "s.json").c_str(), 2), ILLUM_STATUS_INVALID_ARGUMENT,
               "binary_buffers");
}

TEST(CApi, WriteImageWritesAndFailsCleanly) {
  const fs::path dir = scratch("write_image");
  std::vector<float> rgba(6 * 4 * 4, 0.5f);
  const fs::path png = dir / "a.png";
  ASSERT_EQ(illum_write_image(png.c_str(), rgba.data(), 6, 4, ILLUM_PNG_SRGB), ILLUM_STATUS_OK) << last_error();
  EXPECT_TRUE(fs::exists(png));
  const fs::path exr = dir / "a.exr";
  ASSERT_EQ(illum_write_image(exr.c_str(), rgba.data(), 6, 4, ILLUM_PNG_LINEAR), ILLUM_STATUS_OK) << last_error();

  const fs::path nowhere = dir / "missing" / "a.png";
  EXPECT_ERROR(illum_write_image(nowhere.c_str(), rgba.data(), 6, 4, ILLUM_PNG_SRGB), ILLUM_STATUS_IO_ERROR,
               "illum_write_image", nowhere.c_str());
  EXPECT_FALSE(fs::exists(nowhere));
  EXPECT_ERROR(illum_write_image((dir / "b.png").c_str(), rgba.data(), 6, 4, 3), ILLUM_STATUS_INVALID_ARGUMENT,
               "png_encoding");
  EXPECT_ERROR(illum_write_image((dir / "b.png").c_str(), nullptr, 6, 4, 0), ILLUM_STATUS_INVALID_ARGUMENT, "rgba");
  EXPECT_ERROR(illum_write_image((dir / "b.png").c_str(), rgba.data(), 0, 4, 0), ILLUM_STATUS_INVALID_ARGUMENT,
               "empty");
  EXPECT_FALSE(fs::exists(dir / "b.png"));
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 2u);
}

TEST(CApi, DefaultSceneRenders) {
  IllumScene scene = nullptr;
  ASSERT_EQ(illum_new_default_scene(&scene), ILLUM_STATUS_OK) << last_error();
  IllumRenderOptions options;
  illum_init_render_options(&options);
  options.width = 64;
  options.height = 48;
  std::vector<float> rgba(64 * 48 * 4);
  EXPECT_EQ(illum_render_image(scene, &options, rgba.data(), rgba.size()), ILLUM_STATUS_OK) << last_error();
  float sum = 0.0f;
  for (float v : rgba) sum += v;
  EXPECT_GT(sum, 0.0f);
  EXPECT_EQ(illum_release_scene(scene), ILLUM_STATUS_OK);
}

// ---- cancellation -----------------------------------------------------------

namespace {

using Clock = std::chrono::steady_clock;

// A render that takes a good fraction of a second on two cores, nearly all of
// it in the tiled stages: Phong shading of a 1536 x 1536 image under eight
// lights (a modest mesh, so that building the geometry is quick).
constexpr uint32_t big_size = 1536;
void build_big_scene(IllumScene scene) {
  static const Grid grid(100);
  build_test_scene(scene, grid, big_size, big_size);
  for (int i = 0; i < 7; ++i) {
    IllumLightDesc light;
    illum_init_light_desc(&light);
    light.position[0] = -1.5f + 0.5f * i;
    light.position[1] = 0.5f;
    light.position[2] = 1.5f;
    light.color[0] = light.color[1] = light.color[2] = 0.1f;
    ASSERT_EQ(illum_add_light(scene, &light, nullptr), ILLUM_STATUS_OK) << last_error();
  }
  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  settings.shading = ILLUM_SHADING_PHONG;
  ASSERT_EQ(illum_set_render_settings(scene, &settings), ILLUM_STATUS_OK) << last_error();
}

// Generous, for a loaded 2-core machine; the target is 100 ms (the ABI itself
// adds at most the 1 ms flag poll; the rest is the renderer between checks).
constexpr double cancel_bound_ms = 2000.0;

struct CallbackState {
  std::atomic<int> calls{0};
  Clock::time_point cancelled_at;
};

int cancel_on_first_call(void* user, float fraction) {
  auto* state = static_cast<CallbackState*>(user);
  EXPECT_GE(fraction, 0.0f);
  EXPECT_LE(fraction, 1.0f);
  if (state->calls.fetch_add(1) == 0) state->cancelled_at = Clock::now();
  return 1;
}

int count_calls(void* user, float) {
  static_cast<CallbackState*>(user)->calls.fetch_add(1);
  return 0;
}

}  // namespace

TEST(CApiCancel, ProgressCallbackReturningNonZeroCancels) {
  Scene s;
  build_big_scene(s.handle);
  std::vector<float> rgba(std::size_t{big_size} * big_size * 4);
  CallbackState state;
  IllumRenderOptions options;
  illum_init_render_options(&options);
  options.progress = cancel_on_first_call;
  options.user_data = &state;
  const IllumStatus status = illum_render_image(s.handle, &options, rgba.data(), rgba.size());
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - state.cancelled_at).count();
  EXPECT_EQ(status, ILLUM_STATUS_CANCELLED) << last_error();
  EXPECT_NE(last_error().find("cancel"), std::string::npos) << last_error();
  ASSERT_GE(state.calls.load(), 1);
  EXPECT_LT(ms, cancel_bound_ms);
  std::printf("cancel from the callback took %.1f ms\n", ms);

  // The scene is still usable afterwards.
  IllumRenderOptions small;
  illum_init_render_options(&small);
  small.width = 16;
  small.height = 16;
  small.samples = 1;
  EXPECT_EQ(illum_render_image(s.handle, &small, rgba.data(), rgba.size()), ILLUM_STATUS_OK) << last_error();
}

TEST(CApiCancel, CancelFlagSetFromAnotherThreadCancels) {
  Scene s;
  build_big_scene(s.handle);
  std::vector<float> rgba(std::size_t{big_size} * big_size * 4);
  CallbackState state;
  volatile int32_t flag = 0;
  IllumRenderOptions options;
  illum_init_render_options(&options);
  options.progress = count_calls;
  options.user_data = &state;
  options.cancel_flag = &flag;

  IllumStatus status = ILLUM_STATUS_OK;
  Clock::time_point returned;
  std::thread renderer([&] {
    status = illum_render_image(s.handle, &options, rgba.data(), rgba.size());
    returned = Clock::now();
  });
  // Wait until the render is under way, then cancel from this thread.
  while (state.calls.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const Clock::time_point set_at = Clock::now();
  flag = 1;
  renderer.join();
  const double ms = std::chrono::duration<double, std::milli>(returned - set_at).count();
  EXPECT_EQ(status, ILLUM_STATUS_CANCELLED);
  EXPECT_LT(ms, cancel_bound_ms);
  std::printf("cancel from the flag took %.1f ms (render ran %d progress calls)\n", ms, state.calls.load());
}

TEST(CApiCancel, AFlagAlreadySetCancelsAtOnce) {
  Scene s;
  Grid grid(2);
  build_test_scene(s.handle, grid);
  std::vector<float> rgba(64 * 48 * 4);
  volatile int32_t flag = 1;
  IllumRenderOptions options;
  illum_init_render_options(&options);
  options.cancel_flag = &flag;
  EXPECT_EQ(illum_render_image(s.handle, &options, rgba.data(), rgba.size()), ILLUM_STATUS_CANCELLED);
}

namespace {

struct ReentryState {
  IllumScene scene = nullptr;
  IllumStatus status = ILLUM_STATUS_OK;
  std::string message;
  bool called = false;
};

int call_back_into_the_scene(void* user, float) {
  auto* state = static_cast<ReentryState*>(user);
  if (!state->called) {
    state->called = true;
    IllumSceneInfo info;
    illum_init_scene_info(&info);
    state->status = illum_get_scene_info(state->scene, &info);
    state->message = illum_get_last_error();
  }
  return 0;
}

}  // namespace

TEST(CApi, CallingTheSceneFromItsOwnProgressCallbackFailsInsteadOfDeadlocking) {
  Scene s;
  Grid grid(20);
  build_test_scene(s.handle, grid, 256, 256);
  ReentryState state;
  state.scene = s.handle;
  IllumRenderOptions options;
  illum_init_render_options(&options);
  options.progress = call_back_into_the_scene;
  options.user_data = &state;
  std::vector<float> rgba(256 * 256 * 4);
  EXPECT_EQ(illum_render_image(s.handle, &options, rgba.data(), rgba.size()), ILLUM_STATUS_OK) << last_error();
  ASSERT_TRUE(state.called);
  EXPECT_EQ(state.status, ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_NE(state.message.find("progress callback"), std::string::npos) << state.message;
  // Other scenes may be used from the callback, and this one once the render is done.
  IllumSceneInfo info;
  illum_init_scene_info(&info);
  EXPECT_EQ(illum_get_scene_info(s.handle, &info), ILLUM_STATUS_OK) << last_error();
}

// The furnace test through the C ABI: inside a closed box whose every wall
// has reflectance rho and emission E, radiosity is E / (1 - rho) everywhere,
// so every vertex the bake would read carries that value. The hierarchical
// solver's corner elements come out up to 7% high in this box (a known
// accuracy limit of the refinement at corners, filed as its own issue), so
// the bound here is 8%: what this test checks is the ABI's plumbing (each
// mesh's vertices, in order, solved on demand), the accuracy is the radiosity
// tests' business.
TEST(CApiRadiosity, VertexRadiosityOfAFurnaceIsEOverOneMinusRho) {
  IllumScene scene = nullptr;
  ASSERT_EQ(illum_new_scene(&scene), ILLUM_STATUS_OK);
  IllumMaterialDesc wall;
  illum_init_material_desc(&wall);
  wall.name = "wall";
  for (int c = 0; c < 3; ++c) {
    wall.kd[c] = 0.5f;
    wall.emission[c] = 1.0f;
  }
  uint32_t material = 0;
  ASSERT_EQ(illum_add_material(scene, &wall, &material), ILLUM_STATUS_OK);
  // A unit cube, each face wound to face inwards.
  const float p[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
  const uint32_t faces[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1}, {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 5, 6, 2}};
  for (const auto& f : faces) {
    float positions[12];
    for (int k = 0; k < 4; ++k)
      for (int c = 0; c < 3; ++c) positions[3 * k + c] = p[3 * f[k] + c];
    const uint32_t t[] = {0, 1, 2, 0, 2, 3};
    IllumMeshDesc mesh;
    illum_init_mesh_desc(&mesh);
    mesh.name = "wall";
    mesh.positions = positions;
    mesh.vertex_count = 4;
    mesh.triangles = t;
    mesh.triangle_count = 2;
    mesh.materials = &material;
    mesh.material_count = 1;
    ASSERT_EQ(illum_add_mesh(scene, &mesh, nullptr), ILLUM_STATUS_OK) << illum_get_last_error();
  }
  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  settings.method = ILLUM_METHOD_RADIOSITY;
  settings.radiosity_tolerance = 1e-5f;
  settings.radiosity_max_patch_size = 1.0f;
  ASSERT_EQ(illum_set_render_settings(scene, &settings), ILLUM_STATUS_OK);

  for (uint32_t m = 0; m < 6; ++m) {
    float rgb[12] = {};
    ASSERT_EQ(illum_get_vertex_radiosity(scene, m, rgb, 12), ILLUM_STATUS_OK) << illum_get_last_error();
    for (int i = 0; i < 12; ++i) EXPECT_NEAR(rgb[i], 2.0f, 0.16f) << "mesh " << m << " component " << i;
  }
  float rgb[12];
  EXPECT_EQ(illum_get_vertex_radiosity(scene, 6, rgb, 12), ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_NE(std::string(illum_get_last_error()).find("objects[6]: is out of range"), std::string::npos) << illum_get_last_error();
  EXPECT_EQ(illum_get_vertex_radiosity(scene, 0, rgb, 11), ILLUM_STATUS_INVALID_ARGUMENT);
  EXPECT_NE(std::string(illum_get_last_error()).find("float_count"), std::string::npos) << illum_get_last_error();
  EXPECT_EQ(illum_release_scene(scene), ILLUM_STATUS_OK);
  EXPECT_EQ(illum_get_vertex_radiosity(scene, 0, rgb, 12), ILLUM_STATUS_INVALID_HANDLE);
}

// ---- interactive sessions: edits from another thread, mesh replacement ------

namespace {

bool same_pixels(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

void set_method(IllumScene scene, int32_t method) {
  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  ASSERT_EQ(illum_get_render_settings(scene, &settings), ILLUM_STATUS_OK) << last_error();
  settings.method = method;
  settings.radiosity_max_patch_size = 0.5f;
  ASSERT_EQ(illum_set_render_settings(scene, &settings), ILLUM_STATUS_OK) << last_error();
}

const char* method_label(int32_t method) {
  return method == ILLUM_METHOD_RASTER ? "raster" : method == ILLUM_METHOD_RAYTRACE ? "raytrace" : "radiosity";
}

// A second grid, not the one build_test_scene adds: finer, turned and moved,
// its triangles alternating between two material slots.
struct OtherMesh {
  Grid grid{7};
  uint32_t materials[2] = {0, 0};
  std::vector<uint32_t> slots;
  IllumMeshDesc desc;
  explicit OtherMesh(uint32_t second_material = 0) {
    materials[1] = second_material;
    for (uint32_t t = 0; t < grid.triangle_count(); ++t) slots.push_back(t % 2);
    illum_init_mesh_desc(&desc);
    desc.name = nullptr;
    desc.positions = grid.positions.data();
    desc.vertex_count = grid.vertex_count();
    desc.triangles = grid.triangles.data();
    desc.triangle_count = grid.triangle_count();
    desc.materials = materials;
    desc.material_count = 2;
    desc.material_indices = slots.data();
    // Rotation about Z by 30 degrees, scaled by 0.8, moved a little.
    const float c = 0.8f * std::cos(30.0f * 3.14159265f / 180.0f), s = 0.8f * std::sin(30.0f * 3.14159265f / 180.0f);
    const float m[16] = {c, -s, 0, 0.2f, s, c, 0, -0.1f, 0, 0, 0.8f, 0.3f, 0, 0, 0, 1};
    std::memcpy(desc.world_from_object, m, sizeof m);
  }
};

uint32_t add_second_material(IllumScene scene) {
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "second";
  material.kd[0] = 0.1f, material.kd[1] = 0.6f, material.kd[2] = 0.8f;
  material.reflect = 0.3f;
  uint32_t index = 0;
  EXPECT_EQ(illum_add_material(scene, &material, &index), ILLUM_STATUS_OK) << last_error();
  return index;
}

using Edit = void (*)(IllumScene);

void edit_material(IllumScene scene) {
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "shiny";
  material.kd[0] = 0.2f, material.kd[1] = 0.8f, material.kd[2] = 0.3f;
  material.ks[0] = material.ks[1] = material.ks[2] = 0.3f;
  material.n = 8.0f;
  EXPECT_EQ(illum_set_material(scene, 0, &material), ILLUM_STATUS_OK) << last_error();
}

void edit_light(IllumScene scene) {
  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.position[0] = -0.8f, light.position[1] = 0.2f, light.position[2] = 1.5f;
  light.color[0] = 0.9f, light.color[1] = 0.6f, light.color[2] = 0.3f;
  EXPECT_EQ(illum_set_light(scene, 0, &light), ILLUM_STATUS_OK) << last_error();
}

// The editing thread keeps its own copy of the camera (illum_get_camera
// would wait for the render in flight): build_big_scene's.
IllumCameraDesc big_scene_camera() {
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  std::memcpy(camera.world_from_camera, identity, sizeof identity);
  camera.world_from_camera[11] = 3.0f;
  camera.width = camera.height = big_size;
  camera.fov_y = 45.0f;
  return camera;
}

void edit_camera(IllumScene scene) {
  IllumCameraDesc camera = big_scene_camera();
  camera.world_from_camera[3] = 0.3f;
  camera.world_from_camera[7] = -0.2f;
  EXPECT_EQ(illum_set_camera(scene, &camera), ILLUM_STATUS_OK) << last_error();
}

void edit_resolution(IllumScene scene) {
  IllumCameraDesc camera = big_scene_camera();
  camera.width = big_size * 3 / 4;
  camera.height = big_size / 2;
  EXPECT_EQ(illum_set_camera(scene, &camera), ILLUM_STATUS_OK) << last_error();
}

void edit_transform(IllumScene scene) {
  float m[16];
  std::memcpy(m, identity, sizeof m);
  m[3] = -0.3f;
  m[11] = 0.5f;
  EXPECT_EQ(illum_set_mesh_transform(scene, 0, m), ILLUM_STATUS_OK) << last_error();
}

void edit_mesh(IllumScene scene) {
  const OtherMesh other;
  EXPECT_EQ(illum_set_mesh(scene, 0, &other.desc), ILLUM_STATUS_OK) << last_error();
}

struct InterruptCase {
  const char* name;
  int32_t method;
  Edit edit;
};

class CApiSessionInterrupt : public ::testing::TestWithParam<InterruptCase> {};

// The render in flight returns CANCELLED soon after the edit is called (the
// edit returns once it has applied), and the next render is exactly the
// image a fresh handle with the edit gives: nothing the interrupted render
// half-built is kept.
TEST_P(CApiSessionInterrupt, EditFromAnotherThreadCancelsRenderInFlight) {
  const InterruptCase c = GetParam();
  Scene s;
  build_big_scene(s.handle);
  set_method(s.handle, c.method);
  std::vector<float> rgba(std::size_t{big_size} * big_size * 4);
  CallbackState state;
  IllumRenderOptions options;
  illum_init_render_options(&options);
  options.progress = count_calls;
  options.user_data = &state;

  IllumStatus status = ILLUM_STATUS_OK;
  std::string message;
  Clock::time_point returned;
  std::thread renderer([&] {
    status = illum_render_image(s.handle, &options, rgba.data(), rgba.size());
    returned = Clock::now();
    message = last_error();
  });
  while (state.calls.load() < 3) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const Clock::time_point edit_at = Clock::now();
  c.edit(s.handle);
  const Clock::time_point edited_at = Clock::now();
  renderer.join();
  ASSERT_EQ(status, ILLUM_STATUS_CANCELLED) << "the render finished before the edit could interrupt it";
  EXPECT_NE(message.find("illum_render_image"), std::string::npos) << message;
  EXPECT_NE(message.find("an edit"), std::string::npos) << message;
  const double stop_ms = std::chrono::duration<double, std::milli>(returned - edit_at).count();
  const double edit_ms = std::chrono::duration<double, std::milli>(edited_at - edit_at).count();
  EXPECT_LT(stop_ms, cancel_bound_ms);
  EXPECT_LT(edit_ms, cancel_bound_ms);
  std::printf("%s: the render stopped %.1f ms after the edit was called; the edit returned after %.1f ms\n",
              c.name, stop_ms, edit_ms);

  const std::vector<float> after = render(s.handle);
  Scene fresh;
  build_big_scene(fresh.handle);
  set_method(fresh.handle, c.method);
  c.edit(fresh.handle);
  EXPECT_TRUE(same_pixels(after, render(fresh.handle))) << "the render after the edit differs from a fresh one";
}

INSTANTIATE_TEST_SUITE_P(
    CApiSession, CApiSessionInterrupt,
    ::testing::Values(InterruptCase{"material_raster", ILLUM_METHOD_RASTER, edit_material},
                      InterruptCase{"material_raytrace", ILLUM_METHOD_RAYTRACE, edit_material},
                      InterruptCase{"light_raster", ILLUM_METHOD_RASTER, edit_light},
                      InterruptCase{"camera_raytrace", ILLUM_METHOD_RAYTRACE, edit_camera},
                      InterruptCase{"resolution_raster", ILLUM_METHOD_RASTER, edit_resolution},
                      InterruptCase{"transform_raster", ILLUM_METHOD_RASTER, edit_transform},
                      InterruptCase{"mesh_raytrace", ILLUM_METHOD_RAYTRACE, edit_mesh}),
    [](const auto& info) { return std::string(info.param.name); });

class CApiSessionStream : public ::testing::TestWithParam<int32_t> {};

// A viewport's pattern: one thread renders again and again while another
// streams edits (a light toggled between two states). Every render that
// returns OK is exactly one of the two states' fresh images; the rest are
// CANCELLED.
TEST_P(CApiSessionStream, RendersDuringStreamingEditsAreNeverTorn) {
  const int32_t method = GetParam();
  const bool radiosity = method == ILLUM_METHOD_RADIOSITY;
  const Grid grid(radiosity ? 4 : 30);
  const uint32_t size = radiosity ? 64 : 160;
  auto light_state = [](IllumScene scene, int which) {
    IllumLightDesc light;
    illum_init_light_desc(&light);
    light.position[0] = which ? -0.6f : 0.5f, light.position[1] = 1.0f, light.position[2] = 2.0f;
    light.color[0] = which ? 0.4f : 1.0f;
    EXPECT_EQ(illum_set_light(scene, 0, &light), ILLUM_STATUS_OK) << last_error();
  };
  std::vector<float> expected[2];
  for (int which = 0; which < 2; ++which) {
    Scene fresh;
    build_test_scene(fresh.handle, grid, size, size);
    set_method(fresh.handle, method);
    light_state(fresh.handle, which);
    expected[which] = render(fresh.handle);
  }
  ASSERT_FALSE(same_pixels(expected[0], expected[1]));

  Scene s;
  build_test_scene(s.handle, grid, size, size);
  set_method(s.handle, method);
  light_state(s.handle, 0);
  std::atomic<bool> editing{true};
  int ok = 0, cancelled = 0, torn = 0, other = 0;
  std::string other_message;
  std::thread renderer([&] {
    std::vector<float> rgba(std::size_t{size} * size * 4);
    // At least a few renders once the edits are over, so the last state shows.
    for (int after = 0; after < 3;) {
      if (!editing.load()) ++after;
      const IllumStatus status = illum_render_image(s.handle, nullptr, rgba.data(), rgba.size());
      if (status == ILLUM_STATUS_OK) {
        ++ok;
        if (!same_pixels(rgba, expected[0]) && !same_pixels(rgba, expected[1])) ++torn;
      } else if (status == ILLUM_STATUS_CANCELLED) {
        ++cancelled;
      } else {
        ++other;
        other_message = last_error();
      }
    }
  });
  const int edits = 40;
  double longest_edit_ms = 0.0;
  for (int i = 1; i <= edits; ++i) {
    const Clock::time_point t0 = Clock::now();
    light_state(s.handle, i % 2);
    longest_edit_ms = std::max(longest_edit_ms, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    std::this_thread::sleep_for(std::chrono::milliseconds(3 + i % 7));
  }
  editing = false;
  renderer.join();
  EXPECT_EQ(torn, 0) << torn << " of " << ok << " finished renders mixed the two states";
  EXPECT_EQ(other, 0) << other_message;
  EXPECT_GE(ok, 3);
  // A render never starts only to be cancelled by an edit already waiting,
  // so each edit cancels at most the one render in flight.
  EXPECT_LE(cancelled, edits);
  EXPECT_LT(longest_edit_ms, cancel_bound_ms);
  std::printf("%s: %d renders finished (none torn), %d cancelled by %d edits; the longest edit took %.1f ms\n",
              method_label(method), ok, cancelled, edits, longest_edit_ms);
  EXPECT_TRUE(same_pixels(render(s.handle), expected[edits % 2]));
}

INSTANTIATE_TEST_SUITE_P(CApiSession, CApiSessionStream,
                         ::testing::Values(ILLUM_METHOD_RASTER, ILLUM_METHOD_RAYTRACE, ILLUM_METHOD_RADIOSITY),
                         [](const auto& info) { return std::string(method_label(info.param)); });

class CApiSetMesh : public ::testing::TestWithParam<int32_t> {};

// illum_set_mesh on a scene that has rendered (its caches built) gives the
// image of a fresh scene whose mesh was added as the new one from the start.
TEST_P(CApiSetMesh, GivesTheImageOfAFreshSceneBuiltWithTheNewMesh) {
  const int32_t method = GetParam();
  const Grid grid(method == ILLUM_METHOD_RADIOSITY ? 3 : 12);
  Scene s;
  build_test_scene(s.handle, grid);
  const uint32_t second = add_second_material(s.handle);
  set_method(s.handle, method);
  const std::vector<float> before = render(s.handle);

  const OtherMesh other(second);
  ASSERT_EQ(illum_set_mesh(s.handle, 0, &other.desc), ILLUM_STATUS_OK) << last_error();
  const std::vector<float> edited = render(s.handle);

  // The fresh scene: the same camera, world, materials and light, and the
  // new mesh added as mesh 0 (named, as illum_add_mesh requires).
  Scene fresh;
  build_test_stage(fresh.handle, 64, 48);
  ASSERT_EQ(add_second_material(fresh.handle), second);
  IllumMeshDesc named = other.desc;
  named.name = "grid";
  ASSERT_EQ(illum_add_mesh(fresh.handle, &named, nullptr), ILLUM_STATUS_OK) << last_error();
  set_method(fresh.handle, method);
  EXPECT_TRUE(same_pixels(edited, render(fresh.handle))) << "the edited scene differs from a fresh one";
  EXPECT_FALSE(same_pixels(edited, before)) << "the new mesh did not show";

  // desc.name NULL kept the mesh's name.
  const fs::path file = scratch(std::string("set_mesh_") + method_label(method)) / "scene.json";
  ASSERT_EQ(illum_save_scene(s.handle, file.c_str(), 0), ILLUM_STATUS_OK) << last_error();
  std::ifstream in(file);
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"grid\""), std::string::npos) << "the mesh lost its name";

  IllumSceneInfo info;
  illum_init_scene_info(&info);
  ASSERT_EQ(illum_get_scene_info(s.handle, &info), ILLUM_STATUS_OK) << last_error();
  EXPECT_EQ(info.object_count, 1u);
  EXPECT_EQ(info.vertex_count, other.grid.vertex_count());
  EXPECT_EQ(info.triangle_count, other.grid.triangle_count());
}

// Each bad input is INVALID_ARGUMENT naming the field, and leaves the scene
// as it was.
TEST(CApiSession, SetMeshBadInputsNameTheField) {
  Scene s;
  const Grid grid(4);
  build_test_scene(s.handle, grid);
  const std::vector<float> before = render(s.handle);

  OtherMesh other;
  EXPECT_ERROR(illum_set_mesh(s.handle, 1, &other.desc), ILLUM_STATUS_INVALID_ARGUMENT, "illum_set_mesh",
               "objects[1]", "out of range");
  EXPECT_ERROR(illum_set_mesh(s.handle, 0, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, "illum_set_mesh", "desc",
               "NULL");
  {
    IllumMeshDesc small = other.desc;
    small.struct_size = sizeof(IllumMeshDesc) - 4;
    EXPECT_ERROR(illum_set_mesh(s.handle, 0, &small), ILLUM_STATUS_INVALID_ARGUMENT, "desc.struct_size",
                 "IllumMeshDesc", "illum_init_mesh_desc");
  }
  {
    std::vector<uint32_t> triangles = other.grid.triangles;
    triangles[7] = other.grid.vertex_count();
    IllumMeshDesc bad = other.desc;
    bad.triangles = triangles.data();
    EXPECT_ERROR(illum_set_mesh(s.handle, 0, &bad), ILLUM_STATUS_INVALID_ARGUMENT, "objects[0].mesh.triangles[7]",
                 "out of range");
  }
  {
    std::vector<float> positions = other.grid.positions;
    positions[5] = std::numeric_limits<float>::quiet_NaN();
    IllumMeshDesc bad = other.desc;
    bad.positions = positions.data();
    EXPECT_ERROR(illum_set_mesh(s.handle, 0, &bad), ILLUM_STATUS_INVALID_ARGUMENT, "objects[0].mesh.positions[5]",
                 "not a finite number (nan)");
  }
  {
    IllumMeshDesc bad = other.desc;
    const uint32_t missing[2] = {0, 4};
    bad.materials = missing;
    EXPECT_ERROR(illum_set_mesh(s.handle, 0, &bad), ILLUM_STATUS_INVALID_ARGUMENT, "objects[0].materials[1]",
                 "material index 4 is out of range");
  }
  {
    IllumMeshDesc bad = other.desc;
    bad.world_from_object[6] = std::numeric_limits<float>::infinity();
    EXPECT_ERROR(illum_set_mesh(s.handle, 0, &bad), ILLUM_STATUS_INVALID_ARGUMENT, "desc.world_from_object[6]");
  }
  EXPECT_ERROR(illum_set_mesh(nullptr, 0, &other.desc), ILLUM_STATUS_INVALID_HANDLE, "illum_set_mesh");
  EXPECT_TRUE(same_pixels(render(s.handle), before)) << "a refused illum_set_mesh changed the scene";
}

INSTANTIATE_TEST_SUITE_P(CApiSession, CApiSetMesh,
                         ::testing::Values(ILLUM_METHOD_RASTER, ILLUM_METHOD_RAYTRACE, ILLUM_METHOD_RADIOSITY),
                         [](const auto& info) { return std::string(method_label(info.param)); });

}  // namespace
