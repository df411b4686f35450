#include "core/raytrace/ray_tracer.h"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <unistd.h>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/geometry/scene_geometry.h"
#include "core/raytrace/optics.h"
#include "core/scene/look_at.h"
#include "core/scene/primitives.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"
#include "tests/support/checker_floor_scene.h"

namespace illum {
namespace {

constexpr float kTol = 1e-5f;

// A planar quad p0 p1 p2 p3, counter-clockwise seen from the front, with the
// face normal at every vertex.
Mesh quad(glm::vec3 p0, glm::vec3 p1, glm::vec3 p2, glm::vec3 p3) {
  Mesh m;
  m.positions = {p0, p1, p2, p3};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  const glm::vec3 n = glm::normalize(glm::cross(p1 - p0, p2 - p0));
  m.normals.assign(4, n);
  return m;
}

Mesh triangle(glm::vec3 p0, glm::vec3 p1, glm::vec3 p2) {
  Mesh m;
  m.positions = {p0, p1, p2};
  m.triangles = {{0, 1, 2}};
  m.normals.assign(3, glm::normalize(glm::cross(p1 - p0, p2 - p0)));
  return m;
}

// Axis-aligned quads facing along +-axis at `at`, spanning [lo, hi] in the
// other two coordinates (in cyclic order after the axis).
Mesh facing_z(float z, float lo, float hi, bool up) {
  return up ? quad({lo, lo, z}, {hi, lo, z}, {hi, hi, z}, {lo, hi, z})
            : quad({lo, lo, z}, {lo, hi, z}, {hi, hi, z}, {hi, lo, z});
}
Mesh facing_x(float x, float lo, float hi, bool plus) {
  return plus ? quad({x, lo, lo}, {x, hi, lo}, {x, hi, hi}, {x, lo, hi})
              : quad({x, lo, lo}, {x, lo, hi}, {x, hi, hi}, {x, hi, lo});
}

std::size_t add_material(Scene& s, Material m) {
  m.name = "m" + std::to_string(s.materials.size());
  s.materials.push_back(m);
  return s.materials.size() - 1;
}

void add_object(Scene& s, Mesh mesh, std::size_t material) {
  Object o;
  o.name = "o" + std::to_string(s.objects.size());
  o.materials = {static_cast<std::uint32_t>(material)};
  o.mesh = std::move(mesh);
  s.objects.push_back(std::move(o));
}

Material matte(Rgb kd) {
  Material m;
  m.kd = kd;
  m.ks = Rgb(0.0f);
  return m;
}

Material black_with(float reflect, float transmit, float ior = 1.0f, Rgb tint = Rgb(1.0f)) {
  Material m;
  m.kd = Rgb(0.0f);
  m.ks = Rgb(0.0f);
  m.reflect = Rgb(reflect);
  m.transmit = transmit;
  m.ior = ior;
  m.tint = tint;
  return m;
}

Light directional(glm::vec3 direction, Rgb color = Rgb(1.0f)) {
  Light l;
  l.kind = DirectionalLight{glm::normalize(direction)};
  l.color = color;
  return l;
}

Light point(glm::vec3 position, Rgb color = Rgb(1.0f)) {
  Light l;
  l.kind = PointLight{position};
  l.color = color;
  return l;
}

// Orthographic camera at `eye` looking at `target`, w x h pixels.
void ortho_camera(Scene& s, glm::vec3 eye, glm::vec3 target, glm::vec3 up, int w = 9, int h = 9) {
  s.camera.projection = Camera::Projection::orthographic;
  s.camera.world_from_camera = look_at_matrix(eye, target, up);
  s.camera.ortho_height = 0.5f;
  s.camera.width = w;
  s.camera.height = h;
}

void perspective_camera(Scene& s, glm::vec3 eye, glm::vec3 target, glm::vec3 up, int w = 9, int h = 9) {
  s.camera.projection = Camera::Projection::perspective;
  s.camera.world_from_camera = look_at_matrix(eye, target, up);
  s.camera.fov_y = 10.0f;
  s.camera.width = w;
  s.camera.height = h;
}

Image render(const Scene& s, int threads = 1) {
  Scene copy = s;
  copy.render.method = Method::raytrace;
  copy.render.threads = threads;
  const SceneGeometry g = build_scene_geometry(copy, NormalWeighting::equal);
  RayTracer tracer;
  Progress progress;
  return tracer.render(copy, g, progress);
}

Rgb rgb(const glm::vec4& c) { return Rgb(c); }

void expect_rgb_near(const Rgb& actual, const Rgb& expected, float tol = kTol) {
  EXPECT_NEAR(actual.r, expected.r, tol);
  EXPECT_NEAR(actual.g, expected.g, tol);
  EXPECT_NEAR(actual.b, expected.b, tol);
}

// Traces one ray through a scene with the Whitted integrator.
struct SingleRay {
  Scene scene;
  SceneGeometry geometry;
  std::unique_ptr<RayScene> rays;
  std::unique_ptr<Illumination> illumination;

  explicit SingleRay(Scene s) : scene(std::move(s)) {
    geometry = build_scene_geometry(scene, NormalWeighting::equal);
    rays = std::make_unique<RayScene>(geometry);
    illumination = std::make_unique<Illumination>(scene);
  }
  Rgb trace(glm::vec3 origin, glm::vec3 direction, RayCounts* counts = nullptr) {
    RayCounts local;
    const WhittedIntegrator integrator(scene, geometry, *rays, *illumination);
    return integrator.trace({origin, glm::normalize(direction)}, 0, counts ? *counts : local);
  }
};

// --- Optics ---

TEST(Optics, FresnelMatchesTheSineAndTangentForms) {
  // Fresnel's equations in the form r_s = -sin(i - t)/sin(i + t),
  // r_p = tan(i - t)/tan(i + t) (Born & Wolf 1.5.2), with sin t from Snell.
  const float n1 = 1.0f, n2 = 1.5f;
  for (float deg : {5.0f, 20.0f, 45.0f, 56.0f, 70.0f, 85.0f}) {
    const double i = deg * M_PI / 180.0;
    const double t = std::asin(n1 / n2 * std::sin(i));
    const double rs = -std::sin(i - t) / std::sin(i + t);
    const double rp = std::tan(i - t) / std::tan(i + t);
    EXPECT_NEAR(fresnel_reflectance(static_cast<float>(std::cos(i)), n1, n2), 0.5 * (rs * rs + rp * rp), 1e-5)
        << deg;
  }
  // Normal incidence: ((n1 - n2) / (n1 + n2))^2 = 0.04 for glass.
  EXPECT_NEAR(fresnel_reflectance(1.0f, 1.0f, 1.5f), 0.04f, 1e-6f);
  EXPECT_NEAR(fresnel_reflectance(1.0f, 1.5f, 1.0f), 0.04f, 1e-6f);
  // Grazing incidence reflects everything; so does glass past the critical angle.
  EXPECT_NEAR(fresnel_reflectance(0.0f, 1.0f, 1.5f), 1.0f, 1e-6f);
  EXPECT_EQ(fresnel_reflectance(std::cos(glm::radians(45.0f)), 1.5f, 1.0f), 1.0f);
}

TEST(Optics, RefractionObeysSnellsLaw) {
  const glm::vec3 n(0, 0, 1);
  const float phi = glm::radians(50.0f);
  const glm::vec3 d(std::sin(phi), 0.0f, -std::cos(phi));
  const auto t = refract_direction(d, n, 1.0f / 1.33f);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(glm::length(*t), 1.0f, 1e-6f);
  // n sin(phi) = n' sin(phi'), same plane, bent towards the normal.
  EXPECT_NEAR(1.0f * std::sin(phi), 1.33f * t->x, 1e-6f);
  EXPECT_NEAR(t->y, 0.0f, 1e-7f);
  EXPECT_LT(t->z, 0.0f);
  // Leaving glass (n = 1.5) at 45 degrees exceeds asin(1/1.5) = 41.8 degrees.
  EXPECT_FALSE(refract_direction(glm::normalize(glm::vec3(1, 0, -1)), n, 1.5f).has_value());
  EXPECT_TRUE(refract_direction(glm::normalize(glm::vec3(1, 0, -1)), n, 1.2f).has_value());
}

// --- Whitted ray tracing ---

// A mirror at 45 degrees turns the camera's view onto a matte wall; the
// mirror pixel shows exactly the wall's colour Ia kd + Ip kd cos(phi).
TEST(RayTracer, MirrorShowsTheMirroredObjectsColourExactly) {
  Scene s;
  s.ambient = Rgb(0.2f);
  s.background = Rgb(0.9f, 0.0f, 0.9f);
  const Rgb kd(0.6f, 0.3f, 0.1f);
  const Rgb ip(0.8f, 0.7f, 0.9f);
  // Mirror in the plane x = z facing (-1, 0, 1), x in [-1, 1].
  add_object(s, quad({-1, -1, -1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, -1}), add_material(s, black_with(1.0f, 0.0f)));
  add_object(s, facing_x(-5.0f, -5.0f, 5.0f, true), add_material(s, matte(kd)));
  // Light travelling along (-1, 0, -1): the wall's N.L is cos 45 degrees, and
  // its feelers run parallel to the mirror.
  s.lights.push_back(directional({-1, 0, -1}, ip));
  ortho_camera(s, {0, 0, 10}, {0, 0, 0}, {0, 1, 0});
  const Image img = render(s);
  const Rgb expected = s.ambient * kd + ip * kd * std::sqrt(0.5f);
  expect_rgb_near(rgb(img.at(4, 4)), expected);
  EXPECT_EQ(img.at(4, 4).a, 1.0f);
}

// A point light above the floor, an opaque blocker between: inside the
// shadow the floor is exactly the unshadowed term, in both models.
TEST(RayTracer, ShadowInsideIsExactlyTheAmbientTerm) {
  for (Model model : {Model::phong, Model::opengl}) {
    Scene s;
    s.render.model = model;
    s.ambient = Rgb(0.15f, 0.2f, 0.25f);
    Material floor = matte(Rgb(0.5f, 0.6f, 0.7f));
    floor.ks = Rgb(0.3f);
    floor.n = 10.0f;
    floor.ka = Rgb(0.4f, 0.3f, 0.2f);
    floor.emission = Rgb(0.01f, 0.02f, 0.03f);
    add_object(s, facing_z(0.0f, -10.0f, 10.0f, true), add_material(s, floor));
    add_object(s, facing_z(2.0f, -1.0f, 1.0f, true), add_material(s, matte(Rgb(0.9f))));
    Light l = point({0, 0, 5});
    l.ambient = Rgb(0.1f, 0.05f, 0.0f);
    s.lights.push_back(l);
    // Looking at the floor under the blocker from the side, below it.
    perspective_camera(s, {6, 0, 1}, {0, 0, 0}, {0, 0, 1});
    const Image img = render(s);
    // Phong: Ia kd. OpenGL: e + ka a_global + att ka a_light (att = 1).
    const Rgb expected = model == Model::phong ? s.ambient * floor.kd
                                               : floor.emission + *floor.ka * s.ambient + *floor.ka * l.ambient;
    expect_rgb_near(rgb(img.at(4, 4)), expected, 1e-6f);
    // Far from the blocker the light reaches the floor.
    s.objects.pop_back();
    const Image lit = render(s);
    EXPECT_GT(lit.at(4, 4).r, expected.r + 0.1f);
  }
}

// A slab of glass (thickness h, index n) between a ray and a striped
// backdrop moves the hit along x by h (tan(phi) - tan(phi')): the lateral
// displacement D = h sin(phi - phi') / cos(phi') divided by cos(phi).
TEST(RayTracer, GlassSlabDisplacesARayBySnellsLaw) {
  Scene s;
  s.ambient = Rgb(1.0f);  // the backdrop shows exactly its kd
  const float h = 0.5f, ior = 1.5f;
  // Slab z in [0, h]: top facing +z, bottom facing -z, (open sides far away).
  const std::size_t glass = add_material(s, black_with(0.0f, 1.0f, ior));
  add_object(s, facing_z(h, -50.0f, 50.0f, true), glass);
  add_object(s, facing_z(0.0f, -50.0f, 50.0f, false), glass);
  // Backdrop at z = -1: 2000 strips of width 0.002 over x in [-2, 2], each
  // coloured by its index.
  const int strips = 2000;
  const float x0 = -2.0f, width = 4.0f / strips;
  Mesh backdrop;
  for (int i = 0; i < strips; ++i) {
    const float a = x0 + width * i, b = a + width;
    const std::uint32_t k = static_cast<std::uint32_t>(backdrop.positions.size());
    backdrop.positions.insert(backdrop.positions.end(), {{a, -5, -1}, {b, -5, -1}, {b, 5, -1}, {a, 5, -1}});
    backdrop.triangles.push_back({k, k + 1, k + 2});
    backdrop.triangles.push_back({k, k + 2, k + 3});
    backdrop.material_indices.push_back(static_cast<std::uint32_t>(i));
    backdrop.material_indices.push_back(static_cast<std::uint32_t>(i));
  }
  backdrop.normals.assign(backdrop.positions.size(), glm::vec3(0, 0, 1));
  Object o;
  o.name = "backdrop";
  for (int i = 0; i < strips; ++i) {
    o.materials.push_back(static_cast<std::uint32_t>(
        add_material(s, matte(Rgb((i % 50 + 0.5f) / 50.0f, (i / 50 + 0.5f) / 50.0f, 0.25f)))));
  }
  o.mesh = std::move(backdrop);
  s.objects.push_back(std::move(o));
  auto strip_centre = [&](const Rgb& c) {
    const int i = static_cast<int>(std::floor(c.g * 50.0f)) * 50 + static_cast<int>(std::floor(c.r * 50.0f));
    return x0 + width * (i + 0.5f);
  };

  SingleRay tracer(s);
  for (float deg : {0.0f, 20.0f, 45.0f, 60.0f}) {
    const float phi = glm::radians(deg);
    const glm::vec3 d(std::sin(phi), 0.0f, -std::cos(phi));
    // Enters the slab's top at x = -0.5.
    const glm::vec3 origin = glm::vec3(-0.5f, 0.0f, h) - d / std::cos(phi);
    const float x_straight = -0.5f + (h + 1.0f) * std::tan(phi);
    const float phi_t = std::asin(std::sin(phi) / ior);
    const float displacement = h * std::sin(phi - phi_t) / std::cos(phi_t);
    const float expected = x_straight - displacement / std::cos(phi);
    const Rgb c = tracer.trace(origin, d);
    EXPECT_NEAR(strip_centre(c), expected, width) << deg << " degrees";
    if (deg > 0.0f) {
      EXPECT_GT(x_straight - strip_centre(c), 5.0f * width);
    }
  }
}

// A right-angle prism: a ray entering a leg face straight on meets the
// hypotenuse at 45 degrees. For n = 1.5 (critical angle 41.8 degrees) it
// reflects totally down through the other leg onto the floor; for n = 1.2
// (critical angle 56.4 degrees) it leaves through the hypotenuse onto the wall.
TEST(RayTracer, RayInsideGlassPastTheCriticalAngleReflectsTotally) {
  for (float ior : {1.5f, 1.2f}) {
    Scene s;
    s.ambient = Rgb(1.0f);
    s.background = Rgb(0.5f);
    const Rgb tint(1.0f, 0.8f, 0.6f);
    const std::size_t glass = add_material(s, black_with(0.0f, 1.0f, ior, tint));
    // Cross-section A = (0,0), B = (1,0), C = (0,1) in (x, z), y in [-1, 1].
    // Every face has its own vertices so that the normals are flat.
    const glm::vec3 a0(0, -1, 0), b0(1, -1, 0), c0(0, -1, 1), a1(0, 1, 0), b1(1, 1, 0), c1(0, 1, 1);
    add_object(s, triangle(a0, b0, c0), glass);     // cap y = -1, facing -y
    add_object(s, triangle(a1, c1, b1), glass);     // cap y = 1, facing +y
    add_object(s, quad(a0, a1, b1, b0), glass);     // leg z = 0, facing -z
    add_object(s, quad(a0, c0, c1, a1), glass);     // leg x = 0, facing -x
    add_object(s, quad(b0, b1, c1, c0), glass);     // hypotenuse, facing (1, 0, 1)
    const Rgb floor_kd(0.2f, 0.9f, 0.4f), wall_kd(0.7f, 0.1f, 0.3f);
    add_object(s, facing_z(-2.0f, -5.0f, 2.9f, true), add_material(s, matte(floor_kd)));
    add_object(s, facing_x(3.0f, -5.0f, 5.0f, false), add_material(s, matte(wall_kd)));
    SingleRay tracer(s);
    // Check the prism's faces point outwards as intended.
    for (std::size_t i = 0; i < 8; ++i) {
      const glm::vec3 n = tracer.geometry.face_normals[i];
      const glm::vec3 c = (tracer.geometry.positions[tracer.geometry.triangles[i].x] +
                           tracer.geometry.positions[tracer.geometry.triangles[i].y] +
                           tracer.geometry.positions[tracer.geometry.triangles[i].z]) / 3.0f;
      ASSERT_GT(glm::dot(n, c - glm::vec3(0.33f, 0.0f, 0.33f)), 0.0f) << i;
    }
    RayCounts counts;
    const Rgb c = tracer.trace({-1.0f, 0.0f, 0.3f}, {1, 0, 0}, &counts);
    // Entering and leaving each tint once; the total reflection does not.
    if (ior == 1.5f) {
      expect_rgb_near(c, floor_kd * tint * tint);
      EXPECT_EQ(counts.reflection, 1u);
    } else {
      expect_rgb_near(c, wall_kd * tint * tint);
      EXPECT_EQ(counts.reflection, 0u);
    }
    EXPECT_EQ(counts.transmission, 2u);
  }
}

// Two parallel partial mirrors A (below, looked at) and B (above): with only
// ambient light La = Ia kd_A and Lb = Ia kd_B, depth 0 gives La, depth 1
// La + rA Lb, depth 2 La + rA Lb + rA rB La, depth 3 adds rA rB rA Lb.
TEST(RayTracer, RecursionDepthsGiveTheDocumentedSums) {
  Scene s;
  s.ambient = Rgb(0.5f);
  s.background = Rgb(0.3f);  // must not appear: cut-off rays are black
  const float ra = 0.5f, rb = 0.25f;
  Material a = black_with(ra, 0.0f), b = black_with(rb, 0.0f);
  a.kd = Rgb(0.4f, 0.2f, 0.6f);
  b.kd = Rgb(0.8f, 0.6f, 0.2f);
  add_object(s, facing_z(0.0f, -100.0f, 100.0f, true), add_material(s, a));
  add_object(s, facing_z(2.0f, -100.0f, 100.0f, false), add_material(s, b));
  ortho_camera(s, {0, 0, 1}, {0, 0, 0}, {0, 1, 0});
  const Rgb la = s.ambient * a.kd, lb = s.ambient * b.kd;
  const Rgb sums[] = {la, la + ra * lb, la + ra * lb + ra * rb * la, la + ra * lb + ra * rb * la + ra * rb * ra * lb};
  for (int depth = 0; depth < 4; ++depth) {
    s.render.max_depth = depth;
    expect_rgb_near(rgb(render(s).at(4, 4)), sums[depth]);
  }
  // A ray that leaves the scene returns the background.
  s.objects.pop_back();
  s.render.max_depth = 5;
  expect_rgb_near(rgb(render(s).at(4, 4)), la + ra * s.background);
}

// A coloured mirror (a metal: reflect = its colour) weights each channel of
// the reflected light by its own reflectance: La + rho_rg * Lb per channel.
TEST(RayTracer, ColouredReflectionWeighsEachChannel) {
  Scene s;
  s.ambient = Rgb(0.5f);
  const Rgb gold(1.0f, 0.766f, 0.336f);
  Material a = black_with(0.0f, 0.0f), b = matte(Rgb(0.8f, 0.6f, 0.9f));
  a.reflect = gold;
  add_object(s, facing_z(0.0f, -100.0f, 100.0f, true), add_material(s, a));
  add_object(s, facing_z(2.0f, -100.0f, 100.0f, false), add_material(s, b));
  ortho_camera(s, {0, 0, 1}, {0, 0, 0}, {0, 1, 0});
  expect_rgb_near(rgb(render(s).at(4, 4)), gold * s.ambient * b.kd);
}

// Two perfect mirrors facing each other at the deepest supported recursion:
// A (La = 0.001) is hit at depths 0, 2, ..., 1000, i.e. 501 times.
TEST(RayTracer, DeepestSupportedRecursionCompletesAndDeeperIsRefused) {
  Scene s;
  s.ambient = Rgb(1.0f);
  Material a = black_with(1.0f, 0.0f), b = black_with(1.0f, 0.0f);
  a.kd = Rgb(0.001f);
  add_object(s, facing_z(0.0f, -100.0f, 100.0f, true), add_material(s, a));
  add_object(s, facing_z(2.0f, -100.0f, 100.0f, false), add_material(s, b));
  ortho_camera(s, {0, 0, 1}, {0, 0, 0}, {0, 1, 0}, 2, 2);
  s.render.max_depth = RayTracer::kMaxSupportedDepth;
  EXPECT_NEAR(render(s, 2).at(0, 0).r, 0.501f, 1e-4f);
  s.render.max_depth = RayTracer::kMaxSupportedDepth + 1;
  try {
    render(s);
    FAIL() << "expected unsupported";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::unsupported);
    EXPECT_NE(std::string(e.what()).find("render.max_depth"), std::string::npos);
  }
}

// A transmissive sheet between a directional light and the floor: the
// shadow carries the sheet's transmit * tint, one factor per sheet.
TEST(RayTracer, TransmissiveOccluderShadowCarriesItsTint) {
  Scene s;
  s.ambient = Rgb(0.1f);
  const Rgb kd(0.6f, 0.7f, 0.8f);
  const Rgb tint(1.0f, 0.5f, 0.25f);
  const float transmit = 0.5f;
  add_object(s, facing_z(0.0f, -10.0f, 10.0f, true), add_material(s, matte(kd)));
  const std::size_t sheet = add_material(s, black_with(0.0f, transmit, 1.0f, tint));
  add_object(s, facing_z(1.0f, -2.0f, 2.0f, true), sheet);
  s.lights.push_back(directional({0, 0, -1}));
  perspective_camera(s, {6, 0, 0.5f}, {0, 0, 0}, {0, 0, 1});
  const Rgb one = s.ambient * kd + kd * (transmit * tint);
  expect_rgb_near(rgb(render(s).at(4, 4)), one);
  // A second sheet above multiplies its factor in.
  add_object(s, facing_z(1.5f, -2.0f, 2.0f, false), sheet);
  const Rgb two = s.ambient * kd + kd * (transmit * tint) * (transmit * tint);
  expect_rgb_near(rgb(render(s).at(4, 4)), two);
}

// A glass slab (top z = 1.2 facing up, bottom z = 1 facing down, both
// 20 x 20) over a matte floor lit by ambient light only (Lf = Ia kd), the
// background B above. A ray entering the top at angle phi meets both faces
// at the same pair of angles (phi outside, phi' inside), so each face
// reflects the same R and transmits the same T in either direction:
//   without Fresnel  R = reflect, T = transmit
//   with Fresnel     R = reflect + F transmit, T = (1 - F) transmit,
// F = F(phi, 1 -> n) = F(phi', n -> 1) (Fresnel's reflectance is the same
// both ways through a boundary). Summing the paths, each internal bounce a
// factor R:
//   I = R B + T^2 (Lf + R B + R^2 Lf + R^3 B + ...)
//     = R B + T^2 (Lf + R B) / (1 - R^2)             (all depths)
// and for max_depth d the series stops at the term of depth d (Lf is
// reached at depth 2 + 2k, B through the top at depth 3 + 2k). At normal
// incidence with reflect 0 this is the textbook slab transmittance
// T^2 / (1 - R^2) = (1 - F)^2 / (1 - F^2) = (1 - F) / (1 + F) on Lf.
struct SlabCase {
  float reflect, transmit;
  bool fresnel;
};

Rgb slab_closed_form(float r, float t, const Rgb& lf, const Rgb& b, int max_depth) {
  if (max_depth < 0) return r * b + t * t * (lf + r * b) / (1.0f - r * r);
  Rgb sum = max_depth >= 1 ? r * b : Rgb(0.0f);
  float w = t * t;  // the path weight of the term at depth 2 + k
  for (int depth = 2; depth <= max_depth; ++depth, w *= r) sum += w * ((depth % 2 == 0) ? lf : b);
  return sum;
}

TEST(RayTracer, SlabTransmitsAndReflectsTheClosedFormEnergy) {
  const float ior = 1.5f;
  const Rgb floor_kd(0.2f, 0.5f, 0.9f), sky(0.6f, 0.3f, 0.1f);
  for (const SlabCase c : {SlabCase{0.0f, 1.0f, false}, SlabCase{0.2f, 0.7f, false}, SlabCase{0.0f, 1.0f, true},
                           SlabCase{0.1f, 0.9f, true}}) {
    for (int max_depth : {5, 200}) {
      Scene s;
      s.ambient = Rgb(1.0f);
      s.background = sky;
      s.render.max_depth = max_depth;
      Material glass = black_with(c.reflect, c.transmit, ior);
      glass.fresnel = c.fresnel;
      const std::size_t g = add_material(s, glass);
      add_object(s, facing_z(1.2f, -10.0f, 10.0f, true), g);
      add_object(s, facing_z(1.0f, -10.0f, 10.0f, false), g);
      add_object(s, facing_z(0.0f, -100.0f, 100.0f, true), add_material(s, matte(floor_kd)));
      SingleRay tracer(s);
      for (float deg : {0.0f, 30.0f, 60.0f, 80.0f}) {
        const float phi = glm::radians(deg);
        const glm::vec3 d(std::sin(phi), 0.0f, -std::cos(phi));
        const glm::vec3 origin = glm::vec3(0.0f, 0.0f, 1.2f) - 2.0f * d;
        const float f = c.fresnel ? fresnel_reflectance(std::cos(phi), 1.0f, ior) : 0.0f;
        const float r = c.reflect + f * c.transmit, t = (1.0f - f) * c.transmit;
        const Rgb expected = slab_closed_form(r, t, floor_kd, sky, max_depth == 200 ? -1 : max_depth);
        expect_rgb_near(tracer.trace(origin, d), expected, 2e-5f);
        if (c.fresnel && c.reflect == 0.0f && deg == 0.0f && max_depth == 200) {
          // The textbook value: (1 - F)/(1 + F) of the floor, F = 0.04.
          EXPECT_NEAR(t * t / (1.0f - r * r), 0.96f / 1.04f, 1e-6f);
        }
      }
    }
  }
}

// A right-angle prism of glass (n = 1.5, tinted) with Fresnel on: a ray
// entering a leg straight on (F0 = 0.04) meets the hypotenuse at 45 degrees,
// past the critical angle: F = 1 there, and all of the transmitted share is
// reflected (not lost), untinted, down through the other leg onto the floor.
// Every leg crossing reflects F0 and transmits (1 - F0) tint; a ray
// reflected at a leg bounces off the hypotenuse again (totally) and meets the
// other leg, so the path sum is that of the slab with R = F0 and
// T = (1 - F0) tint, the floor and the background alternating:
//   I = F0 B + T^2 (Lf + F0 B) / (1 - F0^2).
TEST(RayTracer, FresnelGlassPastTheCriticalAngleReflectsTotallyNotBlack) {
  Scene s;
  s.ambient = Rgb(1.0f);
  s.background = Rgb(0.5f, 0.25f, 0.75f);
  s.render.max_depth = 200;
  const Rgb tint(1.0f, 0.8f, 0.6f);
  Material glass = black_with(0.0f, 1.0f, 1.5f, tint);
  glass.fresnel = true;
  const std::size_t g = add_material(s, glass);
  const glm::vec3 a0(0, -1, 0), b0(1, -1, 0), c0(0, -1, 1), a1(0, 1, 0), b1(1, 1, 0), c1(0, 1, 1);
  add_object(s, triangle(a0, b0, c0), g);
  add_object(s, triangle(a1, c1, b1), g);
  add_object(s, quad(a0, a1, b1, b0), g);  // leg z = 0, facing -z
  add_object(s, quad(a0, c0, c1, a1), g);  // leg x = 0, facing -x
  add_object(s, quad(b0, b1, c1, c0), g);  // hypotenuse, facing (1, 0, 1)
  const Rgb floor_kd(0.2f, 0.9f, 0.4f);
  add_object(s, facing_z(-2.0f, -5.0f, 0.9f, true), add_material(s, matte(floor_kd)));
  SingleRay tracer(s);
  const float f0 = 0.04f;
  const Rgb t = (1.0f - f0) * tint;
  const Rgb expected = f0 * s.background + t * t * (floor_kd + f0 * s.background) / (1.0f - f0 * f0);
  RayCounts counts;
  expect_rgb_near(tracer.trace({-1.0f, 0.0f, 0.3f}, {1, 0, 0}, &counts), expected, 2e-5f);
  EXPECT_GT(counts.reflection, 2u);
}

// A slab (transmit t, ior 1.5) between a directional light at angle phi and
// a matte floor: the unrefracted feeler crosses both faces at phi, and with
// Fresnel each crossing passes what an eye ray's transmission would:
// (1 - F(phi)) t tint, F taken on the air side (a straight feeler stands for
// the refracted path, whose outside angles are phi at both faces).
// Without Fresnel each crossing passes t tint.
TEST(RayTracer, FeelersThroughFresnelGlassCarryTheEyeRaysWeights) {
  const float ior = 1.5f, transmit = 0.9f;
  const Rgb kd(0.6f, 0.7f, 0.8f), tint(1.0f, 0.75f, 0.5f);
  for (bool fresnel : {false, true}) {
    for (float deg : {0.0f, 40.0f, 60.0f}) {
      Scene s;
      const float phi = glm::radians(deg);
      add_object(s, facing_z(0.0f, -10.0f, 10.0f, true), add_material(s, matte(kd)));
      Material glass = black_with(0.0f, transmit, ior, tint);
      glass.fresnel = fresnel;
      const std::size_t g = add_material(s, glass);
      add_object(s, facing_z(1.2f, -10.0f, 10.0f, true), g);
      add_object(s, facing_z(1.0f, -10.0f, 10.0f, false), g);
      s.lights.push_back(directional({-std::sin(phi), 0.0f, -std::cos(phi)}));
      perspective_camera(s, {6, 0, 0.5f}, {0, 0, 0}, {0, 0, 1});
      const float f = fresnel ? fresnel_reflectance(std::cos(phi), 1.0f, ior) : 0.0f;
      const Rgb crossing = (1.0f - f) * transmit * tint;
      expect_rgb_near(rgb(render(s).at(4, 4)), kd * std::cos(phi) * crossing * crossing);
    }
  }
}

// An area light (a 1 x 1 square at height 2 over the origin, 4 x 4 feelers)
// shades from its centre, as POV-Ray's area_light does: unshadowed, the
// floor's origin gets kd (n.l) = kd. Each feeler to a cell centre carries
// 1/16 of that. An opaque half-plane at
// z = 1 over x < 0 blocks exactly the feelers to the cells with x < 0: a
// penumbra of exactly half, for the square and for the disk (whose
// concentric map keeps each half of the grid on its own half of the disk).
TEST(RayTracer, AreaLightFeelersSampleItsSurfaceOnAStratifiedGrid) {
  const Rgb kd(0.9f, 0.6f, 0.3f);
  for (LightArea::Shape shape : {LightArea::Shape::rectangle, LightArea::Shape::disk}) {
    Scene s;
    s.render.area_samples = 4;
    add_object(s, facing_z(0.0f, -10.0f, 10.0f, true), add_material(s, matte(kd)));
    Light l = point({0.0f, 0.0f, 2.0f});
    l.area = LightArea{shape, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}};
    s.lights.push_back(l);
    perspective_camera(s, {6, 0, 0.5f}, {0, 0, 0}, {0, 0, 1});
    const Rgb open = rgb(render(s).at(4, 4));
    expect_rgb_near(open, kd);
    add_object(s, quad({-50, -50, 1}, {0, -50, 1}, {0, 50, 1}, {-50, 50, 1}), add_material(s, matte(Rgb(0.5f))));
    const Image one = render(s, 1), three = render(s, 3);
    expect_rgb_near(rgb(one.at(4, 4)), 0.5f * open, 1e-6f);
    // A strip over x in (-0.3, -0.1) at z = 1 blocks the feelers whose line
    // crosses z = 1 there, x_sample / 2 in (-0.3, -0.1): the rectangle's
    // column at x = -0.375 (x / 2 = -0.1875), 4 of 16.
    if (shape == LightArea::Shape::rectangle) {
      s.objects.pop_back();
      add_object(s, quad({-0.3f, -50, 1}, {-0.1f, -50, 1}, {-0.1f, 50, 1}, {-0.3f, 50, 1}),
                 add_material(s, matte(Rgb(0.5f))));
      expect_rgb_near(rgb(render(s).at(4, 4)), 0.75f * open, 1e-6f);
    }
    EXPECT_EQ(std::memcmp(one.pixels.data(), three.pixels.data(), one.pixels.size() * sizeof(glm::vec4)), 0);
  }
}

TEST(RayTracer, AlphaIsCoverageAndBackgroundWhereNothingIsHit) {
  Scene s;
  s.background = Rgb(0.25f, 0.5f, 0.75f);
  add_object(s, facing_z(0.0f, -0.1f, 0.1f, true), add_material(s, matte(Rgb(0.5f))));
  ortho_camera(s, {0, 0, 5}, {0, 0, 0}, {0, 1, 0});
  const Image img = render(s);
  EXPECT_EQ(img.at(4, 4).a, 1.0f);
  EXPECT_EQ(img.at(0, 0).a, 0.0f);
  expect_rgb_near(rgb(img.at(0, 0)), s.background, 0.0f);
}

// With 4 samples (the 2x2 SampleGrid at offsets 1/4 and 3/4) a pixel whose
// centre lies on a quad's edge has two samples on the quad and two on the
// background: alpha 1/2 and the mean of the clamped colours.
TEST(RayTracer, SamplesAreTheSampleGridAveragedAfterClamping) {
  Scene s;
  s.ambient = Rgb(1.0f);
  s.background = Rgb(0.2f, 0.4f, 0.6f);
  Material bright = matte(Rgb(1.0f, 0.5f, 0.0f));
  bright.emission = Rgb(0.0f);
  s.lights.push_back(directional({0, 0, -1}));  // kd (Ia + Ip) = (2, 1, 0): clamped to (1, 1, 0)
  // Orthographic, 9 pixels over 0.5 units: pixel 4's centre is x = 0; the
  // quad covers x >= 0.
  add_object(s, quad({0, -5, 0}, {5, -5, 0}, {5, 5, 0}, {0, 5, 0}), add_material(s, bright));
  ortho_camera(s, {0, 0, 5}, {0, 0, 0}, {0, 1, 0});
  s.render.samples = 4;
  const Image img = render(s);
  EXPECT_FLOAT_EQ(img.at(4, 4).a, 0.5f);
  expect_rgb_near(rgb(img.at(4, 4)), 0.5f * (Rgb(1.0f, 1.0f, 0.0f) + s.background));
  EXPECT_FLOAT_EQ(img.at(6, 4).a, 1.0f);
  EXPECT_FLOAT_EQ(img.at(2, 4).a, 0.0f);
}

// A scene with shadows, reflection and refraction renders bit-identically on
// 1, 2 and 3 threads.
// A Fresnel glass sphere before a mirror on a floor, under a point and a
// directional light.
Scene glass_mirror_floor_scene() {
  Scene s;
  s.ambient = Rgb(0.1f);
  s.background = Rgb(0.05f, 0.1f, 0.2f);
  Material glass = black_with(0.1f, 0.9f, 1.5f, Rgb(0.9f, 1.0f, 0.9f));
  glass.fresnel = true;
  glass.ks = Rgb(0.5f);
  glass.n = 50.0f;
  add_object(s, make_uv_sphere(48, 24, 1.0f), add_material(s, glass));
  Object mirror;
  mirror.name = "mirror";
  mirror.materials = {static_cast<std::uint32_t>(add_material(s, black_with(0.8f, 0.0f)))};
  mirror.mesh = facing_x(-3.0f, -4.0f, 4.0f, true);
  s.objects.push_back(mirror);
  add_object(s, facing_z(-1.0f, -6.0f, 6.0f, true), add_material(s, matte(Rgb(0.7f, 0.6f, 0.5f))));
  s.lights.push_back(point({2, 3, 5}));
  s.lights.push_back(directional({-0.3f, 0.2f, -1.0f}, Rgb(0.3f)));
  perspective_camera(s, {6, -5, 3}, {0, 0, 0}, {0, 0, 1}, 96, 64);
  s.camera.fov_y = 45.0f;
  return s;
}

TEST(RayTracer, OutputIsBitIdenticalForAnyThreadCount) {
  Scene s = glass_mirror_floor_scene();
  s.render.samples = 2;
  const Image one = render(s, 1);
  for (int threads : {2, 3}) {
    const Image other = render(s, threads);
    ASSERT_EQ(other.pixels.size(), one.pixels.size());
    for (std::size_t i = 0; i < one.pixels.size(); ++i) {
      ASSERT_EQ(std::memcmp(&one.pixels[i], &other.pixels[i], sizeof(glm::vec4)), 0) << "pixel " << i;
    }
  }
}

// The reflection, refraction, shadow, area-light and spot-light cases at
// once: glass_mirror_floor_scene with a tessellated matte sphere, its point
// light dimmed, and a spot and a disk light added.
Scene everything_scene() {
  Scene s = glass_mirror_floor_scene();
  s.lights[0].color = Rgb(0.5f);
  Material clay = matte(Rgb(0.6f, 0.4f, 0.3f));
  clay.ks = Rgb(0.3f);
  clay.n = 20.0f;
  Object ball;
  ball.name = "ball";
  ball.materials = {static_cast<std::uint32_t>(add_material(s, clay))};
  ball.mesh = make_uv_sphere(96, 48, 0.8f);
  ball.world_from_object[3] = glm::vec4(-1.2f, 1.8f, -0.2f, 1.0f);
  s.objects.push_back(ball);
  Light spot;
  spot.kind = SpotLight{{3, -2, 4}, glm::normalize(glm::vec3(-3, 2, -5)), 25.0f, 2.0f};
  spot.color = Rgb(0.6f, 0.5f, 0.4f);
  s.lights.push_back(spot);
  Light disk = point({-1, -3, 4}, Rgb(0.4f));
  disk.area = LightArea{LightArea::Shape::disk, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}};
  s.lights.push_back(disk);
  s.render.area_samples = 3;
  s.camera.width = 120;
  s.camera.height = 80;
  s.render.max_depth = 6;
  return s;
}

// Renders with the packet queries and with the stream queries they
// replaced; returns how many floats differ (and checks the rays traced).
std::size_t packet_stream_differences(Scene s, int threads) {
  s.render.method = Method::raytrace;
  s.render.threads = threads;
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RayTracer packets(RayQueries::packets), streams(RayQueries::streams);
  Progress progress;
  const Image a = packets.render(s, g, progress);
  const Image b = streams.render(s, g, progress);
  EXPECT_EQ(packets.last_counts().total(), streams.last_counts().total());
  EXPECT_EQ(packets.last_counts().shadow, streams.last_counts().shadow);
  EXPECT_GT(packets.last_counts().total(), 0u);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) differing += std::memcmp(&a.pixels[i][c], &b.pixels[i][c], sizeof(float)) != 0;
  return differing;
}

// The packet path against the stream path (RayQueries): a regression net
// between two implementations, not a reference. Every float of every pixel
// is equal for the reference scenes of tests/scenes that are ray traced
// (mirror, glass, Fresnel, shadows, area light, OpenGL spot light, Embree
// instances of a shared mesh) at their sample count and at 4, and for
// everything_scene on 1 and 3 threads.
TEST(RayTracer, PacketPathIsBitIdenticalToStreams) {
  for (const char* name : {"raytrace_mirror", "raytrace_glass", "raytrace_fresnel", "raytrace_phong_shadows",
                           "raytrace_area_light", "raytrace_opengl_spot", "raytrace_instances"}) {
    Scene s = read_scene_file(std::string(ILLUM_SOURCE_DIR) + "/tests/scenes/" + name + ".json");
    EXPECT_EQ(packet_stream_differences(s, 2), 0u) << name;
    s.render.samples = 4;
    EXPECT_EQ(packet_stream_differences(s, 2), 0u) << name << " with 4 samples";
  }
  for (int threads : {1, 3}) {
    Scene s = everything_scene();
    EXPECT_EQ(packet_stream_differences(s, threads), 0u) << threads << " threads";
    s.render.samples = 4;
    EXPECT_EQ(packet_stream_differences(s, threads), 0u) << threads << " threads, 4 samples";
  }
}

// Textures through the ray tracer (issue 14): the checkerboard floor to the
// horizon, looked up at each primary ray's footprint (its ray
// differentials), against the same floor rendered 8 x 8 times finer and
// box-filtered down (the converged pixel means; a regression net against
// aliasing, as the rasterizer's TextureFiltering test): within 1/255 on
// average, while point sampling (one fine sample per pixel) is off by more
// than 3/255.
TEST(RayTracer, TexturedCheckerboardMatchesASupersampledRender) {
  constexpr int kWidth = 240, kHeight = 135, kFactor = 8;
  const std::filesystem::path texture =
      std::filesystem::temp_directory_path() / ("illum_rt_checker_" + std::to_string(::getpid()) + ".png");
  const Image filtered = render(checker_floor_scene(texture, kWidth, kHeight, Shading::phong), 2);
  const Image fine = render(checker_floor_scene(texture, kWidth * kFactor, kHeight * kFactor, Shading::phong), 2);
  std::error_code ec;
  std::filesystem::remove(texture, ec);
  double filtered_error = 0.0, aliased_error = 0.0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      glm::vec4 sum(0.0f);
      for (int j = 0; j < kFactor; ++j)
        for (int i = 0; i < kFactor; ++i) sum += fine.at(x * kFactor + i, y * kFactor + j);
      const glm::vec4 reference = sum / static_cast<float>(kFactor * kFactor);
      const glm::vec4 point = fine.at(x * kFactor + kFactor / 2, y * kFactor + kFactor / 2);
      for (int c = 0; c < 3; ++c) {
        filtered_error += std::fabs(filtered.at(x, y)[c] - reference[c]);
        aliased_error += std::fabs(point[c] - reference[c]);
      }
    }
  filtered_error /= 3.0 * kWidth * kHeight;
  aliased_error /= 3.0 * kWidth * kHeight;
  std::printf("mean difference from the supersampled render: filtered %.3f/255, point sampled %.3f/255\n",
              filtered_error * 255.0, aliased_error * 255.0);
  EXPECT_LT(filtered_error, 1.0 / 255.0);
  EXPECT_GT(aliased_error, 3.0 / 255.0);
}

TEST(RayTracer, KeepsTheRaySceneUntilGeometryChanges) {
  Scene s;
  add_object(s, facing_z(0.0f, -1.0f, 1.0f, true), add_material(s, matte(Rgb(0.5f))));
  ortho_camera(s, {0, 0, 5}, {0, 0, 0}, {0, 1, 0});
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RayTracer tracer;
  Progress progress;
  tracer.render(s, g, progress);
  const std::shared_ptr<const RayScene> first = tracer.ray_scene(g);
  EXPECT_EQ(first->triangle_count(), 2u);
  tracer.invalidate(SceneChange::materials | SceneChange::lights | SceneChange::camera | SceneChange::settings);
  EXPECT_EQ(tracer.ray_scene(g), first);
  // Radiosity asking for the same geometry gets the same Embree scene.
  EXPECT_EQ(shared_ray_scene(g), first);
  // A different geometry gets its own.
  Scene s2 = s;
  add_object(s2, facing_z(1.0f, -1.0f, 1.0f, true), 0);
  const SceneGeometry g2 = build_scene_geometry(s2, NormalWeighting::equal);
  EXPECT_NE(shared_ray_scene(g2), first);
  tracer.invalidate(SceneChange::geometry);
  const std::shared_ptr<const RayScene> rebuilt = tracer.ray_scene(g2);
  EXPECT_EQ(rebuilt->triangle_count(), 4u);
}

TEST(RayTracer, CancelledRenderThrowsCancelled) {
  Scene s;
  add_object(s, facing_z(0.0f, -1.0f, 1.0f, true), add_material(s, matte(Rgb(0.5f))));
  ortho_camera(s, {0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 256, 256);
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  std::atomic<int> flag{1};
  Progress progress(nullptr, &flag);
  RayTracer tracer;
  try {
    tracer.render(s, g, progress);
    FAIL() << "expected cancellation";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::cancelled);
  }
}

}  // namespace
}  // namespace illum
