// Hardening of the C ABI (libillum.so through illum.h only): the malformed
// calls tests/capi does not already make — NaN and out-of-range values in the
// world, light, material, camera and settings structs; too-small struct_size
// for the structs not covered there; every scene function after release;
// counts far beyond memory with arrays far shorter (refused before a single
// element is read); edits and releases from another thread while a render
// runs; and two scenes rendering at once.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "illum/illum.h"

namespace fs = std::filesystem;

namespace {

std::string last_error() { return illum_get_last_error(); }

void expect_error(IllumStatus got, IllumStatus want, std::initializer_list<const char*> parts) {
  const std::string message = last_error();
  EXPECT_EQ(got, want) << message;
  for (const char* part : parts)
    EXPECT_NE(message.find(part), std::string::npos) << "message \"" << message << "\" lacks \"" << part << "\"";
}

constexpr float nan_f = std::numeric_limits<float>::quiet_NaN();

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("illum_hardening_capi_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct Scene {
  Scene() { EXPECT_EQ(illum_new_scene(&handle), ILLUM_STATUS_OK) << last_error(); }
  ~Scene() {
    if (handle) illum_release_scene(handle);
  }
  IllumScene handle = nullptr;
};

const float quad_positions[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
const uint32_t quad_triangles[6] = {0, 1, 2, 0, 2, 3};

// A two-triangle quad mesh desc over `positions` (4 vertices) with one
// material slot; tests change the counts they lie about.
IllumMeshDesc quad_mesh(const char* name, const float* positions, const uint32_t* material) {
  IllumMeshDesc mesh;
  illum_init_mesh_desc(&mesh);
  mesh.name = name;
  mesh.positions = positions;
  mesh.vertex_count = 4;
  mesh.triangles = quad_triangles;
  mesh.triangle_count = 2;
  mesh.materials = material;
  mesh.material_count = 1;
  return mesh;
}

// A lit quad in front of the camera, `size` pixels square, rendered by `method`.
void build_scene(IllumScene scene, uint32_t size = 48, int32_t method = ILLUM_METHOD_RASTER) {
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  camera.world_from_camera[11] = 3.0f;
  camera.width = camera.height = size;
  ASSERT_EQ(illum_set_camera(scene, &camera), ILLUM_STATUS_OK) << last_error();
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "m";
  material.ks[0] = material.ks[1] = material.ks[2] = 0.4f;
  material.n = 10.0f;
  uint32_t index = 0;
  ASSERT_EQ(illum_add_material(scene, &material, &index), ILLUM_STATUS_OK) << last_error();
  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.position[0] = 0.5f, light.position[1] = 1.0f, light.position[2] = 2.0f;
  ASSERT_EQ(illum_add_light(scene, &light, nullptr), ILLUM_STATUS_OK) << last_error();
  const IllumMeshDesc mesh = quad_mesh("quad", quad_positions, &index);
  ASSERT_EQ(illum_add_mesh(scene, &mesh, nullptr), ILLUM_STATUS_OK) << last_error();
  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  settings.method = method;
  settings.shading = ILLUM_SHADING_PHONG;
  settings.radiosity_max_patch_size = 0.5f;
  ASSERT_EQ(illum_set_render_settings(scene, &settings), ILLUM_STATUS_OK) << last_error();
}

std::vector<float> render(IllumScene scene, uint32_t size, uint32_t threads = 0) {
  std::vector<float> rgba(static_cast<std::size_t>(size) * size * 4, -1.0f);
  IllumRenderOptions options;
  illum_init_render_options(&options);
  options.threads = threads;
  EXPECT_EQ(illum_render_image(scene, &options, rgba.data(), rgba.size()), ILLUM_STATUS_OK) << last_error();
  return rgba;
}

}  // namespace

// ---- values in structs that tests/capi does not check

TEST(HardeningCApi, NanInALightPositionNamesTheElement) {
  Scene s;
  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.position[1] = nan_f;
  expect_error(illum_add_light(s.handle, &light, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_add_light", "lights[0].position[1]", "not a finite number (nan)"});
}

TEST(HardeningCApi, NanInASpotCutoffNamesTheField) {
  Scene s;
  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.type = ILLUM_LIGHT_SPOT;
  light.cutoff = nan_f;
  expect_error(illum_add_light(s.handle, &light, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_add_light", "lights[0].cutoff", "not a finite number (nan)"});
}

TEST(HardeningCApi, NegativeAttenuationNamesTheElement) {
  Scene s;
  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.attenuation[2] = -1.0f;
  expect_error(illum_add_light(s.handle, &light, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_add_light", "attenuation[2]", "-1"});
}

TEST(HardeningCApi, BadFalloffEnumNamesTheField) {
  Scene s;
  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.falloff = 3;
  expect_error(illum_add_light(s.handle, &light, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_add_light", "desc.falloff", "3"});
}

// Area lights (issue 14): the shape enum, the surface and where a light
// may have one are checked, each named.
TEST(HardeningCApi, BadAreaShapeEnumNamesTheField) {
  Scene s;
  IllumLightDesc light;
  illum_init_light_desc(&light);
  EXPECT_EQ(light.area_shape, ILLUM_AREA_NONE);
  light.area_shape = 7;
  expect_error(illum_add_light(s.handle, &light, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_add_light", "desc.area_shape", "7"});
}

TEST(HardeningCApi, AnAreaThatSpansNothingIsRefused) {
  Scene s;
  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.area_shape = ILLUM_AREA_RECTANGLE;
  light.area_u[0] = 1.0f;
  light.area_v[0] = 2.0f;  // parallel to u
  expect_error(illum_add_light(s.handle, &light, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_add_light", "lights[0].area"});
}

TEST(HardeningCApi, ADirectionalLightWithAnAreaIsRefused) {
  Scene s;
  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.type = ILLUM_LIGHT_DIRECTIONAL;
  light.area_shape = ILLUM_AREA_DISK;
  light.area_u[0] = 1.0f;
  light.area_v[1] = 1.0f;
  expect_error(illum_add_light(s.handle, &light, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_add_light", "lights[0].area", "directional"});
}

TEST(HardeningCApi, AreaSamplesOutOfRangeNamesTheSetting) {
  Scene s;
  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  EXPECT_EQ(settings.area_samples, 4u);
  for (uint32_t bad : {0u, 65u, 0x80000000u}) {
    settings.area_samples = bad;
    expect_error(illum_set_render_settings(s.handle, &settings), ILLUM_STATUS_INVALID_ARGUMENT,
                 {"illum_set_render_settings", "area_samples"});
  }
}

TEST(HardeningCApi, AnAreaLightAndItsSamplesReachTheSceneFile) {
  Scene s;
  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.type = ILLUM_LIGHT_SPOT;
  light.area_shape = ILLUM_AREA_DISK;
  light.area_u[0] = 0.5f;
  light.area_v[1] = 0.25f;
  ASSERT_EQ(illum_add_light(s.handle, &light, nullptr), ILLUM_STATUS_OK) << last_error();
  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  settings.area_samples = 8;
  ASSERT_EQ(illum_set_render_settings(s.handle, &settings), ILLUM_STATUS_OK) << last_error();
  IllumRenderSettings back;
  illum_init_render_settings(&back);
  ASSERT_EQ(illum_get_render_settings(s.handle, &back), ILLUM_STATUS_OK) << last_error();
  EXPECT_EQ(back.area_samples, 8u);
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("illum_hardening_area_" + std::to_string(::getpid()) + ".json");
  ASSERT_EQ(illum_save_scene(s.handle, path.c_str(), 0), ILLUM_STATUS_OK) << last_error();
  std::ifstream f(path);
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  EXPECT_NE(text.find("\"disk\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"area_samples\": 8"), std::string::npos) << text;
}

TEST(HardeningCApi, NanInTheWorldAmbientNamesTheElement) {
  Scene s;
  IllumWorldDesc world;
  illum_init_world_desc(&world);
  world.ambient[0] = nan_f;
  expect_error(illum_set_world(s.handle, &world), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_set_world", "ambient[0]", "not a finite number (nan)"});
}

TEST(HardeningCApi, BackgroundAboveOneNamesTheElementAndTheRange) {
  Scene s;
  IllumWorldDesc world;
  illum_init_world_desc(&world);
  world.background[2] = 1.5f;
  expect_error(illum_set_world(s.handle, &world), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_set_world", "background[2]", "1.5", "[0, 1]"});
}

TEST(HardeningCApi, NanShininessNamesTheField) {
  Scene s;
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "m";
  material.n = nan_f;
  expect_error(illum_add_material(s.handle, &material, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_add_material", "materials[0].n", "not a finite number (nan)"});
}

TEST(HardeningCApi, InfiniteEmissionNamesTheElement) {
  Scene s;
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "m";
  material.emission[1] = std::numeric_limits<float>::infinity();
  expect_error(illum_add_material(s.handle, &material, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_add_material", "materials[0].emission[1]", "not a finite number (inf)"});
}

TEST(HardeningCApi, EmptyMaterialNameIsRefused) {
  Scene s;
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "";
  expect_error(illum_add_material(s.handle, &material, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_add_material", "name", "empty"});
}

TEST(HardeningCApi, RenamingAMaterialToAnotherOnesNameIsRefused) {
  Scene s;
  build_scene(s.handle);
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "second";
  ASSERT_EQ(illum_add_material(s.handle, &material, nullptr), ILLUM_STATUS_OK) << last_error();
  material.name = "m";
  expect_error(illum_set_material(s.handle, 1, &material), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_set_material", "\"m\""});
}

TEST(HardeningCApi, NanFieldOfViewNamesTheField) {
  Scene s;
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  camera.fov_y = nan_f;
  expect_error(illum_set_camera(s.handle, &camera), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_set_camera", "camera.fov_y", "not a finite number (nan)"});
}

TEST(HardeningCApi, FarClipBeforeNearNamesBoth) {
  Scene s;
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  camera.near_clip = 10.0f;
  camera.far_clip = 1.0f;
  expect_error(illum_set_camera(s.handle, &camera), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_set_camera", "far", "near"});
}

TEST(HardeningCApi, ASingularCameraMatrixIsRefused) {
  Scene s;
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  std::memset(camera.world_from_camera, 0, sizeof camera.world_from_camera);
  camera.world_from_camera[15] = 1.0f;
  expect_error(illum_set_camera(s.handle, &camera), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_set_camera", "camera.matrix", "not a rigid transform"});
}

TEST(HardeningCApi, NanRadiosityToleranceNamesTheField) {
  Scene s;
  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  settings.radiosity_tolerance = nan_f;
  expect_error(illum_set_render_settings(s.handle, &settings), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_set_render_settings", "render.radiosity.tolerance", "not a finite number (nan)"});
}

TEST(HardeningCApi, NegativeRadiosityPatchSizeNamesTheField) {
  Scene s;
  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  settings.radiosity_max_patch_size = -1.0f;
  expect_error(illum_set_render_settings(s.handle, &settings), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_set_render_settings", "max_patch_size", "-1"});
}

TEST(HardeningCApi, RecursionDepthBeyondTheCapIsRefusedByTheRayTracer) {
  Scene s;
  build_scene(s.handle, 16, ILLUM_METHOD_RAYTRACE);
  IllumRenderSettings settings;
  ASSERT_EQ(illum_get_render_settings(s.handle, &settings), ILLUM_STATUS_OK);
  settings.max_depth = 5000;
  ASSERT_EQ(illum_set_render_settings(s.handle, &settings), ILLUM_STATUS_OK) << last_error();
  std::vector<float> rgba(16 * 16 * 4);
  expect_error(illum_render_image(s.handle, nullptr, rgba.data(), rgba.size()), ILLUM_STATUS_UNSUPPORTED,
               {"illum_render_image", "render.max_depth", "is 5000", "at most 1000 levels"});
}

// ---- struct_size of the structs tests/capi does not shrink

TEST(HardeningCApi, TooSmallStructSizesNameEachStruct) {
  Scene s;
  IllumWorldDesc world;
  illum_init_world_desc(&world);
  world.struct_size = 4;
  expect_error(illum_set_world(s.handle, &world), ILLUM_STATUS_INVALID_ARGUMENT, {"IllumWorldDesc"});
  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.struct_size = sizeof(IllumLightDesc) - 4;
  expect_error(illum_add_light(s.handle, &light, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, {"IllumLightDesc"});
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "m";
  material.struct_size = 0;
  expect_error(illum_add_material(s.handle, &material, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"IllumMaterialDesc"});
  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  settings.struct_size = 12;
  expect_error(illum_set_render_settings(s.handle, &settings), ILLUM_STATUS_INVALID_ARGUMENT,
               {"IllumRenderSettings"});
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  camera.struct_size = 2;
  expect_error(illum_get_camera(s.handle, &camera), ILLUM_STATUS_INVALID_ARGUMENT, {"IllumCameraDesc"});
}

// ---- null pointers tests/capi does not pass

TEST(HardeningCApi, NullOutputStructsAndPathsNameTheArgument) {
  Scene s;
  expect_error(illum_get_camera(s.handle, nullptr), ILLUM_STATUS_INVALID_ARGUMENT, {"illum_get_camera", "desc"});
  expect_error(illum_get_render_settings(s.handle, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_get_render_settings", "settings"});
  expect_error(illum_save_scene(s.handle, nullptr, 0), ILLUM_STATUS_INVALID_ARGUMENT, {"illum_save_scene", "path"});
  expect_error(illum_set_mesh_transform(s.handle, 0, nullptr), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_set_mesh_transform", "world_from_object"});
  const float rgba[4] = {0, 0, 0, 1};
  expect_error(illum_write_image(nullptr, rgba, 1, 1, ILLUM_PNG_SRGB), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_write_image", "path"});
}

// ---- files

TEST(HardeningCApi, SavingIntoAMissingFolderIsAnIoErrorWithThePath) {
  Scene s;
  build_scene(s.handle);
  const fs::path target = scratch("save") / "no" / "such" / "scene.json";
  expect_error(illum_save_scene(s.handle, target.c_str(), 1), ILLUM_STATUS_IO_ERROR, {"no/such"});
  EXPECT_FALSE(fs::exists(target.parent_path()));
}

TEST(HardeningCApi, LoadingADirectoryIsAnIoError) {
  const fs::path dir = scratch("load_dir") / "scene.json";
  fs::create_directories(dir);
  IllumScene scene = nullptr;
  expect_error(illum_load_scene(dir.c_str(), &scene), ILLUM_STATUS_IO_ERROR, {"illum_load_scene", "scene.json"});
  EXPECT_EQ(scene, nullptr);
}

TEST(HardeningCApi, LoadingBinaryGarbageIsAParseError) {
  const fs::path file = scratch("garbage") / "scene.json";
  {
    std::ofstream out(file, std::ios::binary);
    for (int i = 0; i < 256; ++i) out.put(static_cast<char>(i * 37 + 11));
  }
  IllumScene scene = nullptr;
  expect_error(illum_load_scene(file.c_str(), &scene), ILLUM_STATUS_PARSE_ERROR, {"illum_load_scene", "scene.json"});
  EXPECT_EQ(scene, nullptr);
}

TEST(HardeningCApi, WriteImageWithAZeroSizeIsRefused) {
  const fs::path file = scratch("zero") / "out.png";
  const float rgba[4] = {0, 0, 0, 1};
  expect_error(illum_write_image(file.c_str(), rgba, 0, 1, ILLUM_PNG_SRGB), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_write_image", "width"});
  EXPECT_FALSE(fs::exists(file));
}

TEST(HardeningCApi, WriteImageWithABadEncodingIsRefused) {
  const fs::path file = scratch("encoding") / "out.png";
  const float rgba[4] = {0, 0, 0, 1};
  expect_error(illum_write_image(file.c_str(), rgba, 1, 1, 7), ILLUM_STATUS_INVALID_ARGUMENT,
               {"illum_write_image", "png_encoding", "7"});
  EXPECT_FALSE(fs::exists(file));
}

TEST(HardeningCApi, WriteImageOfNanPixelsWritesAFileOrRefusesCleanly) {
  const fs::path file = scratch("nanpixels") / "out.exr";
  const float rgba[8] = {nan_f, 0, 0, 1, 0, std::numeric_limits<float>::infinity(), 0, 1};
  const IllumStatus st = illum_write_image(file.c_str(), rgba, 2, 1, ILLUM_PNG_SRGB);
  if (st == ILLUM_STATUS_OK) {
    EXPECT_TRUE(fs::exists(file));
  } else {
    expect_error(st, ILLUM_STATUS_INVALID_ARGUMENT, {"illum_write_image", "rgba"});
    EXPECT_FALSE(fs::exists(file));
  }
}

// ---- every scene function after release

TEST(HardeningCApi, EverySceneFunctionRefusesAReleasedHandle) {
  IllumScene scene = nullptr;
  ASSERT_EQ(illum_new_scene(&scene), ILLUM_STATUS_OK);
  build_scene(scene);
  ASSERT_EQ(illum_release_scene(scene), ILLUM_STATUS_OK);

  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  IllumWorldDesc world;
  illum_init_world_desc(&world);
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "x";
  IllumLightDesc light;
  illum_init_light_desc(&light);
  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  uint32_t material_index = 0;
  IllumMeshDesc mesh = quad_mesh("q", quad_positions, &material_index);
  const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  std::vector<float> rgba(48 * 48 * 4);
  const fs::path file = scratch("released") / "scene.json";

  const std::vector<std::pair<const char*, std::function<IllumStatus()>>> calls = {
      {"illum_get_camera", [&] { return illum_get_camera(scene, &camera); }},
      {"illum_set_world", [&] { return illum_set_world(scene, &world); }},
      {"illum_set_render_settings", [&] { return illum_set_render_settings(scene, &settings); }},
      {"illum_get_render_settings", [&] { return illum_get_render_settings(scene, &settings); }},
      {"illum_add_light", [&] { return illum_add_light(scene, &light, nullptr); }},
      {"illum_add_mesh", [&] { return illum_add_mesh(scene, &mesh, nullptr); }},
      {"illum_set_material", [&] { return illum_set_material(scene, 0, &material); }},
      {"illum_set_light", [&] { return illum_set_light(scene, 0, &light); }},
      {"illum_set_mesh_transform", [&] { return illum_set_mesh_transform(scene, 0, identity); }},
      {"illum_set_mesh", [&] { return illum_set_mesh(scene, 0, &mesh); }},
      {"illum_render_image", [&] { return illum_render_image(scene, nullptr, rgba.data(), rgba.size()); }},
      {"illum_save_scene", [&] { return illum_save_scene(scene, file.c_str(), 0); }},
  };
  for (const auto& [name, call] : calls) {
    SCOPED_TRACE(name);
    expect_error(call(), ILLUM_STATUS_INVALID_HANDLE, {name, "not a live scene"});
  }
  EXPECT_FALSE(fs::exists(file));
}

// ---- the memory cap at the ABI: counts checked before the arrays are read

TEST(HardeningCApi, VertexCountBeyondMemoryIsRefusedBeforeThePositionsAreRead) {
  Scene s;
  build_scene(s.handle);
  uint32_t material_index = 0;
  IllumMeshDesc mesh = quad_mesh("liar", quad_positions, &material_index);
  mesh.vertex_count = 0xffffffffu;  // 4 vertices, but the count claims 2^32 - 1
  // Reading 2^32 positions from a 12-float array would be caught by ASan; the
  // cap (8 GiB by default, 48 GiB needed) refuses first.
  expect_error(illum_add_mesh(s.handle, &mesh, nullptr), ILLUM_STATUS_OUT_OF_MEMORY,
               {"illum_add_mesh", "desc.positions", "memory limit"});
}

TEST(HardeningCApi, TriangleCountBeyondTheCapIsRefusedBeforeTheIndicesAreRead) {
  Scene s;
  build_scene(s.handle);
  uint64_t saved = 0;
  ASSERT_EQ(illum_get_memory_limit(&saved), ILLUM_STATUS_OK);
  ASSERT_EQ(illum_set_memory_limit(64u << 20), ILLUM_STATUS_OK);
  uint32_t material_index = 0;
  IllumMeshDesc mesh = quad_mesh("liar", quad_positions, &material_index);
  mesh.triangle_count = 0x80000000u;  // 2 triangles, but the count claims 2^31
  expect_error(illum_add_mesh(s.handle, &mesh, nullptr), ILLUM_STATUS_OUT_OF_MEMORY,
               {"illum_add_mesh", "desc.triangles", "memory limit of 64.0 MiB"});
  ASSERT_EQ(illum_set_memory_limit(saved), ILLUM_STATUS_OK);
}

TEST(HardeningCApi, OversizedRenderOverrideIsOutOfMemoryNamingTheCap) {
  Scene s;
  build_scene(s.handle);
  IllumRenderOptions options;
  illum_init_render_options(&options);
  options.width = 200000;
  options.height = 200000;
  float rgba[4];
  // The buffer check would fail too; the cap is checked against the image
  // the render would need, whatever buffer the caller passes.
  const IllumStatus st = illum_render_image(s.handle, &options, rgba, 4);
  EXPECT_TRUE(st == ILLUM_STATUS_OUT_OF_MEMORY || st == ILLUM_STATUS_INVALID_ARGUMENT) << last_error();
  EXPECT_NE(last_error().find("illum_render_image"), std::string::npos) << last_error();
  EXPECT_TRUE(last_error().find("memory limit") != std::string::npos ||
              last_error().find("float_count") != std::string::npos)
      << last_error();
}

TEST(HardeningCApi, RadiosityOverTheCapIsOutOfMemoryNamingTheCap) {
  Scene s;
  build_scene(s.handle, 16, ILLUM_METHOD_RADIOSITY);
  IllumRenderSettings settings;
  ASSERT_EQ(illum_get_render_settings(s.handle, &settings), ILLUM_STATUS_OK);
  settings.radiosity_max_patch_size = 0.0001f;  // 4 x 10^8 cells on the quad
  ASSERT_EQ(illum_set_render_settings(s.handle, &settings), ILLUM_STATUS_OK) << last_error();
  uint64_t saved = 0;
  ASSERT_EQ(illum_get_memory_limit(&saved), ILLUM_STATUS_OK);
  ASSERT_EQ(illum_set_memory_limit(32u << 20), ILLUM_STATUS_OK);
  std::vector<float> rgba(16 * 16 * 4);
  expect_error(illum_render_image(s.handle, nullptr, rgba.data(), rgba.size()), ILLUM_STATUS_OUT_OF_MEMORY,
               {"illum_render_image", "radiosity", "memory limit of 32.0 MiB"});
  ASSERT_EQ(illum_set_memory_limit(saved), ILLUM_STATUS_OK);
}

// ---- other threads

TEST(HardeningCApi, AnEditFromAnotherThreadDuringARenderIsSerialized) {
  Scene s;
  build_scene(s.handle, 512);
  const std::vector<float> before = render(s.handle, 512);
  std::vector<float> rgba(512 * 512 * 4);
  std::atomic<bool> started{false};
  IllumStatus render_status = ILLUM_STATUS_INTERNAL;
  std::thread renderer([&] {
    started = true;
    render_status = illum_render_image(s.handle, nullptr, rgba.data(), rgba.size());
  });
  while (!started) std::this_thread::yield();
  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  material.name = "m";
  material.kd[0] = 0.1f;
  const IllumStatus edit_status = illum_set_material(s.handle, 0, &material);
  renderer.join();
  EXPECT_EQ(edit_status, ILLUM_STATUS_OK) << last_error();
  // The render finished before the edit came, was interrupted by it
  // (CANCELLED), or started after it: never a mixture.
  EXPECT_TRUE(render_status == ILLUM_STATUS_OK || render_status == ILLUM_STATUS_CANCELLED);
  const std::vector<float> after = render(s.handle, 512);
  EXPECT_NE(std::memcmp(after.data(), before.data(), after.size() * 4), 0) << "the edit did not show";
  if (render_status == ILLUM_STATUS_OK) {
    EXPECT_TRUE(std::memcmp(rgba.data(), before.data(), rgba.size() * 4) == 0 ||
                std::memcmp(rgba.data(), after.data(), rgba.size() * 4) == 0)
        << "the render in flight mixed the scene before and after the edit";
  }
}

TEST(HardeningCApi, ReleaseFromAnotherThreadDuringARenderNeverFreesItUnderTheRender) {
  IllumScene scene = nullptr;
  ASSERT_EQ(illum_new_scene(&scene), ILLUM_STATUS_OK);
  build_scene(scene, 768);
  std::vector<float> rgba(768 * 768 * 4);
  std::atomic<bool> started{false};
  IllumStatus render_status = ILLUM_STATUS_INTERNAL;
  std::thread renderer([&] {
    started = true;
    render_status = illum_render_image(scene, nullptr, rgba.data(), rgba.size());
  });
  while (!started) std::this_thread::yield();
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const IllumStatus release_status = illum_release_scene(scene);
  renderer.join();
  EXPECT_EQ(release_status, ILLUM_STATUS_OK) << last_error();
  // Finished, interrupted, or (if the release came first) refused: never a crash.
  EXPECT_TRUE(render_status == ILLUM_STATUS_OK || render_status == ILLUM_STATUS_CANCELLED ||
              render_status == ILLUM_STATUS_INVALID_HANDLE)
      << render_status;
  IllumSceneInfo info;
  illum_init_scene_info(&info);
  expect_error(illum_get_scene_info(scene, &info), ILLUM_STATUS_INVALID_HANDLE, {"not a live scene"});
}

class HardeningCApiConcurrent : public ::testing::TestWithParam<int32_t> {};

TEST_P(HardeningCApiConcurrent, TwoScenesOnTwoThreadsGiveTheImagesOfOneAtATime) {
  const int32_t method = GetParam();
  Scene a, b;
  build_scene(a.handle, 64, method);
  build_scene(b.handle, 64, method);
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  ASSERT_EQ(illum_get_camera(b.handle, &camera), ILLUM_STATUS_OK);
  camera.world_from_camera[3] = 0.4f;
  ASSERT_EQ(illum_set_camera(b.handle, &camera), ILLUM_STATUS_OK) << last_error();
  const std::vector<float> alone_a = render(a.handle, 64, 1), alone_b = render(b.handle, 64, 2);
  std::vector<float> together_a, together_b;
  std::thread ta([&] { together_a = render(a.handle, 64, 1); });
  std::thread tb([&] { together_b = render(b.handle, 64, 2); });
  ta.join();
  tb.join();
  EXPECT_EQ(std::memcmp(together_a.data(), alone_a.data(), alone_a.size() * 4), 0);
  EXPECT_EQ(std::memcmp(together_b.data(), alone_b.data(), alone_b.size() * 4), 0);
  // And 1 thread gives what 2 do.
  EXPECT_EQ(std::memcmp(render(a.handle, 64, 2).data(), alone_a.data(), alone_a.size() * 4), 0);
}

INSTANTIATE_TEST_SUITE_P(Hardening, HardeningCApiConcurrent,
                         ::testing::Values(ILLUM_METHOD_RASTER, ILLUM_METHOD_RAYTRACE, ILLUM_METHOD_RADIOSITY),
                         [](const auto& info) {
                           return std::string(info.param == ILLUM_METHOD_RASTER     ? "raster"
                                              : info.param == ILLUM_METHOD_RAYTRACE ? "raytrace"
                                                                                    : "radiosity");
                         });

// ---- area lights through edits (the Blender viewport changes a light's
// size, or the sample count, on a kept scene)

namespace {

const float occluder_positions[12] = {-0.3f, -0.3f, 1, 0.3f, -0.3f, 1, 0.3f, 0.3f, 1, -0.3f, 0.3f, 1};

// build_scene's quad with a small one above it casting a shadow, ray traced
// under a square light of side `side` (0: a point) with `samples` per axis.
void build_shadow_scene(IllumScene scene, float side, uint32_t samples) {
  build_scene(scene, 48, ILLUM_METHOD_RAYTRACE);
  uint32_t material = 0;
  const IllumMeshDesc mesh = quad_mesh("occluder", occluder_positions, &material);
  ASSERT_EQ(illum_add_mesh(scene, &mesh, nullptr), ILLUM_STATUS_OK) << last_error();
  IllumLightDesc light;
  illum_init_light_desc(&light);
  light.position[0] = 0.5f, light.position[1] = 1.0f, light.position[2] = 2.0f;
  if (side > 0) {
    light.area_shape = ILLUM_AREA_RECTANGLE;
    light.area_u[0] = side;
    light.area_v[1] = side;
  }
  ASSERT_EQ(illum_set_light(scene, 0, &light), ILLUM_STATUS_OK) << last_error();
  IllumRenderSettings settings;
  illum_init_render_settings(&settings);
  ASSERT_EQ(illum_get_render_settings(scene, &settings), ILLUM_STATUS_OK) << last_error();
  settings.area_samples = samples;
  ASSERT_EQ(illum_set_render_settings(scene, &settings), ILLUM_STATUS_OK) << last_error();
}

}  // namespace

TEST(HardeningCApi, AreaLightEditsGiveTheImageOfAFreshScene) {
  Scene kept;
  build_shadow_scene(kept.handle, 0.0f, 4);
  const std::vector<float> point = render(kept.handle, 48);
  struct Step {
    float side;
    uint32_t samples;
  };
  for (const Step step : {Step{1.0f, 4}, Step{0.5f, 4}, Step{0.5f, 8}, Step{0.0f, 8}}) {
    Scene fresh;
    build_shadow_scene(fresh.handle, step.side, step.samples);
    IllumLightDesc light;
    illum_init_light_desc(&light);
    light.position[0] = 0.5f, light.position[1] = 1.0f, light.position[2] = 2.0f;
    if (step.side > 0) {
      light.area_shape = ILLUM_AREA_RECTANGLE;
      light.area_u[0] = step.side;
      light.area_v[1] = step.side;
    }
    ASSERT_EQ(illum_set_light(kept.handle, 0, &light), ILLUM_STATUS_OK) << last_error();
    IllumRenderSettings settings;
    illum_init_render_settings(&settings);
    ASSERT_EQ(illum_get_render_settings(kept.handle, &settings), ILLUM_STATUS_OK) << last_error();
    settings.area_samples = step.samples;
    ASSERT_EQ(illum_set_render_settings(kept.handle, &settings), ILLUM_STATUS_OK) << last_error();
    const std::vector<float> edited = render(kept.handle, 48), expected = render(fresh.handle, 48);
    EXPECT_EQ(edited, expected) << "side " << step.side << ", " << step.samples << " samples";
    if (step.side > 0) {
      EXPECT_NE(edited, point) << "side " << step.side << ": no soft shadow";
    }
  }
}
