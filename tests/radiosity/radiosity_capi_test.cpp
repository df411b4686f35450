// Radiosity through the C ABI (libillum.so and illum.h only, as the Blender
// add-on uses it), issue 13: a solve stopped at max_iterations is reported
// as ILLUM_STATUS_NOT_CONVERGED with the image written, and the solution is
// kept with the scene: a bake (illum_get_vertex_radiosity) right after a
// render of the same scene, or a render from another camera, does not solve
// again. "Does not solve" is shown without timing: under a memory limit far
// below what a solve allocates, those calls still succeed, while the same
// call after a kd edit (which must re-solve) fails with OUT_OF_MEMORY.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "illum/illum.h"

namespace {

std::string cornell_box() { return std::string(ILLUM_SOURCE_DIR) + "/tests/scenes/cornell_box.json"; }

struct SceneHandle {
  IllumScene scene = 0;
  SceneHandle() {
    EXPECT_EQ(illum_load_scene(cornell_box().c_str(), &scene), ILLUM_STATUS_OK) << illum_get_last_error();
  }
  ~SceneHandle() { illum_release_scene(scene); }
};

void set_radiosity(IllumScene scene, uint32_t max_iterations) {
  IllumRenderSettings s;
  illum_init_render_settings(&s);
  ASSERT_EQ(illum_get_render_settings(scene, &s), ILLUM_STATUS_OK);
  s.method = ILLUM_METHOD_RADIOSITY;
  s.radiosity_max_iterations = max_iterations;
  ASSERT_EQ(illum_set_render_settings(scene, &s), ILLUM_STATUS_OK) << illum_get_last_error();
}

IllumStatus render(IllumScene scene, std::vector<float>& rgba) {
  IllumRenderOptions o;
  illum_init_render_options(&o);
  o.width = o.height = 32;
  rgba.assign(32 * 32 * 4, -1.0f);
  return illum_render_image(scene, &o, rgba.data(), rgba.size());
}

struct MemoryLimit {
  uint64_t saved = 0;
  explicit MemoryLimit(uint64_t bytes) {
    illum_get_memory_limit(&saved);
    illum_set_memory_limit(bytes);
  }
  ~MemoryLimit() { illum_set_memory_limit(saved); }
};

TEST(RadiosityCapi, AStoppedSolveReturnsNotConvergedWithTheImageWritten) {
  SceneHandle h;
  set_radiosity(h.scene, 2);
  std::vector<float> rgba;
  ASSERT_EQ(render(h.scene, rgba), ILLUM_STATUS_NOT_CONVERGED);
  const std::string error = illum_get_last_error();
  EXPECT_NE(error.find("stopped after 2 sweeps"), std::string::npos) << error;
  EXPECT_NE(error.find("error bound reached is"), std::string::npos) << error;
  int written = 0;
  for (float v : rgba) written += v >= 0.0f;
  EXPECT_EQ(written, static_cast<int>(rgba.size())) << "every pixel is written";
  // The bake of the same solution says the same.
  std::vector<float> rgb(3 * 64);
  EXPECT_EQ(illum_get_vertex_radiosity(h.scene, 0, rgb.data(), rgb.size()), ILLUM_STATUS_NOT_CONVERGED);
  // With room to converge: OK.
  set_radiosity(h.scene, 1000);
  EXPECT_EQ(render(h.scene, rgba), ILLUM_STATUS_OK) << illum_get_last_error();
}

TEST(RadiosityCapi, ABakeOrAnotherCameraAfterARenderDoesNotSolveAgain) {
  SceneHandle h;
  set_radiosity(h.scene, 1000);
  std::vector<float> rgba;
  ASSERT_EQ(render(h.scene, rgba), ILLUM_STATUS_OK) << illum_get_last_error();
  std::vector<float> baked(3 * 64), again(3 * 64);
  // Far below a solve's needs (the Cornell box's 20,000 elements take more
  // than 600 KB in the solver alone), enough for a 32 x 32 image.
  constexpr uint64_t kLimit = 200 * 1024;
  {
    const MemoryLimit limit(kLimit);
    EXPECT_EQ(illum_get_vertex_radiosity(h.scene, 0, baked.data(), baked.size()), ILLUM_STATUS_OK)
        << illum_get_last_error();
  }
  // Another camera (the edit itself may allocate: it is made without the limit).
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  ASSERT_EQ(illum_get_camera(h.scene, &camera), ILLUM_STATUS_OK);
  camera.world_from_camera[3] += 40.0f;  // moved sideways (row-major: row 0 column 3 is x)
  ASSERT_EQ(illum_set_camera(h.scene, &camera), ILLUM_STATUS_OK) << illum_get_last_error();
  {
    const MemoryLimit limit(kLimit);
    EXPECT_EQ(render(h.scene, rgba), ILLUM_STATUS_OK) << illum_get_last_error();
  }
  // A kd edit must re-solve: the limit stops it.
  IllumMaterialDesc m;
  illum_init_material_desc(&m);
  ASSERT_EQ(illum_get_material(h.scene, 0, &m), ILLUM_STATUS_OK);
  m.kd[0] = 0.5f;
  ASSERT_EQ(illum_set_material(h.scene, 0, &m), ILLUM_STATUS_OK);
  {
    const MemoryLimit limit(kLimit);
    EXPECT_EQ(illum_get_vertex_radiosity(h.scene, 0, again.data(), again.size()), ILLUM_STATUS_OUT_OF_MEMORY);
  }
  ASSERT_EQ(illum_get_vertex_radiosity(h.scene, 0, again.data(), again.size()), ILLUM_STATUS_OK);
  EXPECT_NE(baked, again) << "the edit changed the solution";
}

// The radiosity mesh's settings (issue 16) reach the solve: with
// radiosity_max_levels 0 (every wall one patch) the bake of the Cornell box's
// first object differs from the default refined mesh's, and back at the
// default it is the default's again, bit for bit (a change re-meshes).
TEST(RadiosityCapi, MeshSettingsChangeTheSolve) {
  SceneHandle h;
  set_radiosity(h.scene, 1000);
  const auto bake = [&] {
    std::vector<float> rgb(3 * 64, -1.0f);
    EXPECT_EQ(illum_get_vertex_radiosity(h.scene, 0, rgb.data(), rgb.size()), ILLUM_STATUS_OK)
        << illum_get_last_error();
    return rgb;
  };
  const auto set_levels = [&](uint32_t levels) {
    IllumRenderSettings s;
    illum_init_render_settings(&s);
    ASSERT_EQ(illum_get_render_settings(h.scene, &s), ILLUM_STATUS_OK);
    s.radiosity_max_levels = levels;
    ASSERT_EQ(illum_set_render_settings(h.scene, &s), ILLUM_STATUS_OK) << illum_get_last_error();
  };
  const std::vector<float> refined = bake();
  set_levels(0);
  const std::vector<float> whole = bake();
  set_levels(4);
  const std::vector<float> again = bake();
  EXPECT_NE(whole, refined);
  EXPECT_EQ(again, refined);
}

}  // namespace
