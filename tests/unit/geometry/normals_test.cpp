#include <cmath>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "core/geometry/camera_model.h"
#include "core/geometry/normals.h"
#include "core/geometry/scene_geometry.h"
#include "core/scene/primitives.h"
#include "core/util/error.h"

namespace illum {
namespace {

void expect_vec_near(glm::vec3 a, glm::vec3 b, float tol = 1e-6f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(Normals, TriangleNormalIsTheNormalizedCrossProduct) {
  expect_vec_near(triangle_normal({0, 0, 0}, {2, 0, 0}, {0, 3, 0}), {0, 0, 1});
  expect_vec_near(triangle_normal({0, 0, 0}, {0, 3, 0}, {2, 0, 0}), {0, 0, -1});
  const glm::vec3 n = triangle_normal({1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  expect_vec_near(n, glm::vec3(1.0f) / std::sqrt(3.0f));
}

TEST(Normals, DegenerateTriangleGivesZeroNotNaN) {
  EXPECT_EQ(triangle_normal({0, 0, 0}, {1, 1, 1}, {2, 2, 2}), glm::vec3(0.0f));
  EXPECT_TRUE(is_degenerate({0, 0, 0}, {0, 0, 0}, {1, 0, 0}));
  EXPECT_TRUE(is_degenerate({0, 0, 0}, {NAN, 0, 0}, {1, 0, 0}));
  EXPECT_FALSE(is_degenerate({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
}

// A vertex shared by a big triangle in the z = 0 plane and a small one in the
// x = 0 plane: equal weighting gives the bisector regardless of size; area
// weighting leans towards the big one; angle weighting uses the corner angles.
struct Wedge {
  std::vector<glm::vec3> positions{{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 1}, {0, 1, 0}};
  std::vector<glm::uvec3> triangles{{0, 1, 2}, {0, 4, 3}};
};

TEST(Normals, EqualWeightingAveragesUnitNormals) {
  Wedge w;
  const auto n = compute_vertex_normals(w.positions, w.triangles, NormalWeighting::equal);
  // Unit normals (0,0,1) and (1,0,0): the average normalized.
  expect_vec_near(n[0], glm::normalize(glm::vec3(1, 0, 1)));
  expect_vec_near(n[1], {0, 0, 1});
  expect_vec_near(n[3], {1, 0, 0});
}

TEST(Normals, AreaWeightingFavoursTheLargerTriangle) {
  Wedge w;
  const auto n = compute_vertex_normals(w.positions, w.triangles, NormalWeighting::area);
  // Areas 50 and 0.5.
  expect_vec_near(n[0], glm::normalize(glm::vec3(0.5f, 0, 50.0f)));
}

TEST(Normals, AngleWeightingUsesCornerAngles) {
  std::vector<glm::vec3> p{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}};
  // Corner at vertex 0: 90 degrees in the z = 0 plane (normal +z) and 45
  // degrees in a triangle in the plane x = y... use y = 0 plane: (0,0,1),(1,0,0).
  std::vector<glm::uvec3> t{{0, 1, 2}, {0, 3, 1}};
  const auto n = compute_vertex_normals(p, t, NormalWeighting::angle);
  // Both corners are 90 degrees: equal weights, normals (0,0,1) and (0,1,0)... the
  // second triangle (0,0,0),(0,0,1),(1,0,0) has normal (0,1,0).
  expect_vec_near(n[0], glm::normalize(glm::vec3(0, 1, 1)));
  std::vector<glm::uvec3> t2{{0, 1, 4}, {0, 3, 1}};  // 45-degree corner at vertex 0
  const auto n2 = compute_vertex_normals(p, t2, NormalWeighting::angle);
  const float q = glm::radians(45.0f), r = glm::radians(90.0f);
  expect_vec_near(n2[0], glm::normalize(q * glm::vec3(0, 0, 1) + r * glm::vec3(0, 1, 0)));
}

TEST(SceneGeometry, NormalsUseTheInverseTransposeUnderNonUniformScale) {
  // A plane tilted 45 degrees: normal (0,-1,1)/sqrt2. Scale x by 1, y by 4, z by 1.
  Scene scene;
  Material m;
  m.name = "m";
  scene.materials = {m};
  Object o;
  o.name = "tilted";
  o.materials = {0};
  o.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 1}};
  o.mesh.triangles = {{0, 1, 2}};
  o.world_from_object = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 4.0f, 1.0f));
  scene.objects = {o};
  const SceneGeometry g = build_scene_geometry(scene, NormalWeighting::equal);
  // World triangle (0,0,0),(1,0,0),(0,4,1): its true normal is (0,-1,4)/sqrt17.
  const glm::vec3 expected = glm::normalize(glm::vec3(0, -1, 4));
  for (int v = 0; v < 3; ++v) expect_vec_near(g.normals[v], expected, 1e-6f);
  expect_vec_near(g.face_normals[0], expected, 1e-6f);
  // Transforming the normal like a position (M n) would give (0,-4,1): wrong.
  EXPECT_LT(glm::dot(glm::normalize(glm::vec3(0, -4, 1)), expected), 0.5f);
}

TEST(SceneGeometry, DegenerateTrianglesAreSkippedAndCounted) {
  Scene scene;
  Material m;
  m.name = "m";
  scene.materials = {m};
  Object o;
  o.name = "o";
  o.materials = {0};
  o.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}};
  o.mesh.triangles = {{0, 1, 2}, {0, 1, 3}, {2, 2, 2}};
  scene.objects = {o};
  const SceneGeometry g = build_scene_geometry(scene, NormalWeighting::equal);
  EXPECT_EQ(g.triangles.size(), 1u);
  EXPECT_EQ(g.degenerate_triangles, 2u);
  for (const glm::vec3& n : g.normals) EXPECT_FALSE(std::isnan(n.x) || std::isnan(n.y) || std::isnan(n.z));
  EXPECT_EQ(g.triangle_source[0], 0u);
}

TEST(SceneGeometry, SingularTransformIsAnErrorNamingTheObject) {
  Scene scene;
  Material m;
  m.name = "m";
  scene.materials = {m};
  Object o;
  o.name = "flat";
  o.materials = {0};
  o.mesh = make_box(1.0f);
  o.world_from_object = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 0.0f, 1.0f));
  scene.objects = {o};
  try {
    build_scene_geometry(scene, NormalWeighting::equal);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("objects[0].transform"), std::string::npos) << e.what();
  }
}

TEST(SceneGeometry, MirroredTransformKeepsFaceNormalsOutward) {
  Scene scene;
  Material m;
  m.name = "m";
  scene.materials = {m};
  Object o;
  o.name = "box";
  o.materials = {0};
  o.mesh = make_box(1.0f);
  o.mesh.normals.clear();
  o.world_from_object = glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f));
  scene.objects = {o};
  const SceneGeometry g = build_scene_geometry(scene, NormalWeighting::equal);
  for (std::size_t t = 0; t < g.triangles.size(); ++t) {
    const glm::vec3 c = (g.positions[g.triangles[t].x] + g.positions[g.triangles[t].y] + g.positions[g.triangles[t].z]) / 3.0f;
    EXPECT_GT(glm::dot(g.face_normals[t], c), 0.0f) << "triangle " << t;
  }
}

TEST(Primitives, SphereAndBoxFacesPointOutward) {
  for (const Mesh& mesh : {make_uv_sphere(16, 8, 2.0f), make_box(1.0f), make_torus(12, 8, 2.0f, 0.5f)}) {
    for (const glm::uvec3& t : mesh.triangles) {
      const glm::vec3 n = triangle_normal(mesh.positions[t.x], mesh.positions[t.y], mesh.positions[t.z]);
      EXPECT_GT(glm::dot(n, mesh.normals[t.x] + mesh.normals[t.y] + mesh.normals[t.z]), 0.0f);
    }
  }
}

TEST(CameraModel, PixelCentreRayOfASquareImageCentreLooksDownMinusZ) {
  Camera cam;
  cam.width = 2;
  cam.height = 2;
  cam.fov_y = 90.0f;
  const CameraModel model(cam, cam.width, cam.height);
  const Ray centre = model.primary_ray(1.0f, 1.0f);
  expect_vec_near(centre.direction, {0, 0, -1});
  // Pixel (0,0)'s centre is up and to the left: x < 0, y > 0; with fov 90 and
  // 2 pixels, the centre is at half the half-extent: (-0.5, 0.5, -1).
  const Ray tl = model.primary_ray(0.5f, 0.5f);
  expect_vec_near(tl.direction, glm::normalize(glm::vec3(-0.5f, 0.5f, -1.0f)));
}

TEST(CameraModel, ProjectionMapsPrimaryRayPointsBackToTheirPixel) {
  Camera cam;
  cam.width = 64;
  cam.height = 48;
  cam.fov_y = 50.0f;
  cam.world_from_camera = glm::inverse(glm::lookAt(glm::vec3(3, -4, 2), glm::vec3(0, 0, 0.5f), glm::vec3(0, 0, 1)));
  for (bool ortho : {false, true}) {
    cam.projection = ortho ? Camera::Projection::orthographic : Camera::Projection::perspective;
    const CameraModel model(cam, cam.width, cam.height);
    const Ray r = model.primary_ray(10.5f, 30.5f);
    const glm::vec3 p = r.origin + 4.0f * r.direction;
    const glm::vec4 clip = model.clip_from_camera() * model.camera_from_world() * glm::vec4(p, 1.0f);
    const float px = (clip.x / clip.w * 0.5f + 0.5f) * 64.0f;
    const float py = (0.5f - clip.y / clip.w * 0.5f) * 48.0f;
    EXPECT_NEAR(px, 10.5f, 1e-3f);
    EXPECT_NEAR(py, 30.5f, 1e-3f);
  }
}

}  // namespace
}  // namespace illum
