// The OpenGL model end to end through Session and the rasterizer: the
// features that need a renderer (which side of a triangle is lit, lights tied
// to the camera, the sharp edge of a spot cone). Expected colours come from
// OpenGL 2.1 section 2.14.1, equation 2.4, written out here.
#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "core/geometry/camera_model.h"
#include "core/render/session.h"
#include "core/scene/look_at.h"
#include "core/scene/primitives.h"

namespace illum {
namespace {

// Equation 2.4 for one side at point p with unit normal n, the eye at `eye`
// (local viewer) or the eye-space (0,0,1) direction `backward` (infinite
// viewer); lights given in world space. Clamped to [0,1] like OpenGL's colours.
Rgb gl_equation(const Scene& s, const Material& m, glm::vec3 p, glm::vec3 n, glm::vec3 eye, glm::vec3 backward) {
  const Rgb ka = m.ka.value_or(m.kd);
  Rgb c = m.emission + ka * s.ambient;
  for (const Light& l : s.lights) {
    glm::vec3 vp;
    float att = 1.0f, spot = 1.0f;
    if (const auto* d = std::get_if<DirectionalLight>(&l.kind)) {
      vp = -d->direction;
    } else {
      const glm::vec3 pos = std::holds_alternative<PointLight>(l.kind) ? std::get<PointLight>(l.kind).position
                                                                        : std::get<SpotLight>(l.kind).position;
      vp = pos - p;
      const float dist = glm::length(vp);
      att = 1.0f / (l.attenuation.x + l.attenuation.y * dist + l.attenuation.z * dist * dist);
      if (const auto* sp = std::get_if<SpotLight>(&l.kind)) {
        const float cos_angle = glm::dot(-glm::normalize(vp), glm::normalize(sp->direction));
        spot = cos_angle >= std::cos(glm::radians(sp->cutoff)) ? std::pow(std::max(cos_angle, 0.0f), sp->exponent)
                                                                : 0.0f;
      }
    }
    const glm::vec3 L = glm::normalize(vp);
    const glm::vec3 v = s.render.local_viewer ? glm::normalize(eye - p) : backward;
    const float n_dot_l = glm::dot(n, L);
    const glm::vec3 h = glm::normalize(L + v);
    Rgb term = ka * l.ambient + std::max(n_dot_l, 0.0f) * m.kd * l.diffuse.value_or(l.color);
    if (n_dot_l > 0.0f) term += std::pow(std::max(glm::dot(n, h), 0.0f), m.n) * m.ks * l.specular.value_or(l.color);
    c += att * spot * term;
  }
  return glm::clamp(c, Rgb(0.0f), Rgb(1.0f));
}

Scene base_scene(int width, int height) {
  Scene s;
  s.render.method = Method::raster;
  s.render.model = Model::opengl;
  s.camera.width = width;
  s.camera.height = height;
  s.camera.fov_y = 40.0f;
  s.camera.near = 0.1f;
  s.camera.far = 100.0f;
  s.ambient = {0.05f, 0.06f, 0.07f};
  Material m;
  m.name = "paint";
  m.kd = {0.5f, 0.4f, 0.3f};
  m.ka = Rgb(0.3f, 0.2f, 0.4f);
  m.ks = {0.4f, 0.5f, 0.6f};
  m.n = 12.0f;
  m.emission = {0.01f, 0.02f, 0.03f};
  s.materials = {m};
  return s;
}

Object object(const char* name, Mesh mesh, glm::mat4 world_from_object = glm::mat4(1.0f)) {
  Object o;
  o.name = name;
  o.materials = {0};
  o.world_from_object = world_from_object;
  o.mesh = std::move(mesh);
  return o;
}

Light directional(glm::vec3 direction, Rgb diffuse, Rgb specular, Rgb ambient) {
  Light l;
  l.kind = DirectionalLight{glm::normalize(direction)};
  l.diffuse = diffuse;
  l.specular = specular;
  l.ambient = ambient;
  return l;
}

Image render(const Scene& s) {
  Progress progress;
  return Session(s).render(RenderOverrides{}, progress);
}

void expect_rgb_near(const glm::vec4& got, const Rgb& want, float tol, const std::string& what) {
  EXPECT_NEAR(got.r, want.r, tol) << what;
  EXPECT_NEAR(got.g, want.g, tol) << what;
  EXPECT_NEAR(got.b, want.b, tol) << what;
}

// A square facing +Z seen from below (its back), one light on each side.
// One-sided (GL_LIGHT_MODEL_TWO_SIDE false) lights the back face with the
// FRONT normal: only the light above counts. Two-sided lights it with the
// reversed normal: only the light below counts. Directional lights and the
// infinite viewer make the colour the same over the whole square, in every
// shading method.
TEST(OpenGLRaster, BackFacesOneSidedUseFrontNormalTwoSidedReverseIt) {
  for (bool two_sided : {false, true}) {
    for (Shading shading : {Shading::flat, Shading::gouraud, Shading::phong}) {
      Scene s = base_scene(64, 48);
      s.render.two_sided = two_sided;
      s.render.shading = shading;
      s.camera.world_from_camera = look_at_matrix({0.3f, 0.2f, -3.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
      s.objects = {object("square", make_grid(2, 2, 6.0f, 6.0f))};
      s.lights = {directional({0.3f, 0.2f, -1.0f}, {0.9f, 0.8f, 0.7f}, {0.6f, 0.6f, 0.6f}, {0.1f, 0.0f, 0.0f}),
                  directional({-0.2f, 0.4f, 1.0f}, {0.2f, 0.5f, 0.9f}, {0.7f, 0.3f, 0.2f}, {0.0f, 0.1f, 0.0f})};
      const glm::vec3 backward = glm::normalize(glm::vec3(s.camera.world_from_camera[2]));
      const glm::vec3 normal = two_sided ? glm::vec3(0.0f, 0.0f, -1.0f) : glm::vec3(0.0f, 0.0f, 1.0f);
      const Rgb want = gl_equation(s, s.materials[0], glm::vec3(0.0f), normal, glm::vec3(0.0f), backward);
      const Image image = render(s);
      for (const glm::vec4& px : image.pixels) ASSERT_EQ(px.a, 1.0f) << "the square fills the view";
      const std::string what = std::string(two_sided ? "two-sided " : "one-sided ") + shading_name(shading);
      expect_rgb_near(image.at(5, 5), want, 1e-5f, what);
      expect_rgb_near(image.at(40, 30), want, 1e-5f, what);
      // The two sides really differ (the test distinguishes them).
      const Rgb other = gl_equation(s, s.materials[0], glm::vec3(0.0f), -normal, glm::vec3(0.0f), backward);
      EXPECT_GT(glm::length(other - want), 0.1f) << what;
    }
  }
}

// A sphere seen through an odd-sized image, so the middle pixel's ray is the
// view axis and hits the sphere where the normal points at the eye.
Scene headlight_scene(bool eye_space) {
  Scene s = base_scene(101, 101);
  s.render.shading = Shading::phong;
  s.render.local_viewer = true;
  s.objects = {object("ball", make_uv_sphere(256, 128))};
  Light l;
  l.kind = PointLight{eye_space ? glm::vec3(0.0f) : glm::vec3(0.0f, -4.0f, 0.0f)};
  l.eye_space = eye_space;
  l.diffuse = Rgb(0.8f, 0.7f, 0.6f);
  l.specular = Rgb(0.5f);
  l.ambient = Rgb(0.05f);
  l.attenuation = {0.5f, 0.1f, 0.02f};
  s.lights = {l};
  return s;
}

// The miner's-helmet light: an eye_space light at the eye goes wherever the
// camera goes, so the middle pixel is lit head-on from every camera position;
// the same light given in world space stays behind.
TEST(OpenGLRaster, EyeSpaceLightFollowsTheCamera) {
  const glm::vec3 eyes[] = {{0.0f, -4.0f, 0.0f}, {4.0f, 0.0f, 0.0f}, {-2.0f, 2.0f, 2.8284271f}};
  for (bool eye_space : {true, false}) {
    Scene s = headlight_scene(eye_space);
    Session session(s);
    for (const glm::vec3& eye : eyes) {
      Camera camera = s.camera;
      camera.world_from_camera = look_at_matrix(eye, glm::vec3(0.0f), {0.0f, 0.0f, 1.0f});
      session.set_camera(camera);
      Progress progress;
      const Image image = session.render(RenderOverrides{}, progress);
      // The ray through the middle pixel hits the unit sphere at p = eye/|eye|.
      const glm::vec3 p = glm::normalize(eye);
      Scene world = s;
      world.camera = camera;
      if (eye_space) {
        // In world space the light is at the eye.
        world.lights[0].kind = PointLight{eye};
        world.lights[0].eye_space = false;
      }
      const glm::vec3 backward = glm::normalize(glm::vec3(camera.world_from_camera[2]));
      const Rgb want = gl_equation(world, s.materials[0], p, p, eye, backward);
      expect_rgb_near(image.at(50, 50), want, 2e-3f, eye_space ? "eye-space light" : "world light");
      // Head-on: N.L = 1 and N.H = 1 at 3 units from the light.
      const float att = 1.0f / (0.5f + 0.1f * 3.0f + 0.02f * 9.0f);
      const Material& m = s.materials[0];
      const Rgb head_on =
          m.emission + *m.ka * s.ambient + att * (*m.ka * Rgb(0.05f) + m.kd * Rgb(0.8f, 0.7f, 0.6f) + m.ks * Rgb(0.5f));
      if (eye_space || eye == eyes[0]) {
        expect_rgb_near(image.at(50, 50), head_on, 2e-3f, "head-on");
      } else {
        // Seen from elsewhere, the world light no longer lights this point head-on.
        EXPECT_LT(image.at(50, 50).r, head_on.r - 0.1f);
      }
    }
  }
}

// A spot cone meeting a wall square-on, Phong shading (the model per pixel):
// inside the cone every pixel matches equation 2.4 with the spot factor
// max(-L.D,0)^exponent, outside it only the ambient and emission terms remain
// (the spot factor also removes the light's ambient term), and the edge is
// sharp: pixels whose point is more than 0.25 degrees from the cutoff cone
// are checked on their side of it.
TEST(OpenGLRaster, SpotEdgeIsSharpAndFollowsEquation) {
  Scene s = base_scene(160, 120);
  s.render.shading = Shading::phong;
  s.render.local_viewer = true;
  s.camera.world_from_camera = look_at_matrix({0.4f, 0.3f, 5.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
  s.objects = {object("wall", make_grid(8, 8, 10.0f, 10.0f))};
  Light l;
  const float cutoff = 20.0f;
  const glm::vec3 spot_position{0.5f, -0.3f, 3.0f};
  const glm::vec3 axis = glm::normalize(glm::vec3(-0.1f, 0.05f, -1.0f));
  l.kind = SpotLight{spot_position, axis, cutoff, 4.0f};
  l.diffuse = Rgb(0.9f);
  l.specular = Rgb(0.8f);
  l.ambient = Rgb(0.2f, 0.1f, 0.0f);
  l.attenuation = {0.8f, 0.05f, 0.01f};
  s.lights = {l};
  const Image image = render(s);
  const CameraModel camera(s.camera, s.camera.width, s.camera.height);
  const glm::vec3 backward = camera.backward();
  int inside = 0, outside = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Ray ray = camera.primary_ray(float(x) + 0.5f, float(y) + 0.5f);
      const float t = -ray.origin.z / ray.direction.z;  // the wall is z = 0
      const glm::vec3 p = ray.origin + t * ray.direction;
      const float angle = glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(p - spot_position), axis), -1.0f, 1.0f)));
      if (std::abs(angle - cutoff) < 0.25f) continue;
      const Rgb want = gl_equation(s, s.materials[0], p, {0.0f, 0.0f, 1.0f}, camera.eye(), backward);
      (angle < cutoff ? inside : outside)++;
      expect_rgb_near(image.at(x, y), want, 1e-4f, "pixel " + std::to_string(x) + "," + std::to_string(y));
      if (angle > cutoff) {
        const Material& m = s.materials[0];
        expect_rgb_near(image.at(x, y), m.emission + *m.ka * s.ambient, 1e-5f, "outside the cone");
      }
    }
  EXPECT_GT(inside, 2000);
  EXPECT_GT(outside, 2000);
}

}  // namespace
}  // namespace illum
