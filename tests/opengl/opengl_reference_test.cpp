// Our rasterizer with the OpenGL model against a real OpenGL implementation:
// Mesa's fixed-function pipeline through OSMesa (gl_reference.h). Every pixel
// away from silhouettes and triangle edges must agree within 1/255 in each of
// R, G and B (the criterion for "indistinguishable from OpenGL").
//
// Which pixels are compared: a pixel counts only when OpenGL drew the same
// triangle at it and at all 8 of its neighbours (a triangle-id render), and
// both images cover all 9 (alpha above 1/2). That removes every pixel whose
// centre lies within one pixel of a silhouette or a triangle edge, where the
// two rasterizers may legitimately pick different triangles (different
// snapping and fill rules); background pixels are checked separately. Each
// test prints how many pixels it compared.
// On a failure, <binary dir>/tests/opengl/<case>_{ours,gl,diff}.png are
// written (diff: |ours - gl| x 32 in RGB, excluded pixels dark blue); set
// ILLUM_OPENGL_WRITE_IMAGES=1 to write them for every case.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "core/geometry/camera_model.h"
#include "core/image/image.h"
#include "core/render/session.h"
#include "core/scene/default_scene.h"
#include "core/scene/look_at.h"
#include "core/scene/primitives.h"
#include "core/scene/scene_io.h"
#include "core/shading/illumination.h"
#include "tests/opengl/gl_reference.h"

namespace illum {
namespace {

constexpr float tolerance = 1.0f / 255.0f;

struct Comparison {
  std::size_t compared = 0, excluded = 0, background = 0;
  float max_difference = 0.0f, max_background_difference = 0.0f;
  int worst_x = -1, worst_y = -1;
};

std::filesystem::path output_dir() { return std::filesystem::path(ILLUM_BINARY_DIR) / "tests" / "opengl"; }

void write_failure_images(const std::string& name, const Image& ours, const Image& gl,
                          const std::vector<bool>& compared) {
  std::filesystem::create_directories(output_dir());
  Image diff(ours.width, ours.height);
  for (std::size_t i = 0; i < diff.pixels.size(); ++i) {
    if (!compared[i]) {
      diff.pixels[i] = glm::vec4(0.0f, 0.0f, 0.15f, 1.0f);
      continue;
    }
    const glm::vec3 d = glm::abs(glm::vec3(ours.pixels[i]) - glm::vec3(gl.pixels[i])) * 32.0f;
    diff.pixels[i] = glm::vec4(glm::min(d, glm::vec3(1.0f)), 1.0f);
  }
  const ImageWriteOptions linear{PngEncoding::linear, false};
  write_image(output_dir() / (name + "_ours.png"), ours, linear);
  write_image(output_dir() / (name + "_gl.png"), gl, linear);
  write_image(output_dir() / (name + "_diff.png"), diff, linear);
}

// The comparison described at the top of the file.
Comparison compare(const std::string& name, const Image& ours, const Image& gl, const std::vector<std::int32_t>& ids,
                   bool expect_match = true) {
  Comparison c;
  const int w = gl.width, h = gl.height;
  std::vector<bool> compared(gl.pixels.size(), false);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      const std::int32_t id = ids[i];
      if (id < 0 && ours.pixels[i].a == 0.0f) {
        // Background in both: OpenGL's clear colour against ours.
        ++c.background;
        const glm::vec3 d = glm::abs(glm::vec3(ours.pixels[i]) - glm::vec3(gl.pixels[i]));
        c.max_background_difference = std::max({c.max_background_difference, d.r, d.g, d.b});
        continue;
      }
      bool interior = id >= 0;
      for (int dy = -1; dy <= 1 && interior; ++dy)
        for (int dx = -1; dx <= 1 && interior; ++dx) {
          const int nx = std::clamp(x + dx, 0, w - 1), ny = std::clamp(y + dy, 0, h - 1);
          const std::size_t n = std::size_t(ny) * w + nx;
          // Covered in both (llvmpipe interpolates OpenGL's alpha of 1 to
          // within a float ulp, hence > 0.5 rather than == 1).
          interior = ids[n] == id && ours.pixels[n].a > 0.5f && gl.pixels[n].a > 0.5f;
        }
      if (!interior) {
        ++c.excluded;
        continue;
      }
      compared[i] = true;
      ++c.compared;
      const glm::vec3 d = glm::abs(glm::vec3(ours.pixels[i]) - glm::vec3(gl.pixels[i]));
      const float m = std::max({d.r, d.g, d.b});
      if (m > c.max_difference) {
        c.max_difference = m;
        c.worst_x = x;
        c.worst_y = y;
      }
    }
  std::printf("[%s] compared %zu pixels (excluded %zu on edges/silhouettes, %zu background); "
              "max |ours - reference| = %.6f = %.3f/255\n",
              name.c_str(), c.compared, c.excluded, c.background, double(c.max_difference),
              double(c.max_difference * 255.0f));
  if ((expect_match && c.max_difference > tolerance) || std::getenv("ILLUM_OPENGL_WRITE_IMAGES"))
    write_failure_images(name, ours, gl, compared);
  return c;
}

// --- scenes -----------------------------------------------------------------

Scene base_scene(int width = 320, int height = 240) {
  Scene s;
  s.render.method = Method::raster;
  s.render.model = Model::opengl;
  s.render.shading = Shading::gouraud;
  s.render.samples = 1;
  s.camera.width = width;
  s.camera.height = height;
  s.camera.fov_y = 36.0f;
  s.camera.near = 0.5f;
  s.camera.far = 50.0f;
  s.camera.world_from_camera = look_at_matrix({0.6f, -5.0f, 2.2f}, {0.0f, 0.0f, -0.2f}, {0.0f, 0.0f, 1.0f});
  s.background = {0.1f, 0.2f, 0.3f};
  s.ambient = {0.05f, 0.04f, 0.03f};
  Material shiny;
  shiny.name = "shiny";
  shiny.kd = {0.7f, 0.45f, 0.3f};
  shiny.ka = Rgb(0.3f, 0.35f, 0.4f);
  shiny.ks = {0.6f, 0.6f, 0.55f};
  shiny.n = 20.0f;
  shiny.emission = {0.02f, 0.01f, 0.0f};
  Material matte;
  matte.name = "matte";
  matte.kd = {0.4f, 0.55f, 0.45f};
  matte.ks = {0.2f, 0.2f, 0.2f};
  matte.n = 8.0f;
  s.materials = {shiny, matte};
  return s;
}

Object sphere(int segments, glm::mat4 world_from_object = glm::mat4(1.0f), std::uint32_t material = 0) {
  Object o;
  o.name = "sphere";
  o.materials = {material};
  o.world_from_object = world_from_object;
  o.mesh = make_uv_sphere(segments, segments / 2, 1.0f);
  return o;
}

Object ground(int cells = 12) {
  Object o;
  o.name = "ground";
  o.materials = {1};
  o.world_from_object = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, -1.0f));
  o.mesh = make_grid(cells, cells, 8.0f, 8.0f);
  return o;
}

Light spot_light() {
  Light l;
  SpotLight s;
  s.position = {1.5f, -2.0f, 3.0f};
  s.direction = glm::normalize(glm::vec3(0.0f, 0.0f, -0.6f) - s.position);
  s.cutoff = 22.0f;
  s.exponent = 6.0f;
  l.kind = s;
  l.ambient = {0.05f, 0.05f, 0.08f};
  l.diffuse = Rgb(1.0f, 0.95f, 0.9f);
  l.specular = Rgb(1.0f);
  l.attenuation = {0.4f, 0.15f, 0.03f};
  return l;
}

Light point_light(glm::vec3 position, glm::vec3 attenuation) {
  Light l;
  l.kind = PointLight{position};
  l.ambient = {0.08f, 0.06f, 0.04f};
  l.diffuse = Rgb(0.9f, 0.85f, 0.8f);
  l.specular = Rgb(0.9f, 0.9f, 1.0f);
  l.attenuation = attenuation;
  return l;
}

Light directional_light(glm::vec3 direction) {
  Light l;
  l.kind = DirectionalLight{glm::normalize(direction)};
  l.ambient = {0.05f, 0.05f, 0.05f};
  l.diffuse = Rgb(0.8f, 0.8f, 0.75f);
  l.specular = Rgb(0.7f);
  return l;
}

struct Renders {
  Image ours, gl;
  std::vector<std::int32_t> ids;
};

// Renders `ours` through Session (method raster, model opengl) and `gl` with
// OpenGL (normally the same scene).
Renders render_both(const Scene& ours, const Scene& gl) {
  Progress progress;
  Renders r;
  r.ours = Session(ours).render(RenderOverrides{}, progress);
  const auto shade_model =
      gl.render.shading == Shading::flat ? gl_reference::ShadeModel::flat : gl_reference::ShadeModel::smooth;
  r.gl = gl_reference::render(gl, shade_model);
  r.ids = gl_reference::render_triangle_ids(gl);
  return r;
}

// Expects every compared pixel within 1/255. Returns the number compared.
std::size_t expect_matches_opengl(const std::string& name, const Scene& scene) {
  const Renders r = render_both(scene, scene);
  const Comparison c = compare(name, r.ours, r.gl, r.ids);
  EXPECT_LE(c.max_difference, tolerance)
      << name << ": worst pixel (" << c.worst_x << "," << c.worst_y << ") ours "
      << r.ours.at(c.worst_x, c.worst_y).r << "," << r.ours.at(c.worst_x, c.worst_y).g << ","
      << r.ours.at(c.worst_x, c.worst_y).b << " OpenGL " << r.gl.at(c.worst_x, c.worst_y).r << ","
      << r.gl.at(c.worst_x, c.worst_y).g << "," << r.gl.at(c.worst_x, c.worst_y).b << "; images in "
      << output_dir().string();
  EXPECT_LE(c.max_background_difference, tolerance) << name << ": background";
  // Enough of the image was actually compared for the check to mean something.
  EXPECT_GT(c.compared, std::size_t(scene.camera.width) * scene.camera.height / 20) << name;
  return c.compared;
}

// --- textures (issue 14) ------------------------------------------------------

// An 8 x 8 image of colours that vary from texel to texel, written as an
// sRGB-encoded PNG (a colour texture) into the suite's output folder.
std::string write_colour_texture() {
  Image image(8, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      image.at(x, y) = glm::vec4(0.15f + 0.1f * float(x), 0.85f - 0.1f * float(y), 0.3f + 0.5f * float((x + y) % 2),
                                 1.0f);
  std::filesystem::create_directories(output_dir());
  const std::filesystem::path file = output_dir() / "colour_texture.png";
  write_image(file, image);
  return file.string();
}

// base_scene's ground with a third material whose kd is the colour texture
// (kd white, so the texel is the colour), once over the 8 x 8 ground: each
// texel covers dozens of pixels (magnified everywhere, where OpenGL's
// GL_LINEAR and our bilinear lookup are the same filter).
Scene textured_ground_scene() {
  Scene s = base_scene();
  Material floor;
  floor.name = "textured";
  floor.kd = Rgb(1.0f);
  floor.ks = Rgb(0.5f);
  floor.n = 30.0f;
  floor.emission = {0.03f, 0.02f, 0.0f};  // GL_MODULATE multiplies it by the texture too
  floor.kd_texture = TextureRef{write_colour_texture(), TextureRef::ColorSpace::srgb, TextureRef::Wrap::repeat};
  s.materials.push_back(floor);
  Object g = ground(12);
  g.materials = {2};
  for (const glm::uvec3& tri : g.mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const glm::vec3& p = g.mesh.positions[tri[k]];
      g.mesh.uvs.push_back({(p.x + 4.0f) / 8.0f, (p.y + 4.0f) / 8.0f});
    }
  s.objects = {sphere(32), g};
  return s;
}

TEST(OpenGLReference, TexturedGroundGouraudModulateWithSeparateSpecular) {
  Scene s = textured_ground_scene();
  s.lights = {spot_light(), point_light({-1.2f, -2.0f, 2.5f}, {0.3f, 0.25f, 0.08f})};
  expect_matches_opengl("textured_gouraud", s);
}

TEST(OpenGLReference, TexturedGroundFlatDirectionalLight) {
  Scene s = textured_ground_scene();
  s.render.shading = Shading::flat;
  s.lights = {directional_light({0.4f, 0.6f, -1.0f})};
  expect_matches_opengl("textured_flat", s);
}

TEST(OpenGLReference, ContextIsMesaCompatibilityProfile) {
  const std::string description = gl_reference::renderer_description();
  std::printf("OpenGL reference: %s\n", description.c_str());
  EXPECT_NE(description.find("Mesa"), std::string::npos) << description;
  // Fixed-function lighting exists only in a compatibility context (or 2.x).
  EXPECT_TRUE(description.find("Compatibility Profile") != std::string::npos ||
              description.find("/ 2.") != std::string::npos)
      << description;
  // ctest runs the suite once per Mesa driver (CMakeLists.txt).
  if (const char* driver = std::getenv("GALLIUM_DRIVER")) {
    EXPECT_NE(description.find(driver), std::string::npos) << description;
  }
}

TEST(OpenGLReference, SpotlightWithAttenuationOnSphereGouraud) {
  Scene s = base_scene();
  s.objects = {sphere(32), ground()};
  s.lights = {spot_light()};
  expect_matches_opengl("spot_sphere", s);
}

TEST(OpenGLReference, PointLightWithConstantLinearQuadraticAttenuation) {
  Scene s = base_scene();
  s.objects = {sphere(32), ground()};
  s.lights = {point_light({-1.2f, -2.0f, 2.5f}, {0.3f, 0.25f, 0.08f})};
  expect_matches_opengl("point_attenuation", s);
}

TEST(OpenGLReference, DirectionalLight) {
  Scene s = base_scene();
  s.objects = {sphere(32), ground()};
  s.lights = {directional_light({0.4f, 0.6f, -0.7f})};
  expect_matches_opengl("directional", s);
}

TEST(OpenGLReference, LocalViewerOnAndOff) {
  for (bool local : {false, true}) {
    Scene s = base_scene();
    s.render.local_viewer = local;
    s.materials[1].ks = Rgb(0.6f);
    s.materials[1].n = 30.0f;
    s.objects = {sphere(32), ground()};
    s.lights = {point_light({1.0f, -1.5f, 2.0f}, {1.0f, 0.0f, 0.0f}), directional_light({-0.3f, 0.5f, -0.8f})};
    expect_matches_opengl(local ? "local_viewer_on" : "local_viewer_off", s);
  }
}

// An open bowl (a sphere's lower half) seen from above: its inside is made of
// back faces.
Object bowl() {
  Object o = sphere(16, glm::rotate(glm::mat4(1.0f), 0.35f, glm::vec3(1.0f, 0.0f, 0.0f)));
  o.name = "bowl";
  std::vector<glm::uvec3> kept;
  for (const glm::uvec3& t : o.mesh.triangles)
    if (o.mesh.positions[t.x].z + o.mesh.positions[t.y].z + o.mesh.positions[t.z].z < -0.05f) kept.push_back(t);
  o.mesh.triangles = kept;
  return o;
}

TEST(OpenGLReference, TwoSidedOnAndOffOpenMeshSeenFromBehind) {
  for (bool two_sided : {false, true}) {
    Scene s = base_scene();
    s.render.two_sided = two_sided;
    s.camera.world_from_camera = look_at_matrix({0.2f, -1.7f, 2.2f}, {0.0f, 0.0f, -0.4f}, {0.0f, 0.0f, 1.0f});
    s.objects = {bowl()};
    s.lights = {point_light({0.4f, 0.8f, 2.5f}, {1.0f, 0.05f, 0.0f}), directional_light({0.2f, -0.3f, -1.0f})};
    expect_matches_opengl(two_sided ? "two_sided_on" : "two_sided_off", s);
  }
}

TEST(OpenGLReference, NonUniformScalingWithNormalizeAndRescaleNormal) {
  for (NormalRescale mode : {NormalRescale::normalize, NormalRescale::rescale}) {
    Scene s = base_scene();
    s.render.opengl_normals = mode;
    glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, -0.1f));
    m = glm::rotate(m, 0.6f, glm::normalize(glm::vec3(1.0f, 0.3f, 0.2f)));
    m = glm::scale(m, glm::vec3(1.6f, 0.6f, 0.9f));
    s.objects = {sphere(24, m), ground(8)};
    s.lights = {spot_light(), point_light({-1.5f, -2.0f, 1.0f}, {1.0f, 0.1f, 0.0f})};
    expect_matches_opengl(mode == NormalRescale::normalize ? "scaled_normalize" : "scaled_rescale", s);
  }
}

TEST(OpenGLReference, UniformScalingWithRescaleNormal) {
  Scene s = base_scene();
  s.render.opengl_normals = NormalRescale::rescale;
  s.objects = {sphere(24, glm::scale(glm::mat4(1.0f), glm::vec3(1.3f))), ground(8)};
  s.lights = {point_light({-1.2f, -2.0f, 2.5f}, {0.5f, 0.1f, 0.02f})};
  expect_matches_opengl("uniform_rescale", s);
}

// Flat shading: OpenGL lights the provoking (last) vertex of each triangle,
// our rasterizer the centroid; both use the face normal. With a directional
// light and the infinite viewer the lighting does not depend on the point, so
// the two must agree exactly.
TEST(OpenGLReference, FlatShadingDirectionalLightInfiniteViewer) {
  Scene s = base_scene();
  s.render.shading = Shading::flat;
  s.objects = {sphere(24), ground(6)};
  s.lights = {directional_light({0.4f, 0.6f, -0.7f}), directional_light({-0.6f, 0.2f, -0.3f})};
  expect_matches_opengl("flat_directional", s);
}

TEST(OpenGLReference, GouraudEightLightsOfEveryKindWithEyeSpaceLight) {
  Scene s = base_scene();
  s.render.local_viewer = true;
  s.objects = {sphere(40), ground()};
  Light helmet = point_light({0.3f, 0.3f, 0.0f}, {1.0f, 0.0f, 0.1f});
  helmet.eye_space = true;
  Light eye_spot = spot_light();
  eye_spot.eye_space = true;
  eye_spot.kind = SpotLight{{0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -1.0f}, 8.0f, 2.0f};
  s.lights = {spot_light(),
              point_light({-1.2f, -2.0f, 2.5f}, {0.3f, 0.25f, 0.08f}),
              directional_light({0.4f, 0.6f, -0.7f}),
              helmet,
              eye_spot,
              point_light({2.0f, 1.0f, 0.5f}, {1.0f, 0.0f, 0.3f}),
              directional_light({-0.5f, 0.0f, -0.2f}),
              point_light({0.0f, -3.0f, -0.5f}, {0.2f, 0.3f, 0.0f})};
  for (Light& l : s.lights) {
    if (l.diffuse) *l.diffuse *= 0.3f;
    if (l.specular) *l.specular *= 0.4f;
  }
  expect_matches_opengl("eight_lights", s);
}

TEST(OpenGLReference, OrthographicCameraInfiniteViewer) {
  Scene s = base_scene();
  s.camera.projection = Camera::Projection::orthographic;
  s.camera.ortho_height = 4.5f;
  s.objects = {sphere(32), ground()};
  s.lights = {spot_light(), point_light({-1.2f, -2.0f, 2.5f}, {0.3f, 0.25f, 0.08f})};
  expect_matches_opengl("orthographic", s);
}

// A mirrored object (negative determinant) under two-sided lighting: its
// front faces stay front faces (glFrontFace(GL_CW) on OpenGL's side).
TEST(OpenGLReference, MirroredOpenMeshTwoSided) {
  Scene s = base_scene();
  s.render.two_sided = true;
  s.camera.world_from_camera = look_at_matrix({0.2f, -1.7f, 2.2f}, {0.0f, 0.0f, -0.4f}, {0.0f, 0.0f, 1.0f});
  Object b = bowl();
  b.world_from_object = glm::scale(b.world_from_object, glm::vec3(-1.2f, 1.0f, 1.0f));
  s.objects = {b};
  s.lights = {point_light({0.4f, 0.8f, 2.5f}, {1.0f, 0.05f, 0.0f}), directional_light({0.2f, -0.3f, -1.0f})};
  expect_matches_opengl("mirrored_two_sided", s);
}

// One mesh with two materials (the sphere's upper and lower halves): the
// vertices on the boundary are lit once per material, as OpenGL lights them
// once per glDrawArrays with that material.
TEST(OpenGLReference, MeshWithTwoMaterials) {
  Scene s = base_scene();
  Object o = sphere(24);
  o.materials = {0, 1};
  for (const glm::uvec3& t : o.mesh.triangles)
    o.mesh.material_indices.push_back(o.mesh.positions[t.x].z + o.mesh.positions[t.y].z + o.mesh.positions[t.z].z > 0.0f
                                          ? 0u
                                          : 1u);
  s.objects = {o, ground(6)};
  s.lights = {spot_light(), directional_light({0.4f, 0.6f, -0.7f})};
  expect_matches_opengl("two_materials", s);
}

// A low camera over a large floor: floor triangles cross the near plane and
// the eye plane, so both pipelines clip them, and Gouraud colours on the
// clipped pieces must still be the original vertices' colours interpolated
// perspective-correctly (OpenGL interpolates them in clip space, section 2.14.8).
TEST(OpenGLReference, TrianglesCrossingTheNearPlane) {
  Scene s = base_scene();
  s.camera.near = 0.8f;
  s.camera.world_from_camera = look_at_matrix({0.3f, -2.6f, -0.5f}, {0.0f, 0.0f, -0.8f}, {0.0f, 0.0f, 1.0f});
  s.objects = {sphere(24), ground(4)};
  s.lights = {spot_light(), point_light({0.0f, -2.5f, 0.0f}, {0.3f, 0.25f, 0.08f})};
  s.render.local_viewer = true;
  expect_matches_opengl("near_plane", s);
}

// The comparison is sensitive: a scene differing only in a lighting-model
// switch (the viewer model, two-sided lighting, GL_RESCALE_NORMAL under
// non-uniform scaling) fails it.
TEST(OpenGLReference, ComparisonDetectsEachLightModelSwitch) {
  struct Case {
    const char* name;
    void (*change)(Scene&);
  };
  const Case cases[] = {
      {"detect_local_viewer", [](Scene& s) { s.render.local_viewer = true; }},
      {"detect_two_sided", [](Scene& s) { s.render.two_sided = false; }},
      {"detect_rescale", [](Scene& s) { s.render.opengl_normals = NormalRescale::rescale; }},
  };
  for (const Case& c : cases) {
    Scene ours = base_scene();
    ours.render.two_sided = true;
    glm::mat4 m = glm::rotate(glm::mat4(1.0f), 0.35f, glm::vec3(1.0f, 0.0f, 0.0f));
    m = glm::scale(m, glm::vec3(1.5f, 0.7f, 1.0f));
    ours.camera.world_from_camera = look_at_matrix({0.2f, -1.7f, 2.2f}, {0.0f, 0.0f, -0.4f}, {0.0f, 0.0f, 1.0f});
    Object b = bowl();
    b.world_from_object = m;
    ours.objects = {b};
    ours.lights = {point_light({0.4f, 0.8f, 2.5f}, {1.0f, 0.05f, 0.0f})};
    Scene gl = ours;
    c.change(gl);
    const Renders r = render_both(ours, gl);
    const Comparison result = compare(c.name, r.ours, r.gl, r.ids, false);
    EXPECT_GT(result.max_difference, 8.0f * tolerance) << c.name;
  }
}

// OpenGL's local viewer looks from the eye-space origin (0,0,0,1) whatever
// the projection (OpenGL 2.1 section 2.14.1), so with an orthographic camera
// the view direction still varies over the image; OpenGLModel does the same.
TEST(OpenGLReference, OrthographicCameraLocalViewer) {
  Scene s = base_scene();
  s.camera.projection = Camera::Projection::orthographic;
  s.camera.ortho_height = 4.5f;
  s.render.local_viewer = true;
  s.objects = {sphere(32), ground()};
  s.lights = {spot_light(), point_light({-1.2f, -2.0f, 2.5f}, {0.3f, 0.25f, 0.08f})};
  expect_matches_opengl("orthographic_local_viewer", s);
}

// Phong shading has no fixed-function equivalent (the seed: it is what shading
// languages were made for), so it is compared with the model evaluated here
// per pixel instead: the pixel centre's primary ray meets the triangle OpenGL
// drew there, the vertex normals (A^-T n, unit) are interpolated with the
// hit's barycentrics and renormalized, reversed on a back face when lighting
// is two-sided, and Illumination::shade (checked term by term against the
// specification in tests/unit/shading) gives the colour, clamped to [0,1].
// The same pixel mask and 1/255 bound as for OpenGL apply.
Image phong_per_pixel(const Scene& s, const std::vector<std::int32_t>& ids) {
  struct Triangle {
    glm::vec3 p[3], n[3];
    std::uint32_t material;
  };
  std::vector<Triangle> triangles;
  for (const Object& o : s.objects) {
    const glm::mat3 normal_from_object = glm::transpose(glm::inverse(glm::mat3(o.world_from_object)));
    for (std::size_t t = 0; t < o.mesh.triangles.size(); ++t) {
      Triangle tri;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = o.mesh.triangles[t][k];
        tri.p[k] = glm::vec3(o.world_from_object * glm::vec4(o.mesh.positions[v], 1.0f));
        tri.n[k] = glm::normalize(normal_from_object * o.mesh.normals.at(v));
      }
      tri.material = o.materials.at(o.mesh.material_indices.empty() ? 0u : o.mesh.material_indices[t]);
      triangles.push_back(tri);
    }
  }
  const CameraModel camera(s.camera, s.camera.width, s.camera.height);
  const Illumination illumination(s);
  Image out(s.camera.width, s.camera.height, glm::vec4(s.background, 0.0f));
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      const std::int32_t id = ids[std::size_t(y) * out.width + x];
      if (id < 0) continue;
      const Triangle& tri = triangles[std::size_t(id)];
      const Ray ray = camera.primary_ray(float(x) + 0.5f, float(y) + 0.5f);
      // Moller-Trumbore: o + t d = p0 + b1 e1 + b2 e2.
      const glm::vec3 e1 = tri.p[1] - tri.p[0], e2 = tri.p[2] - tri.p[0];
      const glm::vec3 q = glm::cross(ray.direction, e2);
      const float inv_det = 1.0f / glm::dot(e1, q);
      const glm::vec3 o = ray.origin - tri.p[0];
      const float b1 = glm::dot(o, q) * inv_det;
      const glm::vec3 r = glm::cross(o, e1);
      const float b2 = glm::dot(ray.direction, r) * inv_det;
      const float t = glm::dot(e2, r) * inv_det;
      const glm::vec3 p = ray.origin + t * ray.direction;
      glm::vec3 n = glm::normalize((1.0f - b1 - b2) * tri.n[0] + b1 * tri.n[1] + b2 * tri.n[2]);
      const bool back = glm::dot(glm::cross(e1, e2), camera.to_eye(tri.p[0])) < 0.0f;
      if (back && illumination.reverses_back_faces()) n = -n;
      const Rgb c = illumination.shade({p, n, camera.to_eye(p)}, s.materials[tri.material]);
      out.at(x, y) = glm::vec4(glm::clamp(c, Rgb(0.0f), Rgb(1.0f)), 1.0f);
    }
  return out;
}

TEST(OpenGLReference, PhongShadingMatchesThePerPixelModel) {
  Scene spot = base_scene();
  spot.objects = {sphere(16), ground(6)};
  spot.lights = {spot_light(), point_light({-1.2f, -2.0f, 2.5f}, {0.3f, 0.25f, 0.08f})};
  spot.render.local_viewer = true;
  Scene bowl_scene = base_scene();
  bowl_scene.render.two_sided = true;
  bowl_scene.camera.world_from_camera =
      look_at_matrix({0.2f, -1.7f, 2.2f}, {0.0f, 0.0f, -0.4f}, {0.0f, 0.0f, 1.0f});
  Object b = bowl();
  b.world_from_object = glm::scale(b.world_from_object, glm::vec3(1.3f, 0.8f, 1.0f));
  bowl_scene.objects = {b};
  bowl_scene.lights = {point_light({0.4f, 0.8f, 2.5f}, {1.0f, 0.05f, 0.0f}), directional_light({0.2f, -0.3f, -1.0f})};
  for (Scene* s : {&spot, &bowl_scene}) {
    s->render.shading = Shading::phong;
    Progress progress;
    const Image ours = Session(*s).render(RenderOverrides{}, progress);
    const std::vector<std::int32_t> ids = gl_reference::render_triangle_ids(*s);
    const std::string name = s == &spot ? "phong_spot_sphere" : "phong_two_sided_bowl";
    const Comparison c = compare(name, ours, phong_per_pixel(*s, ids), ids);
    EXPECT_LE(c.max_difference, tolerance) << name << " worst pixel (" << c.worst_x << "," << c.worst_y << ")";
    EXPECT_GT(c.compared, std::size_t(s->camera.width) * s->camera.height / 20) << name;
  }
}

// The scene `illum render` draws without a scene file (a point light and a
// spotlight with attenuation over a sphere, a torus, a box and a floor), with
// the OpenGL model and every setting of it.
TEST(OpenGLReference, DefaultSceneWithTheOpenGLModel) {
  for (int variant = 0; variant < 3; ++variant) {
    Scene s = make_default_scene();
    s.render.model = Model::opengl;
    s.render.shading = Shading::gouraud;
    s.render.samples = 1;
    s.render.local_viewer = variant >= 1;
    s.render.two_sided = variant >= 2;
    s.render.opengl_normals = variant >= 2 ? NormalRescale::rescale : NormalRescale::normalize;
    expect_matches_opengl("default_scene_" + std::to_string(variant), s);
  }
}

// The example scene file (tests/opengl/scenes/opengl_spotlight.json: the
// OpenGL model with a spotlight with attenuation and an eye-space light, local
// viewer, Gouraud shading), read with read_scene_file.
TEST(OpenGLReference, ExampleSceneFileWithSpotlight) {
  const Scene s = read_scene_file(std::filesystem::path(ILLUM_SOURCE_DIR) / "tests/opengl/scenes/opengl_spotlight.json");
  ASSERT_EQ(s.render.model, Model::opengl);
  ASSERT_TRUE(std::holds_alternative<SpotLight>(s.lights.at(0).kind));
  expect_matches_opengl("example_scene_file", s);
}

}  // namespace
}  // namespace illum
