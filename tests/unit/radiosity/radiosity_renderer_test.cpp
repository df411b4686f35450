// The radiosity method end to end (issue 5): exact answers through the whole
// pipeline, the Cornell box, lamps with shadow feelers, and what is kept
// across edits.
#include "core/radiosity/radiosity_renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include <gtest/gtest.h>

#include "core/geometry/scene_geometry.h"
#include "core/image/image.h"
#include "core/scene/look_at.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"
#include "tests/unit/radiosity/radiosity_test_scenes.h"

namespace illum {
namespace {

Scene cornell_box() { return read_scene_file(std::string(ILLUM_SOURCE_DIR) + "/tests/scenes/cornell_box.json"); }

std::size_t object_index(const Scene& s, const std::string& name) {
  for (std::size_t i = 0; i < s.objects.size(); ++i)
    if (s.objects[i].name == name) return i;
  throw std::runtime_error("no object " + name);
}

// The unit cube seen from inside: floor (z = 0), ceiling, four walls, each
// its own object facing inwards; material 0 for the floor, 1 for the rest.
Scene inside_cube() {
  Scene s;
  Material floor, rest;
  floor.name = "floor";
  rest.name = "rest";
  s.materials = {floor, rest};
  s.objects.push_back(quad_object("floor", 0, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}));
  s.objects.push_back(quad_object("ceiling", 1, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}));
  s.objects.push_back(quad_object("y0", 1, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}));
  s.objects.push_back(quad_object("y1", 1, {0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}));
  s.objects.push_back(quad_object("x0", 1, {0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}));
  s.objects.push_back(quad_object("x1", 1, {1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}));
  s.camera.world_from_camera = look_at_matrix({0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.0f}, {0, 1, 0});
  s.camera.width = s.camera.height = 32;
  s.render.method = Method::radiosity;
  s.render.radiosity.max_patch_size = 1.0f;
  s.render.radiosity.tolerance = 1e-5f;
  return s;
}

// Area-weighted mean over an object's triangles.
float object_mean(const RadiosityRenderer& r, const Scene& s, std::size_t object, int channel = 0) {
  const std::vector<Rgb> t = r.triangle_radiosity(object);
  const Mesh& m = s.objects[object].mesh;
  double sum = 0.0, area = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const glm::uvec3 tri = m.triangles[i];
    const float a = 0.5f * glm::length(glm::cross(m.positions[tri.y] - m.positions[tri.x], m.positions[tri.z] - m.positions[tri.x]));
    sum += a * t[i][channel];
    area += a;
  }
  return static_cast<float>(sum / area);
}

// Keeps each face one patch (no refinement below the base patches: the
// scene's render.radiosity.max_levels). The factors are then the renderer's
// own adaptive quadrature's (at most 10 points a side, form_factor.h): the
// cube's adjacent faces, whose kernel is singular along the shared edge,
// take the most; measured, each face's row sum is within 2e-5 of 1.
void keep_one_patch_per_face(Scene& s) { s.render.radiosity.max_levels = 0; }

TEST(RadiosityRenderer, SixFaceCubeMatchesTheExactSolution) {
  // The six-patch cube (floor E = 1, rho = 0.5) through meshing,
  // linking and solving, one patch per face: floor 1.0909091, ceiling
  // 0.1817458, walls 0.1818363, at the patches and at their vertices.
  Scene s = inside_cube();
  s.materials[0].kd = s.materials[1].kd = Rgb(0.5f);
  s.materials[0].emission = Rgb(1.0f);
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer r;
  keep_one_patch_per_face(s);
  Progress progress;
  r.solve(s, g, progress);
  EXPECT_TRUE(r.stats().solve.converged);
  EXPECT_EQ(r.stats().mesh.leaves, 6u);
  EXPECT_NEAR(object_mean(r, s, 0), 1.0909091f, 2e-5f);
  EXPECT_NEAR(object_mean(r, s, 1), 0.1817458f, 2e-5f);
  for (std::size_t w = 2; w < 6; ++w) EXPECT_NEAR(object_mean(r, s, w), 0.1818363f, 2e-5f) << w;
  for (const Rgb& v : r.vertex_radiosity(0)) EXPECT_NEAR(v.z, 1.0909091f, 2e-5f);
}

TEST(RadiosityRenderer, FurnaceThroughThePipeline) {
  // Every face of the closed cube emits 1 with reflectance rho: B = 1/(1 -
  // rho), exactly with one patch per face, and on average over each face
  // with hierarchical refinement (whose corner leaves carry their
  // ancestors' average factors, so single vertices may differ by a few
  // per cent).
  for (float rho : {0.5f, 0.9f}) {
    Scene s = inside_cube();
    for (Material& m : s.materials) {
      m.kd = Rgb(rho);
      m.emission = Rgb(1.0f);
    }
    const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
    const float expected = 1.0f / (1.0f - rho);
    for (bool refined : {false, true}) {
      RadiosityRenderer r;
      // Only the mesh depth goes back to its default: the whole settings
      // struct would also reset inside_cube()'s solver tolerance (1e-5) to
      // 1e-3, above this test's 1e-4.
      s.render.radiosity.max_levels = RadiositySettings{}.max_levels;
      if (!refined) keep_one_patch_per_face(s);
      Progress progress;
      r.solve(s, g, progress);
      EXPECT_TRUE(r.stats().solve.converged);
      // The hierarchy's factor errors are amplified like the light, by
      // 1/(1 - rho). One patch per face, the row sums' 2e-5 (above) move B
      // by rho / (1 - rho) times that (measured: 1.6e-4 at rho 0.9), plus
      // the solve's tolerance. (Until issue 16 this test set a 12-point
      // quadrature, which no scene can, and held 1e-4 at every rho.)
      const float tol = refined ? 0.005f / (1.0f - rho) : 1e-5f + 2e-5f * rho / (1.0f - rho);
      for (std::size_t o = 0; o < 6; ++o) {
        EXPECT_NEAR(object_mean(r, s, o), expected, tol * expected) << "rho " << rho << " object " << o;
        if (!refined) {
          for (const Rgb& v : r.vertex_radiosity(o)) EXPECT_NEAR(v.x, expected, tol * expected);
        }
      }
    }
  }
}

TEST(RadiosityRenderer, CornellBoxConvergesWithColourBleedingAndSoftShadows) {
  const Scene scene = cornell_box();
  const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
  RadiosityRenderer renderer;
  Progress progress;
  const Image image = renderer.render(scene, geometry, progress);
  const RadiosityStats& st = renderer.stats();
  EXPECT_TRUE(st.solve.converged);
  EXPECT_LT(st.solve.error_bound, scene.render.radiosity.tolerance);
  EXPECT_GT(st.mesh.links, st.mesh.leaves);
  if (const char* out = std::getenv("ILLUM_RADIOSITY_IMAGE")) write_image(out, image);

  // Colour bleeding: the white back wall is redder near the red wall (x =
  // 556) than near the green one (x = 0), and greener near the green one.
  const std::size_t back = object_index(scene, "back_wall");
  const std::vector<Rgb> v = renderer.vertex_radiosity(back);
  // back_wall's vertices: (549.6,0), (0,0), (0,548.8), (556,548.8) at z = 559.2.
  const Rgb near_red = v[0], near_green = v[1];
  EXPECT_GT(near_red.x / near_red.y, 1.15f * near_green.x / near_green.y);
  EXPECT_GT(near_green.y / near_green.x, 1.15f * near_red.y / near_red.x);

  // Soft shadows: in the image the floor right beside the short block's
  // shadowed side is darker than the open floor in front, but not black.
  // Pixel rows near the bottom see the floor; compare the floor's brightest
  // and darkest pixels along a row in front of the blocks.
  const int y = image.height - 8;
  float lo = 1.0f, hi = 0.0f;
  for (int x = image.width / 4; x < 3 * image.width / 4; ++x) {
    lo = std::min(lo, image.at(x, y).x);
    hi = std::max(hi, image.at(x, y).x);
  }
  EXPECT_GT(hi, 0.1f);
  EXPECT_GT(lo, 0.02f);
  // The lamp itself is far above 1 and shows clamped.
  const std::size_t light = object_index(scene, "light");
  for (const Rgb& b : renderer.vertex_radiosity(light)) EXPECT_GT(b.x, 17.0f);
}

TEST(RadiosityRenderer, CornellBoxConvergesAsTheMeshIsRefined) {
  // Finer link thresholds with clusters kept ever farther away: the mean
  // brightness of the floor, the ceiling and the back wall change less and
  // less, or by less than 1 % of the mean already.
  const Scene scene = cornell_box();
  const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
  const std::size_t objects[] = {object_index(scene, "floor"), object_index(scene, "ceiling"),
                                 object_index(scene, "back_wall")};
  const float eps[] = {0.08f, 0.02f, 0.005f};
  const float distance[] = {2.0f, 4.0f, 8.0f};
  float means[3][3];
  for (int k = 0; k < 3; ++k) {
    RadiosityRenderer r;
    Scene refined = scene;
    refined.render.radiosity.link_error = eps[k];
    refined.render.radiosity.cluster_distance = distance[k];
    Progress progress;
    r.solve(refined, geometry, progress);
    for (int j = 0; j < 3; ++j) means[k][j] = object_mean(r, refined, objects[j]);
  }
  for (int j = 0; j < 3; ++j) {
    const float first = std::abs(means[1][j] - means[0][j]), second = std::abs(means[2][j] - means[1][j]);
    EXPECT_LT(second, std::max(first, 0.01f * means[2][j])) << "object " << j << ": " << means[0][j] << " " << means[1][j] << " " << means[2][j];
    EXPECT_LT(second, 0.05f * means[2][j]) << "object " << j;
  }
}

// A 10 x 10 floor under a directional lamp shining straight down, and a
// 2 x 2 card facing up at height 1 over the floor's centre.
Scene lamp_scene() {
  Scene s;
  Material white;
  white.name = "white";
  white.kd = Rgb(0.5f);
  s.materials = {white};
  s.objects.push_back(quad_object("floor", 0, {0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}));
  s.objects.push_back(quad_object("card", 0, {4, 4, 1}, {6, 4, 1}, {6, 6, 1}, {4, 6, 1}));
  Light sun;
  sun.kind = DirectionalLight{{0.0f, 0.0f, -1.0f}};
  sun.color = Rgb(0.8f);
  s.lights = {sun};
  s.camera.world_from_camera = look_at_matrix({5, 5, 20}, {5, 5, 0}, {0, 1, 0});
  s.camera.width = s.camera.height = 32;
  s.render.method = Method::radiosity;
  return s;
}

TEST(RadiosityRenderer, LampsLightThroughShadowFeelers) {
  // Phong's diffuse term for a white surface, Ip cos(phi) = 0.8, times kd:
  // B = 0.4 where the sun reaches; the card (one-sided, its back to the
  // floor) exchanges nothing with the floor, so the floor's mean is 0.4
  // times its unshadowed share, 1 - 4/100.
  const Scene s = lamp_scene();
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer r;
  Progress progress;
  r.solve(s, g, progress);
  for (const Rgb& v : r.vertex_radiosity(0)) EXPECT_NEAR(v.x, 0.4f, 1e-5f);
  for (const Rgb& v : r.vertex_radiosity(1)) EXPECT_NEAR(v.x, 0.4f, 1e-5f);
  EXPECT_NEAR(object_mean(r, s, 0), 0.4f * 0.96f, 2e-3f);
  EXPECT_GT(r.stats().lamp_rays, 0u);
}

TEST(RadiosityRenderer, InterpolationHasNoCracksWhereRefinementLevelsMeet) {
  // A point lamp low over one corner of the floor: the lamp refinement makes
  // small leaves there beside large ones (T-vertices). Brightness
  // interpolated without cracks is continuous, so the largest step between
  // neighbouring pixels halves when the pixels do; a crack would keep it.
  Scene s = lamp_scene();
  s.objects.pop_back();  // no card
  PointLight lamp;
  lamp.position = {2.0f, 2.0f, 1.5f};
  s.lights[0].kind = lamp;
  s.camera.projection = Camera::Projection::orthographic;
  s.camera.ortho_height = 10.0f;
  s.camera.world_from_camera = look_at_matrix({5, 5, 10}, {5, 5, 0}, {0, 1, 0});
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer r;
  Progress progress;
  float steps[2];
  for (int k = 0; k < 2; ++k) {
    s.camera.width = s.camera.height = 128 << k;
    r.invalidate(SceneChange::camera);
    const Image image = r.render(s, g, progress);
    float worst = 0.0f;
    for (int y = 1; y < image.height - 1; ++y)
      for (int x = 1; x < image.width - 2; ++x) {
        worst = std::max(worst, std::abs(image.at(x + 1, y).x - image.at(x, y).x));
        worst = std::max(worst, std::abs(image.at(x, y + 1).x - image.at(x, y).x));
      }
    steps[k] = worst;
  }
  EXPECT_GT(r.stats().mesh.leaves, r.stats().mesh.base_patches);
  EXPECT_LT(steps[1], 0.7f * steps[0]) << steps[0] << " " << steps[1];
}

bool same_pixels(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(glm::vec4)) == 0;
}

// A fresh renderer's image of `s`, on one thread (the kept renders use three).
Image fresh_image(Scene s) {
  s.render.threads = 1;
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer r;
  Progress progress;
  return r.render(s, g, progress);
}

TEST(RadiosityRenderer, MaterialEditsResolveWithoutRays) {
  Scene s = lamp_scene();
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer r;
  Progress progress;
  r.render(s, g, progress);
  const std::uint64_t mesh_rays = r.stats().mesh.rays;
  EXPECT_TRUE(r.stats().remeshed);
  EXPECT_TRUE(r.stats().regathered) << "the two-pass display's final gather";
  EXPECT_GT(r.stats().gather_rays, 0u);

  // A kd edit re-weights the final gather's kept rays (the image is still a
  // fresh render's: KeptPrimaryHitsServeEditsUntilTheViewOrGeometryChanges).
  s.materials[0].kd = Rgb(0.25f);
  r.invalidate(SceneChange::materials);
  r.render(s, g, progress);
  EXPECT_FALSE(r.stats().remeshed);
  EXPECT_FALSE(r.stats().relit);
  EXPECT_TRUE(r.stats().resolved);
  EXPECT_FALSE(r.stats().regathered);
  EXPECT_EQ(r.stats().mesh.rays, mesh_rays);
  for (const Rgb& v : r.vertex_radiosity(0)) EXPECT_NEAR(v.x, 0.2f, 1e-5f);

  // ks and n play no part in radiosity: the solution, and the image, stay
  // exactly as they were (no re-solve), which is also what a fresh render of
  // the same kd and emission solves to.
  const Image before_specular = r.render(s, g, progress);
  s.materials[0].ks = Rgb(0.7f);
  s.materials[0].n = 40.0f;
  r.invalidate(SceneChange::materials);
  EXPECT_TRUE(same_pixels(r.render(s, g, progress), before_specular)) << "ks/n edit";
  EXPECT_FALSE(r.stats().resolved);
  s.materials[0].emission = Rgb(0.01f);
  r.invalidate(SceneChange::materials);
  r.render(s, g, progress);
  EXPECT_TRUE(r.stats().resolved) << "an emission edit re-solves";
  s.materials[0].emission = Rgb(0.0f);
  r.invalidate(SceneChange::materials);
  r.render(s, g, progress);
  EXPECT_TRUE(r.stats().resolved);

  // A new camera: the solution and its final gather are view-independent.
  s.camera.world_from_camera = look_at_matrix({5, -20, 10}, {5, 5, 0}, {0, 0, 1});
  r.invalidate(SceneChange::camera);
  r.render(s, g, progress);
  EXPECT_FALSE(r.stats().remeshed);
  EXPECT_FALSE(r.stats().relit);
  EXPECT_FALSE(r.stats().resolved);
  EXPECT_FALSE(r.stats().regathered);

  // A brighter lamp: the hierarchy is refined for the lamps, so it is built
  // again (as a fresh render would build it) and lit again.
  s.lights[0].color = Rgb(1.0f);
  r.invalidate(SceneChange::lights);
  r.render(s, g, progress);
  EXPECT_TRUE(r.stats().remeshed);
  EXPECT_TRUE(r.stats().relit);
  EXPECT_TRUE(r.stats().regathered);
  for (const Rgb& v : r.vertex_radiosity(0)) EXPECT_NEAR(v.x, 0.25f, 1e-5f);

  r.invalidate(SceneChange::geometry);
  EXPECT_FALSE(r.has_solution());
  r.render(s, g, progress);
  EXPECT_TRUE(r.stats().remeshed);
}

TEST(RadiosityRenderer, CornellBoxEmissionEditKeepsTheLinks) {
  Scene s = cornell_box();
  s.camera.width = s.camera.height = 16;
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer r;
  Progress progress;
  r.solve(s, g, progress);
  const std::size_t back = object_index(s, "back_wall");
  const std::vector<Rgb> before = r.vertex_radiosity(back);
  const std::size_t links = r.stats().mesh.links;
  // Light is linear in the emission: doubling E doubles every B.
  s.materials[3].emission = Rgb(34.0f);
  r.invalidate(SceneChange::materials);
  r.solve(s, g, progress);
  EXPECT_FALSE(r.stats().remeshed);
  EXPECT_EQ(r.stats().mesh.links, links);
  const std::vector<Rgb> after = r.vertex_radiosity(back);
  for (std::size_t i = 0; i < before.size(); ++i) EXPECT_NEAR(after[i].x, 2.0f * before[i].x, 0.01f * before[i].x);
}

TEST(RadiosityRenderer, KeptPrimaryHitsServeEditsUntilTheViewOrGeometryChanges) {
  // The lamp scene with a point lamp (so the lamps refine the mesh), two
  // samples per pixel, 40 x 30.
  Scene s = lamp_scene();
  s.lights[0].kind = PointLight{{3.0f, 4.0f, 6.0f}};
  s.camera.width = 40;
  s.camera.height = 30;
  s.render.samples = 2;
  s.render.threads = 3;  // fresh_image renders on one
  const std::uint64_t samples = 40u * 30u * 2u;
  SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer r;
  Progress progress;
  EXPECT_TRUE(same_pixels(r.render(s, g, progress), fresh_image(s))) << "initial";
  EXPECT_EQ(r.stats().render_rays, samples);
  EXPECT_EQ(r.stats().render_located, samples);
  EXPECT_GT(r.stats().view_bytes, 0u);

  // A light edit rebuilds the mesh: the kept hits are located again in the
  // new one, not traced, and the image is a fresh render's.
  s.lights[0].color = Rgb(0.9f, 0.6f, 0.3f);
  r.invalidate(SceneChange::lights);
  EXPECT_TRUE(same_pixels(r.render(s, g, progress), fresh_image(s))) << "light edit";
  EXPECT_TRUE(r.stats().remeshed);
  EXPECT_EQ(r.stats().render_rays, 0u);
  EXPECT_EQ(r.stats().render_located, samples);

  // A material edit re-solves from the previous solution (within the
  // solver's bound of a fresh one): neither traced nor located, and exactly
  // the image that tracing and locating every sample again gives for that
  // solution.
  s.materials[0].kd = Rgb(0.3f, 0.6f, 0.2f);
  r.invalidate(SceneChange::materials);
  const Image edited = r.render(s, g, progress);
  EXPECT_TRUE(r.stats().resolved);
  EXPECT_EQ(r.stats().render_rays, 0u);
  EXPECT_EQ(r.stats().render_located, 0u);
  r.invalidate(SceneChange::camera);  // the same camera: the hits are dropped, the solution kept
  EXPECT_TRUE(same_pixels(r.render(s, g, progress), edited)) << "material edit";
  EXPECT_FALSE(r.stats().resolved);
  EXPECT_EQ(r.stats().render_rays, samples);

  // From here on compare with fresh renders: a light edit makes the
  // solution a fresh one again.
  s.lights[0].color = Rgb(0.7f);
  r.invalidate(SceneChange::lights);
  EXPECT_TRUE(same_pixels(r.render(s, g, progress), fresh_image(s))) << "second light edit";

  s.camera.world_from_camera = look_at_matrix({2, -6, 12}, {5, 5, 0}, {0, 0, 1});
  r.invalidate(SceneChange::camera);
  EXPECT_TRUE(same_pixels(r.render(s, g, progress), fresh_image(s))) << "camera move";
  EXPECT_EQ(r.stats().render_rays, samples);

  s.camera.width = 24;
  s.camera.height = 20;
  r.invalidate(SceneChange::camera);
  EXPECT_TRUE(same_pixels(r.render(s, g, progress), fresh_image(s))) << "resize";
  EXPECT_EQ(r.stats().render_rays, 24u * 20u * 2u);

  s.render.samples = 3;
  r.invalidate(SceneChange::settings);
  EXPECT_TRUE(same_pixels(r.render(s, g, progress), fresh_image(s))) << "samples";
  EXPECT_EQ(r.stats().render_rays, 24u * 20u * 3u);

  // A view change nobody announced (a Session's per-render override)
  // misses the kept view by itself.
  s.camera.width = 16;
  EXPECT_TRUE(same_pixels(r.render(s, g, progress), fresh_image(s))) << "unannounced resize";
  EXPECT_EQ(r.stats().render_rays, 16u * 20u * 3u);

  // A geometry edit: the card moves, in place in the same SceneGeometry.
  s.objects[1].world_from_object = glm::translate(glm::mat4(1.0f), glm::vec3(-2.0f, 1.0f, 0.5f));
  update_object_transform(g, s, 1);
  r.invalidate(SceneChange::geometry);
  EXPECT_TRUE(same_pixels(r.render(s, g, progress), fresh_image(s))) << "geometry edit";
  EXPECT_TRUE(r.stats().remeshed);
  EXPECT_EQ(r.stats().render_rays, 16u * 20u * 3u);
}

TEST(RadiosityRenderer, TwoViewsKeepTheirHits) {
  // The viewport's quick image and its refinement alternate: both stay kept.
  Scene s = lamp_scene();
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer r;
  Progress progress;
  Scene quick = s;
  quick.camera.width = quick.camera.height = 8;
  r.render(quick, g, progress);
  r.render(s, g, progress);
  for (float kd : {0.2f, 0.3f}) {
    s.materials[0].kd = quick.materials[0].kd = Rgb(kd);
    r.invalidate(SceneChange::materials);
    const Image q = r.render(quick, g, progress);
    EXPECT_EQ(r.stats().render_rays, 0u);
    const Image full = r.render(s, g, progress);
    EXPECT_EQ(r.stats().render_rays, 0u);
    EXPECT_NEAR(full.at(16, 16).x, 0.8f * kd, 1e-4f);
    EXPECT_NEAR(q.at(4, 4).x, 0.8f * kd, 1e-4f);
  }
}

TEST(RadiosityRenderer, ADiscardRenderKeepsNoView) {
  // A caller that renders once (the CLI) asks for ViewKeeping::discard: the
  // same image, nothing kept, so the next render of the view traces again.
  Scene s = lamp_scene();
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  const std::uint64_t samples = static_cast<std::uint64_t>(s.camera.width) * s.camera.height;
  RadiosityRenderer r;
  Progress progress;
  RenderRequest once;
  once.views = ViewKeeping::discard;
  PassBuffers none;
  const Image image = r.render_passes(s, g, once, none, progress);
  EXPECT_TRUE(same_pixels(image, fresh_image(s)));
  EXPECT_EQ(r.stats().view_bytes, 0u);
  EXPECT_EQ(r.stats().render_rays, samples);
  EXPECT_TRUE(same_pixels(r.render(s, g, progress), image));
  EXPECT_EQ(r.stats().render_rays, samples) << "nothing was kept to reuse";
  EXPECT_GT(r.stats().view_bytes, 0u) << "a keeping render keeps";
}

TEST(RadiosityRenderer, CancelledRenderLeavesNoStaleHits) {
  // Cancelled part way through the image: the tiles done keep their hits,
  // the others are traced by the next render, which is the image of a
  // renderer that was never interrupted.
  Scene s = lamp_scene();
  s.camera.width = 320;
  s.camera.height = 240;
  s.render.samples = 16;
  s.render.threads = 2;
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer interrupted, whole;
  Progress progress;
  interrupted.solve(s, g, progress);
  whole.render(s, g, progress);
  bool cancelled = false;
  Progress part_way([](double fraction) { return fraction < 0.97; }, nullptr);
  try {
    interrupted.render(s, g, part_way);
  } catch (const Error& e) {
    cancelled = e.status() == Status::cancelled;
  }
  s.materials[0].kd = Rgb(0.3f);
  interrupted.invalidate(SceneChange::materials);
  whole.invalidate(SceneChange::materials);
  const Image image = interrupted.render(s, g, progress);
  std::printf("cancelled part way: %s; the next render traced %llu of %u rays\n", cancelled ? "yes" : "no",
              static_cast<unsigned long long>(interrupted.stats().render_rays), 320u * 240u * 16u);
  if (cancelled) {
    EXPECT_GT(interrupted.stats().render_rays, 0u);
    EXPECT_LT(interrupted.stats().render_rays, 320u * 240u * 16u);
  }
  EXPECT_TRUE(same_pixels(image, whole.render(s, g, progress)));
  EXPECT_EQ(whole.stats().render_rays, 0u);
}

TEST(RadiosityRenderer, HitsOverAnEighthOfTheMemoryCapAreNotKept) {
  // 32 x 32 x 4 samples of 36 bytes are 147 KiB, over an eighth of a 1 MiB
  // cap: every render traces again, into per-tile buffers, and gives the
  // images of a renderer that keeps its hits.
  Scene s = lamp_scene();
  s.render.samples = 4;
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer capped, kept;
  Progress progress;
  const std::uint64_t limit = memory_limit_bytes();
  for (int k = 0; k < 2; ++k) {
    s.materials[0].kd = Rgb(0.3f + 0.2f * static_cast<float>(k));
    capped.invalidate(SceneChange::materials);
    kept.invalidate(SceneChange::materials);
    set_memory_limit_bytes(1u << 20);
    Image image;
    try {
      image = capped.render(s, g, progress);
    } catch (...) {
      set_memory_limit_bytes(limit);
      throw;
    }
    set_memory_limit_bytes(limit);
    EXPECT_EQ(capped.stats().render_rays, 32u * 32u * 4u);
    EXPECT_EQ(capped.stats().view_bytes, 0u);
    EXPECT_TRUE(same_pixels(image, kept.render(s, g, progress))) << k;
  }
  EXPECT_EQ(kept.stats().render_rays, 0u);
}

TEST(RadiosityRenderer, ASolveStoppedBeforeItsToleranceWarnsWithATrueBound) {
  // The furnace cube (B = 1 / (1 - rho) = 10 everywhere) stopped after 3
  // sweeps: the warning names the sweeps, the tolerance and the bound, and
  // the bound holds against the exact answer. A converged solve warns of
  // nothing.
  Scene s = inside_cube();
  for (Material& m : s.materials) {
    m.kd = Rgb(0.9f);
    m.emission = Rgb(1.0f);
  }
  s.render.radiosity.max_iterations = 3;
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer r;
  keep_one_patch_per_face(s);
  Progress progress;
  r.solve(s, g, progress);
  const SolveReport& report = r.stats().solve;
  EXPECT_FALSE(report.converged);
  const std::string w = r.warning();
  EXPECT_NE(w.find("stopped after 3 sweeps"), std::string::npos) << w;
  EXPECT_NE(w.find("render.radiosity.max_iterations"), std::string::npos) << w;
  EXPECT_NE(w.find("error bound"), std::string::npos) << w;
  double worst = 0.0;
  for (std::size_t o = 0; o < 6; ++o)
    for (const Rgb& v : r.vertex_radiosity(o)) worst = std::max(worst, std::abs(static_cast<double>(v.x) - 10.0));
  EXPECT_GT(worst, 1.0);
  EXPECT_LE(worst, report.error_bound * 1.0001);
  s.render.radiosity.max_iterations = 1000;
  r.solve(s, g, progress);
  EXPECT_TRUE(r.stats().solve.converged);
  EXPECT_EQ(r.warning(), "");
}

TEST(RadiosityRenderer, ImagesShowTheBrightnessClampedWithAlpha) {
  const Scene s = lamp_scene();
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer r;
  Progress progress;
  const Image image = r.render(s, g, progress);
  ASSERT_EQ(image.width, 32);
  // Looking straight down: the card (lit, 0.4) in the centre, the lit floor
  // beside it, nothing in the corners.
  EXPECT_NEAR(image.at(16, 16).x, 0.4f, 1e-4f);
  EXPECT_EQ(image.at(16, 16).w, 1.0f);
  EXPECT_EQ(image.at(0, 0), glm::vec4(0.0f));
  EXPECT_NEAR(image.at(8, 16).x, 0.4f, 1e-4f);
}

TEST(RadiosityRenderer, ErrorsNameWhatIsWrong) {
  RadiosityRenderer r;
  EXPECT_THROW(r.vertex_radiosity(0), Error);
  Scene s = lamp_scene();
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  Progress progress;
  // The settings and reflectances are validate_scene's to check (once, with
  // a scene file's messages: scene_errors_test holds them), not the
  // renderer's: a Session hands it valid scenes only.
  s.render.radiosity.tolerance = 0.0f;
  try {
    validate_scene(s);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("render.radiosity.tolerance"), std::string::npos) << e.what();
  }
  s.render.radiosity.tolerance = 1e-3f;
  r.solve(s, g, progress);
  try {
    r.vertex_radiosity(7);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("objects[7]"), std::string::npos) << e.what();
  }
}

TEST(RadiosityRenderer, EmptyAndSingleTriangleScenes) {
  Scene s = lamp_scene();
  s.objects.clear();
  RadiosityRenderer r;
  Progress progress;
  const Image empty = r.render(s, build_scene_geometry(s, NormalWeighting::equal), progress);
  EXPECT_EQ(empty.at(3, 3), glm::vec4(0.0f));
  // One triangle: one root, nothing to exchange with, lit by the sun.
  Object tri;
  tri.name = "tri";
  tri.materials = {0};
  tri.mesh.positions = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}};
  tri.mesh.triangles = {{0, 1, 2}};
  s.objects.push_back(tri);
  r.invalidate(SceneChange::geometry);
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  r.render(s, g, progress);
  EXPECT_EQ(r.stats().mesh.links, 0u);
  for (const Rgb& v : r.vertex_radiosity(0)) EXPECT_NEAR(v.x, 0.4f, 1e-5f);
}

TEST(RadiosityRenderer, ReportsProgressInOrder) {
  const Scene s = cornell_box();
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer r;
  std::vector<double> seen;
  Progress progress(
      [&](double f) {
        seen.push_back(f);
        return true;
      },
      nullptr);
  r.render(s, g, progress);
  ASSERT_FALSE(seen.empty());
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_GE(seen[i], 0.0);
    EXPECT_LE(seen[i], 1.0);
    if (i > 0) {
      EXPECT_GE(seen[i], seen[i - 1]) << "at report " << i;
    }
  }
}

TEST(RadiosityRenderer, Cancels) {
  const Scene s = cornell_box();
  const SceneGeometry g = build_scene_geometry(s, NormalWeighting::equal);
  RadiosityRenderer r;
  std::atomic<int> flag{1};
  Progress progress({}, &flag);
  try {
    r.render(s, g, progress);
    ADD_FAILURE() << "not cancelled";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::cancelled);
  }
}

}  // namespace
}  // namespace illum
