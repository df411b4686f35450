// The SDL exporter checked against POV-Ray itself: simple scenes rendered by
// POV-Ray, and the pixels compared with values computed here from the
// formulas (the seed's Phong model, OpenGL 2.1 eq. 2.4/2.5), independently
// of the renderers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <regex>

#include "core/geometry/scene_geometry.h"
#include "core/util/error.h"
#include "povray_compare/image_compare.h"
#include "povray_compare/pov_runner.h"
#include "povray_compare/pov_text.h"
#include "povray_compare/sdl_writer.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("illum_sdl_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

Image render_pov(const Scene& scene, const std::string& name, pov::Pass pass = pov::Pass::beauty,
                 pov::SdlExport* exported = nullptr) {
  const SceneGeometry geometry = build_scene_geometry(scene, scene.render.normal_weighting);
  pov::ExportOptions options;
  options.pass = pass;
  const pov::SdlExport e = pov::export_scene(scene, geometry, options);
  const fs::path dir = fresh_dir(name);
  write_text(dir / "scene.pov", e.sdl);
  write_text(dir / "scene.ini", e.ini);
  pov::RunOptions run;
  run.working_dir = dir;
  pov::run_povray(run);
  if (exported) *exported = e;
  return pov::read_povray_png(dir / "scene.png");
}

// A camera at `eye` looking down -Z with +Y up.
Camera test_camera(glm::vec3 eye, int w, int h, float fov = 40.0f) {
  Camera c;
  c.world_from_camera = glm::mat4(1.0f);
  c.world_from_camera[3] = glm::vec4(eye, 1.0f);
  c.width = w;
  c.height = h;
  c.fov_y = fov;
  return c;
}

// A square of side 2*half in the plane z = 0, facing +Z, split in two.
Object quad(float half, std::uint32_t material, const std::string& name = "quad") {
  Object o;
  o.name = name;
  o.materials = {material};
  o.mesh.positions = {{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
  o.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return o;
}

// The direction of the ray through pixel (x, y)'s centre, written out from
// the perspective projection (not CameraModel).
glm::dvec3 pixel_ray(const Camera& c, int x, int y) {
  const double t = std::tan(c.fov_y * M_PI / 360.0);
  const double aspect = static_cast<double>(c.width) / c.height;
  const glm::dvec3 d((2.0 * (x + 0.5) / c.width - 1.0) * t * aspect, (1.0 - 2.0 * (y + 0.5) / c.height) * t, -1.0);
  return glm::normalize(d);
}

// The point where that ray meets z = 0 (camera on the +Z axis).
glm::dvec3 hit_plane(const Camera& c, int x, int y) {
  const glm::dvec3 eye(c.world_from_camera[3]);
  const glm::dvec3 d = pixel_ray(c, x, y);
  return eye + d * (-eye.z / d.z);
}

void expect_pixel(const Image& image, int x, int y, const glm::dvec3& expected, double tol = 0.5 / 255.0) {
  const glm::vec4 p = image.at(x, y);
  EXPECT_NEAR(p.r, std::min(expected.r, 1.0), tol) << "pixel " << x << "," << y;
  EXPECT_NEAR(p.g, std::min(expected.g, 1.0), tol) << "pixel " << x << "," << y;
  EXPECT_NEAR(p.b, std::min(expected.b, 1.0), tol) << "pixel " << x << "," << y;
}

const int kPixels[][2] = {{3, 4}, {20, 10}, {32, 24}, {45, 30}, {60, 44}, {10, 40}};

// The seed's Phong model at pixel (x, y) of the quad z = 0 seen from
// (0, 0, 5), one point light at distance factor 1:
// Ij = Iaj kdj + Ipj (kdj cos(phi) + ksj cos^n(theta)).
glm::dvec3 seed_phong(const Camera& c, int x, int y, const glm::dvec3& light, const glm::dvec3& ip,
                      const glm::dvec3& ia, const glm::dvec3& kd, const glm::dvec3& ks, double n) {
  const glm::dvec3 p = hit_plane(c, x, y);
  const glm::dvec3 normal(0, 0, 1);
  const glm::dvec3 L = glm::normalize(light - p);
  const glm::dvec3 V = glm::normalize(glm::dvec3(0, 0, 5) - p);
  const glm::dvec3 R = 2.0 * glm::dot(normal, L) * normal - L;
  const double cos_phi = glm::dot(normal, L), cos_theta = std::max(glm::dot(R, V), 0.0);
  return ia * kd + ip * (kd * cos_phi + ks * std::pow(cos_theta, n));
}

// A quad of material `m` under one point light at `light`, seen from (0, 0, 5).
Scene lit_quad_scene(const Material& m, const glm::vec3& light, const glm::vec3& ambient) {
  Scene scene;
  scene.camera = test_camera({0, 0, 5}, 64, 48);
  scene.ambient = ambient;
  scene.materials = {m};
  Light l;
  l.kind = PointLight{light};
  scene.lights = {l};
  scene.objects = {quad(4.0f, 0)};
  return scene;
}

TEST(SdlWriter, PhongModelPointLightMatchesTheSeedsFormula) {
  Material m;
  m.name = "clay";
  m.kd = {0.6f, 0.4f, 0.0f};  // a zero channel: exported as 1e-6
  m.ks = {0.5f, 0.5f, 0.5f};
  m.n = 12.0f;
  Scene scene = lit_quad_scene(m, {1.0f, 0.8f, 2.0f}, {0.1f, 0.2f, 0.05f});
  scene.lights[0].color = {1.0f, 0.9f, 0.7f};
  scene.render.method = Method::raster;
  scene.render.shading = Shading::phong;
  const Image image = render_pov(scene, "phong_point");
  ASSERT_EQ(image.width, 64);
  ASSERT_EQ(image.height, 48);
  for (const auto& px : kPixels)
    expect_pixel(image, px[0], px[1],
                 seed_phong(scene.camera, px[0], px[1], {1.0, 0.8, 2.0}, {1.0, 0.9, 0.7}, {0.1, 0.2, 0.05},
                            {0.6, 0.4, 0.0}, glm::dvec3(0.5), 12.0));
}

TEST(SdlWriter, PhongLinearFalloffDividesDiffuseByDistance) {
  Scene scene;
  scene.camera = test_camera({0, 0, 5}, 64, 48);
  Material m;
  m.name = "matte";
  m.kd = {0.9f, 0.7f, 0.5f};
  scene.materials = {m};
  Light l;
  l.kind = PointLight{{0.5f, -0.5f, 0.6f}};
  l.falloff = Falloff::linear;
  scene.lights = {l};
  scene.objects = {quad(4.0f, 0)};
  scene.render.shading = Shading::phong;
  pov::SdlExport e;
  const Image image = render_pov(scene, "phong_falloff", pov::Pass::beauty, &e);
  EXPECT_TRUE(e.approximations.empty());  // no highlight, so the fade is exact
  for (const auto& px : kPixels) {
    const glm::dvec3 p = hit_plane(scene.camera, px[0], px[1]);
    const glm::dvec3 to_light = glm::dvec3(0.5, -0.5, 0.6) - p;
    const double d = glm::length(to_light);
    const double cos_phi = to_light.z / d;
    expect_pixel(image, px[0], px[1], glm::dvec3(0.9, 0.7, 0.5) * (cos_phi / d));
  }
}

// OpenGL 2.1 eq. 2.4 with a spotlight (eq. 2.5) and all three attenuation
// coefficients, whose real roots make two co-located POV-Ray lights.
TEST(SdlWriter, OpenGLSpotlightWithFullAttenuationMatchesEquation) {
  Scene scene;
  scene.camera = test_camera({0, 0, 5}, 64, 48);
  scene.ambient = {0.05f, 0.05f, 0.1f};
  scene.render.model = Model::opengl;
  scene.render.local_viewer = true;
  scene.render.shading = Shading::phong;
  Material m;
  m.name = "plastic";
  m.kd = {0.7f, 0.3f, 0.2f};
  m.ka = Rgb{0.2f, 0.4f, 0.1f};
  m.ks = {0.6f, 0.6f, 0.6f};
  m.n = 20.0f;
  m.emission = {0.02f, 0.0f, 0.05f};
  scene.materials = {m};
  Light l;
  SpotLight s;
  s.position = {0.3f, 0.2f, 2.5f};
  s.direction = glm::normalize(glm::vec3(-0.1f, 0.0f, -1.0f));
  s.cutoff = 30.0f;
  s.exponent = 4.0f;
  l.kind = s;
  l.color = {1.0f, 1.0f, 0.9f};
  l.attenuation = {0.6f, 0.3f, 0.02f};  // kl^2 > 4 kq kc: real roots
  scene.lights = {l};
  scene.objects = {quad(4.0f, 0)};
  pov::SdlExport e;
  const Image image = render_pov(scene, "opengl_spot", pov::Pass::beauty, &e);
  EXPECT_TRUE(e.approximations.empty());
  EXPECT_NE(e.sdl.find("term 2 of 2"), std::string::npos);
  int inside = 0, outside = 0;
  for (int y = 2; y < 48; y += 5)
    for (int x = 1; x < 64; x += 5) {
      const glm::dvec3 p = hit_plane(scene.camera, x, y);
      const glm::dvec3 n(0, 0, 1);
      const glm::dvec3 lp(0.3, 0.2, 2.5);
      const double d = glm::length(lp - p);
      const glm::dvec3 L = (lp - p) / d;
      const glm::dvec3 D = glm::normalize(glm::dvec3(-0.1, 0.0, -1.0));
      const double c = -glm::dot(L, D);
      // Pixels within 0.5 degrees of the cone's edge depend on rounding.
      if (std::abs(std::acos(c) * 180.0 / M_PI - 30.0) < 0.5) continue;
      const double spot = c >= std::cos(M_PI / 6.0) ? std::pow(c, 4.0) : 0.0;
      (spot > 0 ? inside : outside)++;
      const double att = 1.0 / (0.6 + 0.3 * d + 0.02 * d * d);
      const glm::dvec3 V = glm::normalize(glm::dvec3(0, 0, 5) - p);
      const glm::dvec3 h = glm::normalize(L + V);
      const glm::dvec3 kd(0.7, 0.3, 0.2), ka(0.2, 0.4, 0.1), em(0.02, 0.0, 0.05);
      const glm::dvec3 col(1.0, 1.0, 0.9);
      const glm::dvec3 expected =
          em + ka * glm::dvec3(0.05, 0.05, 0.1) +
          att * spot * (glm::dot(n, L) * kd * col + std::pow(std::max(glm::dot(n, h), 0.0), 20.0) * 0.6 * col);
      expect_pixel(image, x, y, expected, 1.0 / 255.0);
    }
  EXPECT_GT(inside, 10);
  EXPECT_GT(outside, 10);
}

TEST(SdlWriter, OpenGLQuadraticAttenuationDirectionalAndLightAmbient) {
  Scene scene;
  scene.camera = test_camera({0, 0, 5}, 64, 48);
  scene.render.model = Model::opengl;
  scene.render.shading = Shading::phong;
  Material m;
  m.name = "paint";
  m.kd = {0.5f, 0.5f, 0.8f};
  scene.materials = {m};
  Light point;
  point.kind = PointLight{{-0.5f, 0.5f, 1.0f}};
  point.attenuation = {0.5f, 0.0f, 0.4f};
  Light sun;
  sun.kind = DirectionalLight{glm::normalize(glm::vec3(1.0f, 0.0f, -1.0f))};
  sun.color = {0.3f, 0.2f, 0.1f};
  sun.ambient = {0.1f, 0.1f, 0.1f};
  scene.lights = {point, sun};
  scene.objects = {quad(4.0f, 0)};
  const Image image = render_pov(scene, "opengl_quadratic");
  for (const auto& px : kPixels) {
    const glm::dvec3 p = hit_plane(scene.camera, px[0], px[1]);
    const glm::dvec3 to_light = glm::dvec3(-0.5, 0.5, 1.0) - p;
    const double d = glm::length(to_light);
    const glm::dvec3 kd(0.5, 0.5, 0.8);
    const double sun_cos = 1.0 / std::sqrt(2.0);
    const glm::dvec3 expected = kd * 0.1 + kd * (to_light.z / d) / (0.5 + 0.4 * d * d) +
                                kd * glm::dvec3(0.3, 0.2, 0.1) * sun_cos;
    expect_pixel(image, px[0], px[1], expected);
  }
}

// Gouraud: POV-Ray interpolates the baked vertex colours with barycentric
// weights; at a vertex-adjacent pixel it shows nearly that vertex's colour
// and the image is linear along the triangle.
TEST(SdlWriter, GouraudBakesVertexColoursThatPovRayInterpolates) {
  Scene scene;
  scene.camera = test_camera({0, 0, 5}, 64, 48);
  Material m;
  m.name = "gouraud";
  m.kd = {0.8f, 0.8f, 0.8f};
  scene.materials = {m};
  Light l;
  l.kind = PointLight{{0.0f, 0.0f, 1.0f}};
  scene.lights = {l};
  // Vertex normals tilted so the vertex colours differ.
  Object o = quad(1.0f, 0);
  o.mesh.normals = {glm::normalize(glm::vec3(-1, -1, 2)), glm::normalize(glm::vec3(1, -1, 2)),
                    glm::normalize(glm::vec3(1, 1, 2)), glm::normalize(glm::vec3(-1, 1, 2))};
  scene.objects = {o};
  scene.render.shading = Shading::gouraud;
  const Image image = render_pov(scene, "gouraud");
  const glm::dvec3 verts[4] = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  double colour[4];
  for (int i = 0; i < 4; ++i) {
    const glm::dvec3 n = glm::normalize(glm::dvec3(verts[i].x, verts[i].y, 2.0));
    const glm::dvec3 L = glm::normalize(glm::dvec3(0, 0, 1) - verts[i]);
    colour[i] = 0.8 * glm::dot(n, L);
  }
  // Pixels inside triangle (0,1,2): below the diagonal y = x.
  for (int y = 14; y < 34; y += 3)
    for (int x = 20; x < 44; x += 3) {
      const glm::dvec3 p = hit_plane(scene.camera, x, y);
      if (std::abs(p.x) > 0.95 || std::abs(p.y) > 0.95 || std::abs(p.x - p.y) < 0.05) continue;
      double expected;
      if (p.y < p.x) {  // triangle 0,1,2: barycentrics from the planar point
        const double w2 = (p.y + 1) / 2, w1 = (p.x + 1) / 2 - w2, w0 = 1 - w1 - w2;
        expected = w0 * colour[0] + w1 * colour[1] + w2 * colour[2];
      } else {  // triangle 0,2,3
        const double w2 = (p.x + 1) / 2, w3 = (p.y + 1) / 2 - w2, w0 = 1 - w2 - w3;
        expected = w0 * colour[0] + w2 * colour[2] + w3 * colour[3];
      }
      expect_pixel(image, x, y, glm::dvec3(expected));
    }
}

// Flat shading: one colour per triangle, the model at its centroid with its
// face normal (the seed's "Lambert shading"), which POV-Ray shows unlit.
TEST(SdlWriter, FlatShadingShowsEachTrianglesCentroidColour) {
  Scene scene;
  scene.camera = test_camera({0, 0, 5}, 64, 48);
  Material m;
  m.name = "flat";
  m.kd = {0.7f, 0.6f, 0.5f};
  m.ks = {0.3f, 0.2f, 0.1f};  // per-channel ks: exact when baked
  m.n = 5.0f;
  scene.materials = {m};
  Light l;
  l.kind = PointLight{{1.0f, 0.5f, 1.5f}};
  scene.lights = {l};
  scene.objects = {quad(1.5f, 0)};
  scene.render.shading = Shading::flat;
  pov::SdlExport e;
  const Image image = render_pov(scene, "flat", pov::Pass::beauty, &e);
  EXPECT_TRUE(e.approximations.empty());
  const glm::dvec3 centroids[2] = {{0.5, -0.5, 0.0}, {-0.5, 0.5, 0.0}};  // triangles (0,1,2) and (0,2,3)
  glm::dvec3 colour[2];
  for (int t = 0; t < 2; ++t) {
    const glm::dvec3 c = centroids[t];
    const glm::dvec3 L = glm::normalize(glm::dvec3(1.0, 0.5, 1.5) - c);
    const glm::dvec3 V = glm::normalize(glm::dvec3(0, 0, 5) - c);
    const glm::dvec3 n(0, 0, 1);
    const glm::dvec3 R = 2.0 * glm::dot(n, L) * n - L;
    colour[t] = glm::dvec3(0.7, 0.6, 0.5) * glm::dot(n, L) +
                glm::dvec3(0.3, 0.2, 0.1) * std::pow(std::max(glm::dot(R, V), 0.0), 5.0);
  }
  for (int y = 12; y < 38; y += 2)
    for (int x = 16; x < 48; x += 2) {
      const glm::dvec3 p = hit_plane(scene.camera, x, y);
      if (std::abs(p.x) > 1.45 || std::abs(p.y) > 1.45 || std::abs(p.x - p.y) < 0.05) continue;
      expect_pixel(image, x, y, colour[p.y < p.x ? 0 : 1]);
    }
}

// Pixel centres: a quad edge at a known position leaves exactly the pixel
// columns whose centre rays miss it black.
TEST(SdlWriter, PixelCentresAndOrthographicCameraLineUp) {
  Scene scene;
  scene.camera = test_camera({0.0f, 0.0f, 5.0f}, 40, 20);
  scene.camera.projection = Camera::Projection::orthographic;
  scene.camera.ortho_height = 2.0f;  // 2 x 4 units: pixel size 0.1
  scene.ambient = Rgb(1.0f);
  Material m;
  m.name = "white";
  m.kd = Rgb(1.0f);
  scene.materials = {m};
  Object o = quad(1.0f, 0);
  for (auto& p : o.mesh.positions) p.x += 0.73f;  // x from -0.27 to 1.73
  scene.objects = {o};
  scene.render.shading = Shading::flat;
  const Image image = render_pov(scene, "ortho");
  for (int x = 0; x < 40; ++x) {
    const double cx = -2.0 + (x + 0.5) * 0.1;
    const bool covered = cx > -0.27 && cx < 1.73;
    EXPECT_NEAR(image.at(x, 10).r, covered ? 1.0 : 0.0, 1e-3) << "column " << x;
  }
}

TEST(SdlWriter, SupersampledExportRendersTheSampleGrid) {
  Scene scene;
  scene.camera = test_camera({0, 0, 5}, 16, 12);
  scene.render.samples = 8;  // SampleGrid: 4 x 2
  Material m;
  m.name = "m";
  scene.materials = {m};
  scene.objects = {quad(1.0f, 0)};
  const SceneGeometry g = build_scene_geometry(scene, scene.render.normal_weighting);
  const pov::SdlExport e = pov::export_scene(scene, g);
  EXPECT_EQ(e.samples_x, 4);
  EXPECT_EQ(e.samples_y, 2);
  EXPECT_EQ(e.width, 64);
  EXPECT_EQ(e.height, 24);
  EXPECT_NE(e.ini.find("Width=64\n"), std::string::npos);
  EXPECT_NE(e.ini.find("Antialias=off"), std::string::npos);
  EXPECT_NE(e.ini.find("File_Gamma=1.0"), std::string::npos);
  EXPECT_NE(e.ini.find("Display=off"), std::string::npos);
}

// A quad carrying a 2 x 2 kd texture (its (u, v) = its (x, y) mapped onto
// [0, 1]) under `rows` (TextureRef::uv_rows), unlit so that a pixel is its
// texel, exported and rendered by POV-Ray.
struct TexturedQuad {
  Scene scene;
  pov::SdlExport e;
  Image image;
};

TexturedQuad render_textured_quad(const std::string& name, const glm::vec3 (&rows)[2]) {
  const fs::path dir = fresh_dir(name + "_source");
  Image texels(2, 2);
  texels.at(0, 0) = {0.9f, 0.1f, 0.1f, 1.0f};  // top left
  texels.at(1, 0) = {0.1f, 0.9f, 0.1f, 1.0f};
  texels.at(0, 1) = {0.1f, 0.1f, 0.9f, 1.0f};  // bottom left
  texels.at(1, 1) = {0.9f, 0.9f, 0.9f, 1.0f};
  write_image(dir / "tex.png", texels);
  TexturedQuad out;
  Scene& scene = out.scene;
  scene.camera = test_camera({0, 0, 5}, 64, 48);
  scene.render.shading = Shading::phong;
  scene.ambient = Rgb(1.0f);  // unlit: the pixel is the texel
  Material m;
  m.name = "tex";
  m.kd = Rgb(1.0f);
  m.kd_texture = TextureRef{(dir / "tex.png").string(), TextureRef::ColorSpace::srgb, TextureRef::Wrap::repeat};
  m.kd_texture->uv_rows[0] = rows[0];
  m.kd_texture->uv_rows[1] = rows[1];
  scene.materials = {m};
  Object q = quad(1.0f, 0);
  for (const glm::uvec3& t : q.mesh.triangles)
    for (int k = 0; k < 3; ++k) q.mesh.uvs.push_back(glm::vec2(q.mesh.positions[t[k]]) * 0.5f + 0.5f);
  scene.objects = {q};
  const SceneGeometry g = build_scene_geometry(scene, scene.render.normal_weighting);
  out.e = pov::export_scene(scene, g);
  const fs::path run_dir = fresh_dir(name);
  write_text(run_dir / "scene.pov", out.e.sdl);
  write_text(run_dir / "scene.ini", out.e.ini);
  for (const auto& f : out.e.files) fs::copy_file(f.source, run_dir / f.name);
  pov::RunOptions run;
  run.working_dir = run_dir;
  pov::run_povray(run);
  out.image = pov::read_povray_png(run_dir / "scene.png");
  return out;
}

// Where the image is looked up inside the texel centres ([0.25, 0.75]^2),
// POV-Ray's pixel is the bilinear blend of the four texels there (closed
// form); returns how many pixels were checked.
int expect_bilinear_texels(const TexturedQuad& q, const glm::vec3 (&rows)[2]) {
  const glm::dvec3 left_bottom(0.1, 0.1, 0.9), right_bottom(0.9), left_top(0.9, 0.1, 0.1), right_top(0.1, 0.9, 0.1);
  int checked = 0;
  for (int i = 0; i < 64 * 48; i += 7) {
    const int x = i % 64, y = i / 64;
    const glm::dvec3 hit = hit_plane(q.scene.camera, x, y);
    const double su = hit.x * 0.5 + 0.5, sv = hit.y * 0.5 + 0.5;
    const double u = rows[0].x * su + rows[0].y * sv + rows[0].z, v = rows[1].x * su + rows[1].y * sv + rows[1].z;
    if (u < 0.25 || u > 0.75 || v < 0.25 || v > 0.75) continue;
    const double a = (u - 0.25) / 0.5, b = (v - 0.25) / 0.5;
    const glm::dvec3 expected =
        (1 - b) * ((1 - a) * left_bottom + a * right_bottom) + b * ((1 - a) * left_top + a * right_top);
    expect_pixel(q.image, x, y, expected, 1.0 / 255.0);
    ++checked;
  }
  return checked;
}

// A kd texture: a uv-mapped image_map of the file (copied beside the SDL),
// per-corner uv_vectors, and the texel at a pixel's (u, v) in POV-Ray's
// render (a 2 x 2 image magnified over the quad: bilinear between texel
// centres, sRGB decoded).
TEST(SdlWriter, KdTextureIsAUvMappedImageMap) {
  const glm::vec3 identity[2] = {{1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}};
  const TexturedQuad q = render_textured_quad("texture", identity);
  EXPECT_TRUE(q.e.approximations.empty());
  EXPECT_THAT(q.e.sdl, ::testing::HasSubstr("uv_mapping image_map { png \"texture0.png\" gamma srgb interpolate 2 }"));
  EXPECT_THAT(q.e.sdl, ::testing::HasSubstr("uv_vectors {\n    6,"));
  EXPECT_THAT(q.e.sdl, ::testing::HasSubstr("uv_indices {\n    2,"));
  ASSERT_EQ(q.e.files.size(), 1u);
  EXPECT_EQ(q.e.files[0].name, "texture0.png");
  EXPECT_GE(expect_bilinear_texels(q, identity), 10);
}

// A texture's uv_transform (Blender's Mapping node): POV-Ray's pigment
// takes its inverse as a matrix, and its render reads the image where the
// transform says (turned 30 degrees, scaled by 0.8 and moved).
TEST(SdlWriter, UvTransformMovesPovRaysImageMapAsOurs) {
  const float c = 0.8f * std::cos(0.5235988f), s = 0.8f * std::sin(0.5235988f);
  const glm::vec3 rows[2] = {{c, -s, 0.5f - 0.5f * c + 0.5f * s}, {s, c, 0.5f - 0.5f * s - 0.5f * c}};
  const TexturedQuad q = render_textured_quad("texture_transform", rows);
  EXPECT_TRUE(q.e.approximations.empty());
  EXPECT_THAT(q.e.sdl, ::testing::HasSubstr("interpolate 2 } matrix <"));
  EXPECT_GE(expect_bilinear_texels(q, rows), 10);
}

// A coloured ks (a Principled metal's highlight) through the filter layer
// (sdl_writer.cpp ks_filter_layer): the seed's formula per channel.
TEST(SdlWriter, ColouredKsIsExactThroughAFilterLayer) {
  Material m;
  m.name = "gold";
  m.kd = {0.3f, 0.2f, 0.05f};
  m.ks = {0.9f, 0.6f, 0.2f};
  m.n = 12.0f;
  Scene scene = lit_quad_scene(m, {1.0f, 0.8f, 2.0f}, {0.1f, 0.2f, 0.05f});
  scene.render.method = Method::raytrace;
  pov::SdlExport e;
  const Image image = render_pov(scene, "coloured_ks", pov::Pass::beauty, &e);
  EXPECT_TRUE(e.approximations.empty());
  for (const auto& px : kPixels)
    expect_pixel(image, px[0], px[1],
                 seed_phong(scene.camera, px[0], px[1], {1.0, 0.8, 2.0}, glm::dvec3(1.0), {0.1, 0.2, 0.05},
                            {0.3, 0.2, 0.05}, {0.9, 0.6, 0.2}, 12.0));
}

// Our shadow feelers through Fresnel glass keep transmit tint (1 - F) per
// crossing (POV-Ray's own shadow rays would keep transmit tint): a glass
// pane between a point light and a matte floor, the floor's pixels whose
// eye rays miss the pane against Fresnel's formula (Born & Wolf 1.5.2,
// written out here).
TEST(SdlWriter, ShadowThroughFresnelGlassKeepsOneMinusF) {
  Scene scene;
  scene.camera = test_camera({0, 0, 5}, 64, 48);
  Material floor, glass;
  floor.name = "floor";
  floor.kd = {0.8f, 0.8f, 0.8f};
  floor.ks = Rgb(0.0f);
  glass.name = "glass";
  glass.kd = Rgb(0.0f);
  glass.ks = Rgb(0.0f);
  glass.transmit = 1.0f;
  glass.fresnel = true;
  glass.ior = 1.5f;
  glass.tint = {1.0f, 0.9f, 0.8f};
  scene.materials = {floor, glass};
  const glm::dvec3 light(-6.0, 0.0, 2.0);
  Light l;
  l.kind = PointLight{glm::vec3(light)};
  scene.lights = {l};
  Object pane = quad(0.8f, 1, "pane");
  for (glm::vec3& v : pane.mesh.positions) v = glm::vec3(v.x - 3.0f, v.y, 1.0f);
  scene.objects = {quad(4.0f, 0), pane};
  scene.render.method = Method::raytrace;
  pov::SdlExport e;
  const Image image = render_pov(scene, "fresnel_shadow", pov::Pass::beauty, &e);
  EXPECT_TRUE(e.approximations.empty());
  int checked = 0;
  for (int y = 0; y < 48; y += 3)
    for (int x = 0; x < 64; x += 3) {
      const glm::dvec3 p = hit_plane(scene.camera, x, y);
      const glm::dvec3 to_light = light - p;
      const glm::dvec3 at_pane = p + to_light * ((1.0 - p.z) / to_light.z);
      const glm::dvec3 eye_at_pane = glm::mix(glm::dvec3(0, 0, 5), p, 4.0 / 5.0);
      const auto inside = [](const glm::dvec3& q, double margin) {
        return std::abs(q.x + 3.0) < 0.8 - margin && std::abs(q.y) < 0.8 - margin;
      };
      if (!inside(at_pane, 0.05) || inside(eye_at_pane, -0.05) || std::abs(p.x) > 3.9 || std::abs(p.y) > 3.9) continue;
      const glm::dvec3 L = glm::normalize(to_light);
      const double c = L.z, n2 = 1.5;
      const double sin_t = std::sqrt(1.0 - c * c) / n2, cos_t = std::sqrt(1.0 - sin_t * sin_t);
      const double rs = (c - n2 * cos_t) / (c + n2 * cos_t), rp = (cos_t - n2 * c) / (cos_t + n2 * c);
      const double f = 0.5 * (rs * rs + rp * rp);
      expect_pixel(image, x, y, glm::dvec3(0.8 * c * (1.0 - f)) * glm::dvec3(1.0, 0.9, 0.8));
      ++checked;
    }
  EXPECT_GE(checked, 10);
}

TEST(SdlWriter, StrictRefusesWhatPovRayCannotRepresent) {
  Scene scene;
  scene.camera = test_camera({0, 0, 5}, 16, 12);
  scene.render.shading = Shading::phong;
  Material m;
  m.name = "odd";
  m.ks = {0.9f, 0.1f, 0.1f};  // per-channel ks on a transmitting surface
  m.transmit = 0.5f;
  scene.materials = {m};
  scene.objects = {quad(1.0f, 0)};
  const SceneGeometry g = build_scene_geometry(scene, scene.render.normal_weighting);
  const pov::SdlExport e = pov::export_scene(scene, g);
  ASSERT_EQ(e.approximations.size(), 1u);
  EXPECT_EQ(e.approximations[0].where, "materials[0].ks");
  pov::ExportOptions strict;
  strict.strict = true;
  try {
    pov::export_scene(scene, g, strict);
    FAIL() << "strict export accepted per-channel ks";
  } catch (const Error& err) {
    EXPECT_EQ(err.status(), Status::unsupported);
    EXPECT_THAT(err.what(), ::testing::HasSubstr("materials[0].ks"));
  }
}

// POV-Ray averages its area_light grid by recursive quartering, which
// weighs the grid equally (our mean) only for a power of two per axis.
TEST(SdlWriter, AreaLightGridIsExactOnlyForAPowerOfTwo) {
  Scene scene;
  scene.camera = test_camera({0, 0, 5}, 16, 12);
  scene.render.method = Method::raytrace;
  Material m;
  m.name = "matte";
  scene.materials = {m};
  Light l;
  l.kind = PointLight{{0.0f, 0.0f, 3.0f}};
  l.area = LightArea{LightArea::Shape::rectangle, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}};
  scene.lights = {l};
  scene.objects = {quad(1.0f, 0)};
  const SceneGeometry g = build_scene_geometry(scene, scene.render.normal_weighting);
  for (int n : {2, 4, 8, 16}) {
    scene.render.area_samples = n;
    const pov::SdlExport e = pov::export_scene(scene, g);
    EXPECT_TRUE(e.approximations.empty()) << n;
    EXPECT_THAT(e.sdl, ::testing::HasSubstr(", " + std::to_string(n) + ", " + std::to_string(n) + "\n")) << n;
  }
  for (int n : {3, 5, 6}) {
    scene.render.area_samples = n;
    const pov::SdlExport e = pov::export_scene(scene, g);
    ASSERT_EQ(e.approximations.size(), 1u) << n;
    EXPECT_EQ(e.approximations[0].where, "render.area_samples");
  }
}

// Names come from scene files and the Blender add-on: they must never
// reach SDL as code.
TEST(SdlWriter, HostileNamesNeitherBreakNorInjectIntoSdl) {
  const std::string hostile[] = {
      "\"} #declare Injected = 1; sphere { 0, 1 } //",
      "line\nbreak #include \"/etc/passwd\"",
      "*/ /* #end } } }",
      "ünïcödé \xff\xfe\x01\t name",
      "#macro X() #end",
      "",
  };
  Scene scene;
  scene.camera = test_camera({0, 0, 5}, 32, 24);
  scene.ambient = Rgb(0.5f);
  for (std::size_t i = 0; i < std::size(hostile); ++i) {
    Material m;
    m.name = hostile[i] + std::to_string(i);
    m.kd = Rgb(0.2f + 0.1f * i);
    scene.materials.push_back(m);
    Object o = quad(0.3f, static_cast<std::uint32_t>(i), hostile[i]);
    for (auto& p : o.mesh.positions) p.x += -1.5f + 0.6f * i;
    scene.objects.push_back(o);
  }
  pov::SdlExport e;
  const Image image = render_pov(scene, "hostile", pov::Pass::beauty, &e);  // POV-Ray parses it
  EXPECT_EQ(e.sdl.find("#declare Injected"), std::string::npos);
  EXPECT_EQ(e.sdl.find("#include"), std::string::npos);
  EXPECT_EQ(e.sdl.find("#macro"), std::string::npos);
  EXPECT_EQ(e.sdl.find("/*"), std::string::npos);
  EXPECT_EQ(e.sdl.find("\xff"), std::string::npos);
  // Every #declare names a plain identifier.
  const std::regex declare(R"(#declare ([^ ]*) =)");
  for (auto it = std::sregex_iterator(e.sdl.begin(), e.sdl.end(), declare); it != std::sregex_iterator(); ++it)
    EXPECT_TRUE(std::regex_match((*it)[1].str(), std::regex("[A-Z][A-Za-z0-9_]*"))) << (*it)[1].str();
  // Each quad shows its own material: ambient 0.5 * kd.
  for (std::size_t i = 0; i < std::size(hostile); ++i) {
    const double x_world = -1.5 + 0.6 * i;
    const double half_w = 5.0 * std::tan(20.0 * M_PI / 180.0) * 32.0 / 24.0;
    const int px = static_cast<int>((x_world / half_w + 1.0) * 0.5 * 32.0);
    EXPECT_NEAR(image.at(px, 12).r, 0.5 * (0.2 + 0.1 * i), 1e-3) << "quad " << i;
  }
}

TEST(PovText, IdentifiersAndCommentsAreSafe) {
  EXPECT_EQ(pov::identifier("T", "a b-c", 3), "T_a_b_c_3");
  EXPECT_EQ(pov::identifier("T", "", 0), "T__0");
  EXPECT_EQ(pov::identifier("T", std::string(100, 'x'), 7).size(), 2u + 24u + 2u);
  EXPECT_EQ(pov::comment_text("a\nb\"c\\d#e/*f}"), "a_b_c_d_e__f_");
  EXPECT_EQ(pov::number(0.5f), "0.5");
  EXPECT_EQ(pov::number(-0.0), "0");
  EXPECT_THROW(pov::number(std::nan("")), Error);
}

TEST(PovRunner, MissingBinaryGivesAClearError) {
  pov::RunOptions run;
  run.binary = "illum-no-such-povray";
  run.working_dir = fs::temp_directory_path();
  try {
    pov::run_povray(run);
    FAIL() << "ran a binary that does not exist";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::unsupported);
    EXPECT_THAT(e.what(), ::testing::HasSubstr("no \"illum-no-such-povray\" on PATH"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("apt-get install povray"));
  }
  run.binary = "/nonexistent/povray";
  EXPECT_THROW(pov::run_povray(run), Error);
}

TEST(PovRunner, PovRayFailureCarriesPovRaysOwnMessage) {
  const fs::path dir = fresh_dir("broken");
  write_text(dir / "scene.pov", "#version 3.7;\ncamera { location <0,0,-5> }\nsphere { 0, 1 pigment { rgb Undefined_Colour } }\n");
  pov::ExportOptions options;
  write_text(dir / "scene.ini", pov::make_ini(options, 8, 8));
  pov::RunOptions run;
  run.working_dir = dir;
  try {
    pov::run_povray(run);
    FAIL() << "POV-Ray accepted a broken scene";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::io_error);
    EXPECT_THAT(e.what(), ::testing::HasSubstr("POV-Ray failed"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("Undefined_Colour"));
    EXPECT_THAT(e.what(), ::testing::Not(::testing::HasSubstr("user configuration file")));
  }
}

}  // namespace
}  // namespace illum
