// The POV-Ray export of a scene with instances (issue 15): each shared mesh
// is declared once in its object space (#declare M_... = mesh2) and each
// instance is an `object { M_... texture matrix }`; what POV-Ray cannot
// place exactly (a non-uniform scale, baked raster colours) is written as a
// world-space copy. The images are held against POV-Ray 3.7 here (the
// instanced test scene, raster Phong and ray traced) and in the reference
// suite (povray_compare.raytrace_instances, the default exact thresholds).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>

#include "core/geometry/scene_geometry.h"
#include "core/scene/primitives.h"
#include "core/scene/scene_io.h"
#include "povray_compare/comparison.h"
#include "povray_compare/pov_text.h"
#include "povray_compare/sdl_writer.h"
#include "tests/support/instanced_scene.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

pov::SdlExport exported(const Scene& scene) {
  return pov::export_scene(scene, build_scene_geometry(scene, scene.render.normal_weighting));
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = 0; (at = text.find(what, at)) != std::string::npos; at += what.size()) ++n;
  return n;
}

// A floor and `n` instances of one ball, rotated and scaled uniformly, in
// three materials.
Scene balls(std::size_t n) {
  Scene s = test_support::instanced_scene(Method::raytrace);
  s.objects.resize(1);
  s.meshes = {{"ball", make_uv_sphere(12, 6, 0.3f)}};
  for (std::size_t i = 0; i < n; ++i) {
    const float f = static_cast<float>(i);
    glm::mat4 m = glm::translate(glm::mat4(1.0f), {-3.0f + 0.6f * static_cast<float>(i % 10), 0.6f * (f / 10), 0.4f});
    m = glm::rotate(m, 0.3f * f, glm::normalize(glm::vec3(0.2f, 0.4f, 1.0f)));
    m = glm::scale(m, glm::vec3(0.8f + 0.05f * static_cast<float>(i % 5)));
    Object o;
    o.name = "ball." + std::to_string(i);
    o.materials = {static_cast<std::uint32_t>(1 + i % 3)};
    o.world_from_object = m;
    o.instance_of = 0;
    s.objects.push_back(o);
  }
  return s;
}

TEST(PovInstances, SharedMeshIsDeclaredOnceAndEachInstanceIsAnObject) {
  const Scene s = balls(30);
  const pov::SdlExport e = exported(s);
  EXPECT_EQ(count(e.sdl, "#declare M_"), 1u);
  EXPECT_EQ(count(e.sdl, "#declare M_ball_0 = mesh2 {"), 1u);
  // The floor's and the ball's vertices, nothing else.
  EXPECT_EQ(count(e.sdl, "vertex_vectors"), 2u);
  EXPECT_EQ(count(e.sdl, ", an instance of shared mesh 0\n"), 30u);
  // 30 instances and the 10 glass balls' shadow casters.
  EXPECT_EQ(count(e.sdl, "\n  M_ball_0\n"), 40u);
  EXPECT_EQ(count(e.sdl, "\n  matrix <"), 40u);
  // Each instance's own material (1 + i % 3: red, blue, glass).
  EXPECT_EQ(count(e.sdl, "  M_ball_0\n  texture { T_red_1 }"), 10u);
  EXPECT_EQ(count(e.sdl, "  M_ball_0\n  texture { T_blue_2 }"), 10u);
  EXPECT_EQ(count(e.sdl, "  M_ball_0\n  texture { T_glass_3 }"), 10u);
  // The glass ones cast their Fresnel shadow through a copy only shadow
  // rays see, placed by the same matrix.
  EXPECT_EQ(count(e.sdl, "shadow feelers (shadow_caster_texture)\n  M_ball_0\n  texture { S_glass_3 }"), 10u);
  // What is approximated (the test glass's reflect + transmit != 1) is
  // what the copies' export approximates.
  EXPECT_EQ(e.approximations.size(), exported(test_support::flattened_copy(s)).approximations.size());
}

TEST(PovInstances, MatrixIsWorldFromObjectWithItsColumnsAsRows) {
  Scene s = balls(1);
  // x -> 2y, y -> -2x, z -> 2z, then a move by (1, 2, 3): POV-Ray's
  // p' = p M takes the images of x, y, z and the translation as rows.
  glm::mat4 m(0.0f);
  m[0] = {0.0f, 2.0f, 0.0f, 0.0f};
  m[1] = {-2.0f, 0.0f, 0.0f, 0.0f};
  m[2] = {0.0f, 0.0f, 2.0f, 0.0f};
  m[3] = {1.0f, 2.0f, 3.0f, 1.0f};
  s.objects[1].world_from_object = m;
  EXPECT_NE(exported(s).sdl.find("\n  matrix <0, 2, 0, -2, 0, 0, 0, 0, 2, 1, 2, 3>\n"), std::string::npos);
}

TEST(PovInstances, NonUniformScaleIsWrittenInWorldSpace) {
  Scene s = balls(3);
  s.objects[2].world_from_object = glm::scale(s.objects[2].world_from_object, {1.0f, 2.0f, 1.0f});
  const pov::SdlExport e = exported(s);
  EXPECT_EQ(count(e.sdl, ", an instance of shared mesh 0\n"), 2u);
  EXPECT_EQ(count(e.sdl, "\nmesh2 {  // object 2 \"ball.1\"\n"), 1u);
  bool noted = false;
  for (const std::string& n : e.notes) noted = noted || n.find("ball.1\" is scaled non-uniformly") != std::string::npos;
  EXPECT_TRUE(noted);
  // The copy holds the flattened geometry's world normals, bit for bit.
  const SceneGeometry g = build_scene_geometry(s, s.render.normal_weighting);
  const SceneGeometry& flat = g.flattened();
  const std::uint32_t first = flat.object_first_vertex[2];
  EXPECT_NE(e.sdl.find(pov::vec3(flat.normals[first + 1])), std::string::npos);
}

TEST(PovInstances, MeshWithSeveralSlotsIsDeclaredOncePerSetOfMaterials) {
  Scene s = balls(3);
  Mesh& mesh = s.meshes[0].mesh;
  mesh.material_indices.resize(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) mesh.material_indices[t] = t % 2;
  s.objects[1].materials = {1, 2};
  s.objects[2].materials = {1, 2};
  s.objects[3].materials = {2, 1};
  const pov::SdlExport e = exported(s);
  EXPECT_EQ(count(e.sdl, "#declare M_"), 2u);
  EXPECT_EQ(count(e.sdl, ", an instance of shared mesh 0\n"), 3u);
  EXPECT_EQ(count(e.sdl, "  texture_list {\n    2,\n    texture { T_red_1 },\n    texture { T_blue_2 }"), 1u);
  EXPECT_EQ(count(e.sdl, "  texture_list {\n    2,\n    texture { T_blue_2 },\n    texture { T_red_1 }"), 1u);
}

TEST(PovInstances, BakedRasterShadingWritesEachInstanceAsACopy) {
  for (Shading shading : {Shading::flat, Shading::gouraud}) {
    SCOPED_TRACE(shading_name(shading));
    Scene s = test_support::instanced_scene(Method::raster);
    s.render.shading = shading;
    const pov::SdlExport a = exported(s), b = exported(test_support::flattened_copy(s));
    EXPECT_EQ(a.sdl, b.sdl);
    EXPECT_EQ(count(a.sdl, "#declare M_"), 0u);
  }
}

// The instanced test scene (tori rotated, scaled non-uniformly, one
// mirrored; a glass ball whose Fresnel shadow an instance casts) against
// POV-Ray 3.7 at the default exact limits. Its glass reflects 0.1 and
// transmits 0.85, which POV-Ray's conserve_energy cannot match (an
// approximation, so no verdict): the limits are checked on the figures.
TEST(PovInstances, InstancedSceneMatchesPovRay) {
  const fs::path dir = fs::temp_directory_path() / ("illum_pov_instances_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const pov::Thresholds exact;
  for (Method method : {Method::raytrace, Method::raster}) {
    SCOPED_TRACE(method_name(method));
    const fs::path file = dir / (std::string(method_name(method)) + ".json");
    write_scene_file(test_support::instanced_scene(method), file);
    const pov::ComparisonResult r = pov::compare_scene(file, dir / method_name(method), {});
    EXPECT_LE(r.metrics.fraction_over_1, exact.max_fraction_over_tolerance);
    EXPECT_EQ(r.metrics.over_5, 0u);
    EXPECT_LT(255.0 * r.metrics.max_diff, exact.hard_limit_255);
    std::printf("%s: %.3f %% over 1/255, max %.2f/255, %zu approximations\n", method_name(method),
                100.0 * r.metrics.fraction_over_1, 255.0 * r.metrics.max_diff, r.approximations.size());
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace illum
