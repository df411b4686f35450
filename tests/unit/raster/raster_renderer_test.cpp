// The raster method end to end: the three shading methods, back faces,
// supersampling, determinism, cancellation and re-shading from the kept
// visibility buffer. Expected colours are computed here from Phong's model as
// the seed writes it: I = Ia kd + sum Ip (kd N.L + ks (R.V)^n), N.L > 0.
#include "core/raster/raster_renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <glm/glm.hpp>
#include <thread>
#include <vector>

#include "core/geometry/camera_model.h"
#include "core/geometry/scene_geometry.h"
#include "core/scene/primitives.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum {
namespace {

// A camera at the origin looking down -Z.
Camera perspective_camera(int width, int height, float fov_y) {
  Camera c;
  c.width = width;
  c.height = height;
  c.fov_y = fov_y;
  c.near = 0.1f;
  c.far = 100.0f;
  return c;
}

Object mesh_object(std::vector<glm::vec3> positions, std::vector<glm::uvec3> triangles, std::vector<glm::vec3> normals,
                   std::uint32_t material = 0) {
  Object o;
  o.name = "mesh";
  o.materials = {material};
  o.mesh.positions = std::move(positions);
  o.mesh.triangles = std::move(triangles);
  o.mesh.normals = std::move(normals);
  return o;
}

// The square [-s, s]^2 at depth z, facing +Z, normals +Z: triangles
// (0,1,2) below-right and (0,2,3) above-left of the diagonal.
Object facing_square(float s, float z) {
  return mesh_object({{-s, -s, z}, {s, -s, z}, {s, s, z}, {-s, s, z}}, {{0, 1, 2}, {0, 2, 3}},
                     std::vector<glm::vec3>(4, glm::vec3(0.0f, 0.0f, 1.0f)));
}

Light point_light(glm::vec3 position, Rgb color = Rgb(1.0f)) {
  Light l;
  l.kind = PointLight{position};
  l.color = color;
  return l;
}

// The seed's Phong model for one point light, d = 1.
float phong(float kd, float ks, float n, const glm::vec3& p, const glm::vec3& normal, const glm::vec3& light,
            const glm::vec3& eye, float ip = 1.0f) {
  const glm::vec3 l = glm::normalize(light - p), v = glm::normalize(eye - p);
  const float n_dot_l = glm::dot(normal, l);
  if (n_dot_l <= 0.0f) return 0.0f;
  const glm::vec3 r = 2.0f * n_dot_l * normal - l;
  return ip * (kd * n_dot_l + ks * std::pow(std::max(glm::dot(r, v), 0.0f), n));
}

Image render(const Scene& scene, int threads = 2) {
  Scene s = scene;
  s.render.threads = threads;
  const SceneGeometry g = build_scene_geometry(s, s.render.normal_weighting);
  RasterRenderer renderer;
  Progress progress;
  return renderer.render(s, g, progress);
}

// Where the ray through pixel (x, y)'s centre meets the plane z = depth.
glm::vec3 hit_on_plane(const Camera& camera, int x, int y, float depth) {
  const CameraModel model(camera, camera.width, camera.height);
  const Ray ray = model.primary_ray(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
  return ray.origin + ((depth - ray.origin.z) / ray.direction.z) * ray.direction;
}

// A specular square with a light placed so that R.V = 1 falls inside its
// lower-right triangle, well away from every vertex: the light at L and the
// eye mirrored in the plane z = -3 to (0, 0, -6) meet the plane at P.
struct Highlight {
  Scene scene;
  glm::vec3 light{1.0f, 0.5f, 0.0f};
  glm::vec3 mirror_point{0.5f, 0.25f, -3.0f};
  Highlight() {
    scene.camera = perspective_camera(64, 64, 60.0f);
    Material m;
    m.kd = Rgb(0.0f);
    m.ks = Rgb(1.0f);
    m.n = 50.0f;
    scene.materials = {m};
    scene.lights = {point_light(light)};
    scene.objects = {facing_square(2.0f, -3.0f)};
  }
  Image with(Shading s) const {
    Scene copy = scene;
    copy.render.shading = s;
    return render(copy);
  }
};

TEST(RasterRenderer, PhongShadingPutsTheHighlightWhereRDotVIsOne) {
  const Highlight h;
  const Image phong_image = h.with(Shading::phong);
  int best_x = 0, best_y = 0;
  float best = -1.0f;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      if (phong_image.at(x, y).r > best) {
        best = phong_image.at(x, y).r;
        best_x = x;
        best_y = y;
      }
  // P projected: x = (P.x / -P.z / tan 30 deg + 1) * 32, y = (1 - P.y / -P.z / tan 30 deg) * 32.
  const float t = std::tan(glm::radians(30.0f));
  const float px = (h.mirror_point.x / 3.0f / t + 1.0f) * 32.0f, py = (1.0f - h.mirror_point.y / 3.0f / t) * 32.0f;
  EXPECT_LE(std::abs(best_x + 0.5f - px), 1.0f) << best_x << " vs " << px;
  EXPECT_LE(std::abs(best_y + 0.5f - py), 1.0f) << best_y << " vs " << py;
  EXPECT_GT(best, 0.99f);
  // Every pixel is the model at its own surface point.
  for (int y = 0; y < 64; y += 7)
    for (int x = 0; x < 64; x += 5) {
      const glm::vec3 p = hit_on_plane(h.scene.camera, x, y, -3.0f);
      EXPECT_NEAR(phong_image.at(x, y).r, phong(0, 1, 50, p, {0, 0, 1}, h.light, {0, 0, 0}), 2e-3f) << x << "," << y;
      EXPECT_EQ(phong_image.at(x, y).a, 1.0f);
    }
}

TEST(RasterRenderer, GouraudShadingMissesAMidTriangleHighlight) {
  const Highlight h;
  const Image gouraud = h.with(Shading::gouraud);
  // The corners see no highlight, so neither does any pixel between them:
  // each is the perspective-correct blend of the corner colours.
  const glm::vec3 corners[4] = {{-2, -2, -3}, {2, -2, -3}, {2, 2, -3}, {-2, 2, -3}};
  float corner_colour[4];
  for (int k = 0; k < 4; ++k)
    corner_colour[k] = std::min(1.0f, phong(0, 1, 50, corners[k], {0, 0, 1}, h.light, {0, 0, 0}));
  float brightest = 0.0f;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      brightest = std::max(brightest, gouraud.at(x, y).r);
      const glm::vec3 p = hit_on_plane(h.scene.camera, x, y, -3.0f);
      // Barycentrics of p in the triangle containing it (the diagonal is x = y).
      const bool lower = p.x > p.y;
      const glm::vec3 a = corners[0], b = lower ? corners[1] : corners[2], c = lower ? corners[2] : corners[3];
      const float ca = corner_colour[0], cb = corner_colour[lower ? 1 : 2], cc = corner_colour[lower ? 2 : 3];
      const float area = glm::cross(b - a, c - a).z;
      const float wb = glm::cross(p - a, c - a).z / area, wc = glm::cross(b - a, p - a).z / area;
      const float expected = (1.0f - wb - wc) * ca + wb * cb + wc * cc;
      EXPECT_NEAR(gouraud.at(x, y).r, expected, 1e-4f) << x << "," << y;
    }
  EXPECT_LT(brightest, 0.1f);
}

TEST(RasterRenderer, FlatShadingEvaluatesTheModelOncePerTriangleAtItsCentroid) {
  Highlight h;
  h.scene.materials[0].kd = Rgb(0.5f);
  h.scene.materials[0].n = 2.0f;  // broad enough to reach the centroids
  const Image flat = h.with(Shading::flat);
  const glm::vec3 centroid_lower = glm::vec3(2.0f, -2.0f, -9.0f) / 3.0f;  // of (-2,-2), (2,-2), (2,2)
  const glm::vec3 centroid_upper = glm::vec3(-2.0f, 2.0f, -9.0f) / 3.0f;
  const float lower = phong(0.5f, 1, 2, centroid_lower, {0, 0, 1}, h.light, {0, 0, 0});
  const float upper = phong(0.5f, 1, 2, centroid_upper, {0, 0, 1}, h.light, {0, 0, 0});
  ASSERT_NE(lower, upper);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const glm::vec3 p = hit_on_plane(h.scene.camera, x, y, -3.0f);
      if (std::abs(p.x - p.y) < 0.05f) continue;  // along the shared diagonal
      EXPECT_NEAR(flat.at(x, y).r, std::min(1.0f, p.x > p.y ? lower : upper), 1e-5f) << x << "," << y;
    }
}

TEST(RasterRenderer, GouraudClampsVertexColoursBeforeInterpolating) {
  // An orthographic view, one triangle: corner 0's normal faces the light
  // (colour 3, clamped to 1), corners 1 and 2 face away (0). Interpolating
  // first and clamping after would give min(1, 3 w0) instead of w0.
  Scene scene;
  scene.camera.projection = Camera::Projection::orthographic;
  scene.camera.width = scene.camera.height = 32;
  scene.camera.ortho_height = 32.0f;
  scene.camera.near = 0.1f;
  scene.camera.far = 100.0f;
  Material m;
  m.kd = Rgb(1.0f);
  scene.materials = {m};
  scene.lights = {point_light({0.0f, 0.0f, 1000.0f}, Rgb(3.0f))};
  scene.objects = {
      mesh_object({{-15, -15, -1}, {15, -15, -1}, {-15, 15, -1}}, {{0, 1, 2}}, {{0, 0, 1}, {0, 0, -1}, {0, 0, -1}})};
  scene.render.shading = Shading::gouraud;
  const Image image = render(scene);
  int checked = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      // World (x + 0.5 - 16, 16 - y - 0.5); the weight of corner 0 is the
      // distance to the opposite edge x + y = 0 over that of corner 0.
      const float wx = x + 0.5f - 16.0f, wy = 16.0f - y - 0.5f;
      const float w0 = -(wx + wy) / 30.0f;
      if (w0 < 0.02f || wx < -14.9f || wy < -14.9f) continue;
      EXPECT_NEAR(image.at(x, y).r, w0, 1e-3f) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 100);
}

TEST(RasterRenderer, GouraudLightsSharedVerticesWithEachTrianglesMaterial) {
  // A square whose two triangles have different materials (red, then green):
  // the corners on the shared diagonal are lit once per material.
  Scene scene;
  scene.camera = perspective_camera(32, 32, 60.0f);
  Material red, green;
  red.kd = Rgb(1.0f, 0.0f, 0.0f);
  green.kd = Rgb(0.0f, 1.0f, 0.0f);
  scene.materials = {red, green};
  scene.lights = {point_light({0.0f, 0.0f, 0.0f})};
  Object square = facing_square(2.0f, -2.0f);
  square.materials = {0, 1};
  square.mesh.material_indices = {0, 1};  // (0,1,2) red below-right, (0,2,3) green above-left
  scene.objects = {square};
  scene.render.shading = Shading::gouraud;
  const Image image = render(scene);
  // Each corner's colour: N.L of the corner (the light at the eye, N = +Z).
  auto corner = [](glm::vec3 p) { return glm::dot(glm::vec3(0, 0, 1), glm::normalize(-p)); };
  const glm::vec3 c[4] = {{-2, -2, -2}, {2, -2, -2}, {2, 2, -2}, {-2, 2, -2}};
  int checked = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const glm::vec3 p = hit_on_plane(scene.camera, x, y, -2.0f);
      if (std::abs(p.x - p.y) < 0.05f) continue;
      const bool lower = p.x > p.y;
      const glm::vec3 a = c[0], b = lower ? c[1] : c[2], d = lower ? c[2] : c[3];
      const float area = glm::cross(b - a, d - a).z;
      const float wb = glm::cross(p - a, d - a).z / area, wd = glm::cross(b - a, p - a).z / area;
      const float expected = (1.0f - wb - wd) * corner(a) + wb * corner(b) + wd * corner(d);
      const glm::vec4 px = image.at(x, y);
      EXPECT_NEAR(lower ? px.r : px.g, expected, 1e-4f) << x << "," << y;
      EXPECT_EQ(lower ? px.g : px.r, 0.0f) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 800);
}

TEST(RasterRenderer, BackFacesFollowTheModelsTwoSidedRule) {
  // A square seen from behind (its front faces -Z), the light at the eye.
  Scene scene;
  scene.camera = perspective_camera(16, 16, 30.0f);
  Material m;
  m.kd = Rgb(1.0f);
  scene.materials = {m};
  scene.lights = {point_light({0.0f, 0.0f, 0.0f})};
  scene.objects = {mesh_object({{-2, -2, -3}, {2, -2, -3}, {2, 2, -3}, {-2, 2, -3}}, {{0, 2, 1}, {0, 3, 2}},
                               std::vector<glm::vec3>(4, glm::vec3(0.0f, 0.0f, -1.0f)))};
  const glm::vec3 p = hit_on_plane(scene.camera, 5, 9, -3.0f);
  const float lit = phong(1, 0, 1, p, {0, 0, 1}, {0, 0, 0}, {0, 0, 0});
  for (Shading shading : {Shading::flat, Shading::gouraud, Shading::phong}) {
    scene.render.shading = shading;
    // Phong's model always lights the side the eye sees.
    scene.render.model = Model::phong;
    // (Gouraud and flat light the corners or the centroid, at N.L ~ 0.73-0.9.)
    const float phong_value = render(scene).at(5, 9).r;
    if (shading == Shading::phong) {
      EXPECT_NEAR(phong_value, lit, 1e-4f);
    }
    EXPECT_GT(phong_value, 0.7f) << shading_name(shading);
    // OpenGL without two-sided lighting uses the front normal: unlit.
    scene.render.model = Model::opengl;
    scene.render.two_sided = false;
    EXPECT_EQ(render(scene).at(5, 9).r, 0.0f) << shading_name(shading);
    scene.render.two_sided = true;
    EXPECT_NEAR(render(scene).at(5, 9).r, phong_value, 1e-5f) << shading_name(shading);
  }
}

// Orthographic, one world unit per pixel, ambient light only: a band from
// image x = x0 to x1 over the whole height, kd (0.8, 0.6, 0.4), on blue.
Image band_image(float x0, float x1, int samples) {
  Scene scene;
  scene.camera.projection = Camera::Projection::orthographic;
  scene.camera.width = scene.camera.height = 8;
  scene.camera.ortho_height = 8.0f;
  scene.render.samples = samples;
  scene.ambient = Rgb(1.0f);
  scene.background = Rgb(0.0f, 0.0f, 1.0f);
  Material m;
  m.kd = Rgb(0.8f, 0.6f, 0.4f);
  scene.materials = {m};
  const float a = x0 - 4.0f, b = x1 - 4.0f;
  scene.objects = {mesh_object({{a, -5, -1}, {b, -5, -1}, {b, 5, -1}, {a, 5, -1}}, {{0, 1, 2}, {0, 2, 3}},
                               std::vector<glm::vec3>(4, glm::vec3(0.0f, 0.0f, 1.0f)))};
  return render(scene);
}

void expect_pixel(const Image& image, int x, int y, float coverage) {
  const glm::vec4 expected(0.8f * coverage, 0.6f * coverage, 0.4f * coverage + (1.0f - coverage), coverage);
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(image.at(x, y)[c], expected[c], 1e-6f) << x << "," << y << " channel " << c;
}

TEST(RasterRenderer, SupersamplingAveragesEdgeCoverage) {
  // The band's right edge at x = 4.5 halves pixel 4: 8 of its 4x4 samples.
  const Image sixteen = band_image(-1.0f, 4.5f, 16);
  for (int y = 0; y < 8; ++y) {
    expect_pixel(sixteen, 3, y, 1.0f);
    expect_pixel(sixteen, 4, y, 0.5f);  // half the colour, half the background
    expect_pixel(sixteen, 5, y, 0.0f);
  }
  // 8 samples are a 4x2 grid: still half.
  expect_pixel(band_image(-1.0f, 4.5f, 8), 4, 3, 0.5f);
  // 3x3 samples sit at 1/6, 1/2, 5/6: the middle column lies on the edge,
  // outside a right edge (3 of 9 covered) and inside a left edge (6 of 9).
  expect_pixel(band_image(-1.0f, 4.5f, 9), 4, 3, 3.0f / 9.0f);
  expect_pixel(band_image(4.5f, 9.0f, 9), 4, 3, 6.0f / 9.0f);
}

Scene busy_scene() {
  Scene scene;
  scene.camera = perspective_camera(97, 61, 50.0f);
  Material a, b;
  a.kd = Rgb(0.7f, 0.3f, 0.2f);
  a.ks = Rgb(0.6f);
  a.n = 20.0f;
  b.kd = Rgb(0.2f, 0.5f, 0.8f);
  scene.materials = {a, b};
  scene.lights = {point_light({2, 3, 1}), point_light({-3, 1, 0}, Rgb(0.5f))};
  scene.ambient = Rgb(0.1f);
  Object sphere;
  sphere.materials = {0};
  sphere.mesh = make_uv_sphere(48, 24, 1.0f);
  sphere.world_from_object[3] = glm::vec4(0.3f, 0.0f, -4.0f, 1.0f);
  Object box;
  box.materials = {1};
  box.mesh = make_box(0.8f);
  box.world_from_object[3] = glm::vec4(-0.8f, -0.3f, -4.5f, 1.0f);
  scene.objects = {sphere, box};
  scene.render.samples = 4;
  return scene;
}

TEST(RasterRenderer, OutputIsIdenticalForAnyThreadCount) {
  Scene scene = busy_scene();
  for (Shading shading : {Shading::flat, Shading::gouraud, Shading::phong}) {
    scene.render.shading = shading;
    const Image one = render(scene, 1), two = render(scene, 2), three = render(scene, 3);
    ASSERT_EQ(one.pixels.size(), two.pixels.size());
    EXPECT_EQ(std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * sizeof(glm::vec4)), 0);
    EXPECT_EQ(std::memcmp(one.pixels.data(), three.pixels.data(), one.pixels.size() * sizeof(glm::vec4)), 0);
    int covered = 0;
    for (const glm::vec4& p : one.pixels) covered += p.a > 0.0f;
    EXPECT_GT(covered, 500);
  }
}

TEST(RasterRenderer, ReshadesFromTheKeptVisibilityBufferAfterMaterialEdits) {
  Scene scene = busy_scene();
  scene.render.shading = Shading::gouraud;
  const SceneGeometry g = build_scene_geometry(scene, scene.render.normal_weighting);
  RasterRenderer renderer;
  Progress progress;
  renderer.render(scene, g, progress);
  EXPECT_FALSE(renderer.last_render_reshaded_only());

  scene.materials[0].kd = Rgb(0.1f, 0.9f, 0.1f);
  scene.lights[0].color = Rgb(0.7f);
  renderer.invalidate(SceneChange::materials | SceneChange::lights);
  const Image edited = renderer.render(scene, g, progress);
  EXPECT_TRUE(renderer.last_render_reshaded_only());
  RasterRenderer fresh;
  const Image expected = fresh.render(scene, g, progress);
  EXPECT_EQ(std::memcmp(edited.pixels.data(), expected.pixels.data(), edited.pixels.size() * sizeof(glm::vec4)), 0);

  // A camera change rasterizes again, told or not.
  renderer.invalidate(SceneChange::camera);
  renderer.render(scene, g, progress);
  EXPECT_FALSE(renderer.last_render_reshaded_only());
  scene.camera.fov_y = 45.0f;
  renderer.render(scene, g, progress);
  EXPECT_FALSE(renderer.last_render_reshaded_only());
  scene.render.shading = Shading::phong;  // shading is not part of visibility
  renderer.render(scene, g, progress);
  EXPECT_TRUE(renderer.last_render_reshaded_only());
}

bool same_bits(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(glm::vec4)) == 0;
}

// A kept renderer after `scene` changed, against a fresh renderer.
void expect_fresh_image(RasterRenderer& kept, const Scene& scene, const SceneGeometry& g, const char* what) {
  Progress progress;
  const Image image = kept.render(scene, g, progress);
  RasterRenderer fresh;
  EXPECT_TRUE(same_bits(image, fresh.render(scene, g, progress))) << what;
}

// The OpenGL model with everything that enters the kept LightFactors: a
// spotlight with attenuation, per-light ambient terms (the kept ambient
// sum), a local viewer and two-sided lighting.
Scene opengl_busy_scene() {
  Scene scene = busy_scene();
  scene.render.model = Model::opengl;
  scene.render.local_viewer = true;
  scene.render.two_sided = true;
  scene.lights[0].ambient = Rgb(0.2f, 0.1f, 0.05f);
  scene.lights[0].attenuation = glm::vec3(1.0f, 0.2f, 0.05f);
  Light spot;
  spot.kind = SpotLight{{0.0f, 2.0f, -2.0f}, glm::normalize(glm::vec3(0.1f, -1.0f, -1.0f)), 35.0f, 4.0f};
  spot.ambient = Rgb(0.05f);
  scene.lights.push_back(spot);
  scene.materials[1].ks = Rgb(0.3f);
  scene.materials[1].n = 8.0f;
  return scene;
}

TEST(RasterRenderer, PhongReshadesMaterialEditsFromKeptLightFactorsBitForBit) {
  for (const Scene& base : {busy_scene(), opengl_busy_scene()}) {
    Scene scene = base;
    scene.render.shading = Shading::phong;
    const SceneGeometry g = build_scene_geometry(scene, scene.render.normal_weighting);
    RasterRenderer renderer;
    Progress progress;
    renderer.render(scene, g, progress);
    EXPECT_FALSE(renderer.last_render_used_kept_factors()) << "a fresh render keeps no factors";

    // The first re-shade stores the factors, the next ones read them.
    scene.materials[0].kd = Rgb(0.2f, 0.8f, 0.4f);
    renderer.invalidate(SceneChange::materials);
    expect_fresh_image(renderer, scene, g, "first material edit");
    EXPECT_FALSE(renderer.last_render_used_kept_factors());
    for (float n : {5.0f, 0.0f, 120.0f}) {
      scene.materials[0].n = n;
      scene.materials[0].ks = Rgb(0.9f, 0.5f, 0.2f);
      scene.materials[1].kd = Rgb(n / 200.0f);
      scene.materials[1].ks = Rgb(0.0f);
      renderer.invalidate(SceneChange::materials);
      expect_fresh_image(renderer, scene, g, "kd/ks/n edit from the kept factors");
      EXPECT_TRUE(renderer.last_render_used_kept_factors());
    }
    // Emission and ka enter only the unshadowed term.
    scene.materials[1].emission = Rgb(0.1f, 0.0f, 0.2f);
    scene.materials[1].ka = Rgb(0.9f);
    renderer.invalidate(SceneChange::materials);
    expect_fresh_image(renderer, scene, g, "emission and ka edit");
    EXPECT_TRUE(renderer.last_render_used_kept_factors());

    // A light edit, told or not, computes the factors again.
    scene.lights[1].kind = PointLight{{-2.0f, 2.0f, 1.0f}};
    expect_fresh_image(renderer, scene, g, "moved light, not told");
    EXPECT_FALSE(renderer.last_render_used_kept_factors());
    scene.materials[0].kd = Rgb(0.5f);
    expect_fresh_image(renderer, scene, g, "material edit after the light edit");
    EXPECT_TRUE(renderer.last_render_used_kept_factors());
    scene.render.model = scene.render.model == Model::phong ? Model::opengl : Model::phong;
    expect_fresh_image(renderer, scene, g, "other model");
    EXPECT_FALSE(renderer.last_render_used_kept_factors());
  }
}

TEST(RasterRenderer, ACancelledFactorPassLeavesNoFactorsToRead) {
  Scene scene = busy_scene();
  scene.render.shading = Shading::phong;
  const SceneGeometry g = build_scene_geometry(scene, scene.render.normal_weighting);
  RasterRenderer renderer;
  Progress progress;
  renderer.render(scene, g, progress);
  scene.materials[0].kd = Rgb(0.1f);
  std::atomic<int> cancel{1};
  Progress cancelled({}, &cancel);
  EXPECT_THROW(renderer.render(scene, g, cancelled), Error);
  scene.materials[0].kd = Rgb(0.9f);
  expect_fresh_image(renderer, scene, g, "after a cancelled factor pass");
  EXPECT_FALSE(renderer.last_render_used_kept_factors());
}

TEST(RasterRenderer, FactorsBeyondAQuarterOfTheMemoryCapAreNotKept) {
  Scene scene = busy_scene();  // 97 x 61 x 4 samples, 2 lights: 663 kB of factors
  scene.render.shading = Shading::phong;
  const SceneGeometry g = build_scene_geometry(scene, scene.render.normal_weighting);
  const std::uint64_t saved = memory_limit_bytes();
  set_memory_limit_bytes(std::uint64_t{1} << 20);
  RasterRenderer renderer;
  Progress progress;
  renderer.render(scene, g, progress);
  for (float kd : {0.3f, 0.6f}) {
    scene.materials[0].kd = Rgb(kd);
    expect_fresh_image(renderer, scene, g, "re-shade without kept factors");
    EXPECT_TRUE(renderer.last_render_reshaded_only());
    EXPECT_FALSE(renderer.last_render_used_kept_factors());
  }
  set_memory_limit_bytes(saved);
}

TEST(RasterRenderer, GouraudKeepsNeededVerticesOnlyForTheSameVisibilityAndSides) {
  Scene scene = opengl_busy_scene();
  scene.render.shading = Shading::gouraud;
  const SceneGeometry g = build_scene_geometry(scene, scene.render.normal_weighting);
  RasterRenderer renderer;
  Progress progress;
  renderer.render(scene, g, progress);
  for (float kd : {0.3f, 0.6f}) {
    scene.materials[0].kd = Rgb(kd, 0.2f, 0.1f);
    expect_fresh_image(renderer, scene, g, "Gouraud material edit");
    EXPECT_TRUE(renderer.last_render_reshaded_only());
  }
  // One-sided lighting needs no back colours: the sides needed change.
  scene.render.two_sided = false;
  expect_fresh_image(renderer, scene, g, "two-sided off");
  scene.render.two_sided = true;
  expect_fresh_image(renderer, scene, g, "two-sided on again");
  scene.camera.world_from_camera[3] = glm::vec4(0.2f, 0.1f, 0.3f, 1.0f);
  expect_fresh_image(renderer, scene, g, "moved camera");
}

TEST(RasterRenderer, CancelFlagStopsTheRender) {
  Scene scene = busy_scene();
  const SceneGeometry g = build_scene_geometry(scene, scene.render.normal_weighting);
  RasterRenderer renderer;
  std::atomic<int> flag{1};
  Progress cancelled_before({}, &flag);
  try {
    renderer.render(scene, g, cancelled_before);
    FAIL() << "expected Error(cancelled)";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::cancelled);
  }

  // Cancelling in the middle of a large render (the callback says stop on
  // its first report, ~10 ms in): the render throws soon after.
  Scene big;
  big.camera = perspective_camera(1280, 720, 40.0f);
  big.materials = {Material{}};
  big.lights = {point_light({3, 3, 3})};
  Object sphere;
  sphere.materials = {0};
  sphere.mesh = make_uv_sphere(700, 350, 1.0f);
  sphere.world_from_object[3] = glm::vec4(0.0f, 0.0f, -3.0f, 1.0f);
  big.objects = {sphere};
  big.render.shading = Shading::phong;
  big.render.samples = 4;
  const SceneGeometry big_geometry = build_scene_geometry(big, big.render.normal_weighting);
  using Clock = std::chrono::steady_clock;
  Clock::time_point asked;
  bool called = false;
  Progress progress(
      [&](double) {
        if (!called) asked = Clock::now();
        called = true;
        return false;
      },
      nullptr);
  try {
    renderer.render(big, big_geometry, progress);
    FAIL() << "expected Error(cancelled)";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::cancelled);
  }
  ASSERT_TRUE(called);
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - asked).count();
  std::printf("cancel took effect %.1f ms after it was asked for\n", ms);
  // Generous: this machine is shared; the design bound is one 32x32 tile or
  // one triangle chunk per worker.
  EXPECT_LT(ms, 1000.0);

  // The cancelled render left nothing half-made behind.
  Progress plain;
  const Image after = renderer.render(scene, g, plain);
  EXPECT_FALSE(renderer.last_render_reshaded_only());
  RasterRenderer fresh;
  const Image expected = fresh.render(scene, g, plain);
  EXPECT_EQ(std::memcmp(after.pixels.data(), expected.pixels.data(), after.pixels.size() * sizeof(glm::vec4)), 0);
}

TEST(RasterRenderer, ReportsOneRisingProgressWithinTheCallersStage) {
  Scene scene = busy_scene();
  const SceneGeometry g = build_scene_geometry(scene, scene.render.normal_weighting);
  for (Shading shading : {Shading::flat, Shading::gouraud, Shading::phong}) {
    scene.render.shading = shading;
    std::vector<double> seen;
    Progress progress(
        [&](double f) {
          seen.push_back(f);
          return true;
        },
        nullptr);
    progress.set_stage(0.25, 0.75);
    RasterRenderer renderer;
    renderer.render(scene, g, progress);
    ASSERT_FALSE(seen.empty());
    for (std::size_t i = 0; i < seen.size(); ++i) {
      EXPECT_GE(seen[i], 0.25);
      EXPECT_LE(seen[i], 0.75);
      if (i > 0) {
        EXPECT_GE(seen[i], seen[i - 1]) << shading_name(shading) << " report " << i;
      }
    }
    EXPECT_DOUBLE_EQ(seen.back(), 0.75);
    EXPECT_EQ(progress.stage_begin(), 0.25);  // the caller's stage is restored
    EXPECT_EQ(progress.stage_end(), 0.75);
  }
}

TEST(RasterRenderer, RejectsAMissingMaterial) {
  Scene scene = busy_scene();
  SceneGeometry g = build_scene_geometry(scene, scene.render.normal_weighting);
  g.triangle_material[7] = 9;
  RasterRenderer renderer;
  Progress progress;
  try {
    renderer.render(scene, g, progress);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("triangle_material[7]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

TEST(RasterRenderer, AreaLightsAreLitFromTheirCentreAndTheWarningSaysSo) {
  Highlight h;
  Scene s = h.scene;
  const SceneGeometry g = build_scene_geometry(s, s.render.normal_weighting);
  RasterRenderer renderer;
  Progress progress;
  const Image point = renderer.render(s, g, progress);
  EXPECT_EQ(renderer.warning(), "");
  s.lights.push_back(point_light({0.0f, 0.0f, 5.0f}, Rgb(0.0f)));
  s.lights[0].area = LightArea{};
  s.lights[1].area = LightArea{};
  const Image area = renderer.render(s, g, progress);
  EXPECT_EQ(renderer.warning(),
            "lights[0].area: the raster methods light from the light's centre (no soft shadows; ray trace for those) "
            "(+1 more)");
  EXPECT_EQ(std::memcmp(point.pixels.data(), area.pixels.data(), point.pixels.size() * sizeof(glm::vec4)), 0);
}

}  // namespace
}  // namespace illum
