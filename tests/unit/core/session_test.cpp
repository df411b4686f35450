// A Session's caches must never show stale results: after every kind of edit,
// the next render equals, bit for bit, a fresh render of the edited scene.
// The one exception is radiosity after a material edit: its re-solve starts
// from the previous solution (issue 5's fast re-solve, no rays cast), so it
// agrees with a fresh solve to within the solver's stopping bound, and the
// renders that follow it inherit that. It is compared at that bound.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "core/radiosity/radiosity_renderer.h"
#include "core/raytrace/ray_tracer.h"
#include "core/render/session.h"
#include "core/scene/default_scene.h"
#include "core/util/error.h"

namespace illum {
namespace {

Scene small_default_scene(Method method, Shading shading) {
  Scene s = make_default_scene();
  s.camera.width = 96;
  s.camera.height = 72;
  s.render.method = method;
  s.render.shading = shading;
  s.render.radiosity.max_patch_size = 1.0f;
  return s;
}

Image fresh_render(const Scene& scene) {
  Progress progress;
  return render_scene(scene, {}, progress);
}

// `tolerance` 0 means bit for bit.
void expect_identical(const Image& a, const Image& b, const char* what, float tolerance = 0.0f) {
  ASSERT_EQ(a.width, b.width) << what;
  ASSERT_EQ(a.height, b.height) << what;
  float largest = 0.0f;  // how far apart they are
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) largest = std::max(largest, std::fabs(a.pixels[i][c] - b.pixels[i][c]));
  if (tolerance > 0.0f) {
    EXPECT_LE(largest, tolerance) << what << ": the cached render differs from a fresh one by up to " << largest;
    return;
  }
  EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(glm::vec4)), 0)
      << what << ": the cached render differs from a fresh one (by up to " << largest << ")";
}

struct Case {
  Method method;
  Shading shading;
};

class SessionEdits : public ::testing::TestWithParam<Case> {};

TEST_P(SessionEdits, EveryEditGivesTheImageOfAFreshRender) {
  const Case c = GetParam();
  // See the top of the file: a radiosity re-solve after a material edit and
  // a fresh solve each stop once the residual bound |r|/(1 - rho_max) is
  // under the tolerance (1e-3), so each is within that bound of the exact
  // solution, and they are within twice it of each other; the default
  // scene's rho_max is 0.8, and 2 * 1e-3 / (1 - 0.8) = 1e-2.
  const float warm_start = c.method == Method::radiosity ? 1e-2f : 0.0f;
  float tol = 0.0f;
  Session session(small_default_scene(c.method, c.shading));
  Progress progress;
  const Image first = session.render({}, progress);
  expect_identical(first, fresh_render(session.scene()), "initial", tol);

  Material m = session.scene().materials[0];
  m.kd = {0.1f, 0.7f, 0.2f};
  m.ks = Rgb(0.9f);
  m.n = 5.0f;
  session.set_material(0, m);
  tol = warm_start;
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "material edit", tol);

  Light l = session.scene().lights[0];
  l.color = Rgb(0.3f, 0.2f, 0.9f);
  l.kind = PointLight{{2.0f, -3.0f, 4.0f}};
  session.set_light(0, l);
  tol = 0.0f;  // a light edit rebuilds the radiosity hierarchy: exact again
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "light edit", tol);

  Camera cam = session.scene().camera;
  cam.world_from_camera = glm::inverse(glm::lookAt(glm::vec3(2.0f, -6.0f, 4.0f), glm::vec3(0.0f, 0.0f, 0.5f),
                                                   glm::vec3(0.0f, 0.0f, 1.0f)));
  session.set_camera(cam);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "camera move", tol);

  cam.width = 64;
  cam.height = 40;
  session.set_camera(cam);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "resize", tol);

  session.set_object_transform(0, glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f, 0.5f, 1.2f)));
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "transform edit", tol);

  RenderSettings r = session.scene().render;
  r.samples = 4;
  session.set_render_settings(r);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "settings edit", tol);

  // Overrides apply to one render only and leave the caches consistent.
  RenderOverrides o;
  o.width = 32;
  o.height = 24;
  Scene overridden = session.scene();
  overridden.camera.width = 32;
  overridden.camera.height = 24;
  expect_identical(session.render(o, progress), fresh_render(overridden), "override", tol);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "after override", tol);

  // The quick first image is a fresh render at the reduced resolution with
  // one sample: 64 x 40 / 3, rounded up, is 22 x 14.
  RenderOverrides quick;
  quick.preview_divisor = 3;
  Scene reduced = session.scene();
  reduced.camera.width = 22;
  reduced.camera.height = 14;
  reduced.render.samples = 1;
  expect_identical(session.render(quick, progress), fresh_render(reduced), "quick first image", tol);

  // A material edit after it: both the quick image and the refinement of a
  // progressive render are fresh renders of the edited scene.
  m.kd = {0.6f, 0.3f, 0.5f};
  session.set_material(0, m);
  tol = warm_start;
  reduced.materials = session.scene().materials;
  Image preview;
  const Image full = session.render_progressive({}, progress, [&](const Image& p) { preview = p; }, 3);
  expect_identical(preview, fresh_render(reduced), "progressive: quick image after an edit", tol);
  expect_identical(full, fresh_render(session.scene()), "progressive: refinement after an edit", tol);
}

// A mesh edit replaces an object whole (mesh, material slots, transform,
// name); every method rebuilds its geometry, so the image is exactly that of
// a fresh scene built with the new mesh, radiosity included.
TEST_P(SessionEdits, ObjectMeshEditGivesTheImageOfAFreshSceneWithTheNewMesh) {
  const Case c = GetParam();
  const Scene original = small_default_scene(c.method, c.shading);
  ASSERT_GE(original.objects.size(), 3u);
  Session session(original);
  Progress progress;
  session.render({}, progress);

  // Object 0 becomes a copy of object 2's mesh, elsewhere, with every
  // triangle in its own material slot pattern.
  Object replacement = original.objects[2];
  replacement.name = "replacement";
  replacement.world_from_object = glm::translate(glm::mat4(1.0f), glm::vec3(-0.8f, 0.6f, 0.4f)) *
                                  glm::scale(glm::mat4(1.0f), glm::vec3(0.7f));
  replacement.materials = {original.objects[0].materials[0], original.objects[2].materials[0]};
  replacement.mesh.material_indices.assign(replacement.mesh.triangles.size(), 0);
  for (std::size_t t = 0; t < replacement.mesh.material_indices.size(); t += 2)
    replacement.mesh.material_indices[t] = 1;
  session.set_object_mesh(0, replacement);
  Scene rebuilt = original;
  rebuilt.objects[0] = replacement;
  expect_identical(session.render({}, progress), fresh_render(rebuilt), "mesh edit");

  // A second mesh edit after a camera move: nothing of the first is kept.
  Camera cam = session.scene().camera;
  cam.world_from_camera = glm::inverse(glm::lookAt(glm::vec3(3.0f, -5.0f, 3.5f), glm::vec3(0.0f, 0.0f, 0.5f),
                                                   glm::vec3(0.0f, 0.0f, 1.0f)));
  session.set_camera(cam);
  session.render({}, progress);
  session.set_object_mesh(1, original.objects[0]);
  rebuilt.camera = cam;
  rebuilt.objects[1] = original.objects[0];
  expect_identical(session.render({}, progress), fresh_render(rebuilt), "second mesh edit");
}

TEST(Session, BadObjectMeshEditIsRefusedNamingTheField) {
  Session session(small_default_scene(Method::raster, Shading::phong));
  Progress progress;
  session.render({}, progress);
  try {
    session.set_object_mesh(9, session.scene().objects[0]);
    FAIL() << "objects[9] was replaced";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("objects[9]"), std::string::npos) << e.what();
  }
  // Checked by the edit itself, naming the element; the session is left as
  // it was.
  Object bad = session.scene().objects[1];
  bad.mesh.triangles[3] = glm::uvec3(0, 1, static_cast<unsigned>(bad.mesh.positions.size()));
  try {
    session.set_object_mesh(1, bad);
    FAIL() << "a triangle with a vertex index out of range was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("objects[1].mesh.triangles[11]"), std::string::npos) << e.what();
  }
  const std::size_t objects = session.scene().objects.size();
  try {
    session.add_object(bad);
    FAIL() << "a triangle with a vertex index out of range was added";
  } catch (const Error& e) {
    const std::string where = "objects[" + std::to_string(objects) + "].mesh.triangles[11]";
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
  }
  EXPECT_EQ(session.scene().objects.size(), objects);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "after the refused mesh edit");
}

INSTANTIATE_TEST_SUITE_P(AllMethods, SessionEdits,
                         ::testing::Values(Case{Method::raster, Shading::flat}, Case{Method::raster, Shading::gouraud},
                                           Case{Method::raster, Shading::phong},
                                           Case{Method::raytrace, Shading::phong},
                                           Case{Method::radiosity, Shading::gouraud}),
                         [](const auto& info) {
                           return std::string(method_name(info.param.method)) + "_" + shading_name(info.param.shading);
                         });

TEST(Session, EditFromAnotherThreadInterruptsTheRenderInFlight) {
  Scene s = make_default_scene();
  s.camera.width = 1600;
  s.camera.height = 1200;
  s.render.samples = 16;
  Session session(s);
  std::atomic<bool> started{false};
  Progress progress([&](double) { started = true; return true; }, nullptr);
  double edit_wait_ms = 0.0;
  std::thread editor([&] {
    while (!started) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    Material m = session.scene().materials[0];
    m.kd = Rgb(0.2f);
    const auto t0 = std::chrono::steady_clock::now();
    session.set_material(0, m);
    edit_wait_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  });
  bool cancelled = false;
  try {
    session.render({}, progress);
  } catch (const Error& e) {
    cancelled = e.status() == Status::cancelled;
  }
  editor.join();
  EXPECT_TRUE(cancelled) << "the render finished before the edit could interrupt it";
  // The issue asks for 100 ms; the bound here is generous for a loaded
  // machine, the real figure is in the benchmarks.
  EXPECT_LT(edit_wait_ms, 1000.0) << "the edit waited this long for the render to stop";
  std::printf("edit waited %.1f ms for the render in flight to stop\n", edit_wait_ms);
  EXPECT_EQ(session.scene().materials[0].kd, Rgb(0.2f));
  // The session renders normally afterwards.
  Progress again;
  RenderOverrides small;
  small.width = 40;
  small.height = 30;
  small.samples = 1;
  EXPECT_NO_THROW(session.render(small, again));
}

const RayTracer& kept_ray_tracer(const Session& session) {
  const auto* r = dynamic_cast<const RayTracer*>(session.kept_renderer(Method::raytrace));
  if (!r) throw Error(Status::internal, "test", "no ray tracer kept");
  return *r;
}

// A scene whose primary hits matter to more than the local term: a mirror
// and a glass material, so a kept hit that were stale would change the
// reflected and refracted rays too.
Scene mirror_and_glass_scene() {
  Scene s = small_default_scene(Method::raytrace, Shading::phong);
  s.render.samples = 4;
  s.render.max_depth = 3;
  s.materials[0].reflect = Rgb(0.4f);
  if (s.materials.size() > 1) {
    s.materials[1].transmit = 0.5f;
    s.materials[1].ior = 1.5f;
  }
  return s;
}

TEST(Session, RayTracerDiscardRenderKeepsNoPrimaryHits) {
  // A caller that renders once (illum render) asks for ViewKeeping::discard:
  // the same image, and nothing kept, so a material edit after it traces
  // its primary rays again, while after a keeping render it does not.
  Session session(mirror_and_glass_scene());
  Progress progress;
  RenderOverrides once;
  once.views = ViewKeeping::discard;
  expect_identical(session.render(once, progress), fresh_render(session.scene()), "discarding render");
  Material m = session.scene().materials[0];
  m.kd = {0.2f, 0.8f, 0.1f};
  session.set_material(0, m);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "edit after discarding");
  EXPECT_FALSE(kept_ray_tracer(session).last_render_reused_primary_hits());
  EXPECT_EQ(kept_ray_tracer(session).last_counts().primary, 96u * 72u * 4u);
  m.kd = {0.6f, 0.1f, 0.3f};
  session.set_material(0, m);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "edit after keeping");
  EXPECT_TRUE(kept_ray_tracer(session).last_render_reused_primary_hits());
}

TEST(Session, RayTracerReusesPrimaryHitsOnlyForMaterialAndLightEdits) {
  Session session(mirror_and_glass_scene());
  Progress progress;
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "initial");
  EXPECT_FALSE(kept_ray_tracer(session).last_render_reused_primary_hits());

  Material m = session.scene().materials[0];
  m.kd = {0.2f, 0.8f, 0.1f};
  m.reflect = Rgb(0.7f);
  session.set_material(0, m);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "material edit");
  EXPECT_TRUE(kept_ray_tracer(session).last_render_reused_primary_hits());
  // Kept primary rays are not traced again: 96 x 72 x 4 of them.
  const std::uint64_t primary_after_edit = kept_ray_tracer(session).last_counts().primary;
  EXPECT_EQ(primary_after_edit, 0u);

  Light l = session.scene().lights[0];
  l.color = Rgb(0.9f, 0.5f, 0.2f);
  session.set_light(0, l);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "light edit");
  EXPECT_TRUE(kept_ray_tracer(session).last_render_reused_primary_hits());

  Camera cam = session.scene().camera;
  cam.world_from_camera = glm::inverse(glm::lookAt(glm::vec3(-3.0f, -5.0f, 3.0f), glm::vec3(0.0f, 0.0f, 0.5f),
                                                   glm::vec3(0.0f, 0.0f, 1.0f)));
  session.set_camera(cam);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "camera move");
  EXPECT_FALSE(kept_ray_tracer(session).last_render_reused_primary_hits());
  EXPECT_EQ(kept_ray_tracer(session).last_counts().primary, 96u * 72u * 4u);

  RenderSettings r = session.scene().render;
  r.samples = 9;
  session.set_render_settings(r);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "samples edit");
  EXPECT_FALSE(kept_ray_tracer(session).last_render_reused_primary_hits());

  session.set_object_transform(0, glm::translate(glm::mat4(1.0f), glm::vec3(0.3f, -0.2f, 0.9f)));
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "transform edit");
  EXPECT_FALSE(kept_ray_tracer(session).last_render_reused_primary_hits());
}

const RadiosityRenderer& kept_radiosity(const Session& session) {
  const auto* r = dynamic_cast<const RadiosityRenderer*>(session.kept_renderer(Method::radiosity));
  if (!r) throw Error(Status::internal, "test", "no radiosity renderer kept");
  return *r;
}

TEST(Session, RadiosityShadesKeptPrimaryHitsAfterAMaterialEdit) {
  Scene s = small_default_scene(Method::radiosity, Shading::gouraud);
  s.render.samples = 2;
  Session session(s);
  Progress progress;
  RenderOverrides quick;
  quick.preview_divisor = 4;
  session.render_progressive({}, progress, nullptr, 4);
  EXPECT_EQ(kept_radiosity(session).stats().render_rays, 96u * 72u * 2u);

  Material m = session.scene().materials[0];
  m.kd = {0.2f, 0.6f, 0.3f};
  session.set_material(0, m);
  // Both views of a progressive render keep their hits: neither the quick
  // image nor the refinement traces a ray or locates a sample again.
  const Image preview = session.render(quick, progress);
  EXPECT_TRUE(kept_radiosity(session).stats().resolved);
  EXPECT_EQ(kept_radiosity(session).stats().render_rays, 0u);
  const Image full = session.render({}, progress);
  EXPECT_EQ(kept_radiosity(session).stats().render_rays, 0u);
  EXPECT_EQ(kept_radiosity(session).stats().render_located, 0u);
  // The re-solve differs from a fresh solve within the solver's bound (see
  // the top of the file), so the kept hits are held against the same
  // solution rendered with every hit traced again: a camera "move" to where
  // it is drops them and keeps the solution.
  session.set_camera(session.scene().camera);
  expect_identical(session.render({}, progress), full, "kept hits against traced ones");
  EXPECT_FALSE(kept_radiosity(session).stats().resolved);
  EXPECT_EQ(kept_radiosity(session).stats().render_rays, 96u * 72u * 2u);
  expect_identical(session.render(quick, progress), preview, "kept hits against traced ones, quick image");
  EXPECT_EQ(kept_radiosity(session).stats().render_rays, 24u * 18u);

  // A light edit rebuilds the solution (exactly a fresh one) and keeps the
  // hits; a transform edit drops them.
  Light l = session.scene().lights[0];
  l.color = Rgb(0.8f, 0.7f, 0.4f);
  session.set_light(0, l);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "light edit");
  EXPECT_EQ(kept_radiosity(session).stats().render_rays, 0u);
  session.set_object_transform(0, glm::translate(glm::mat4(1.0f), glm::vec3(0.4f, -0.3f, 1.0f)));
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "transform edit");
  EXPECT_EQ(kept_radiosity(session).stats().render_rays, 96u * 72u * 2u);
}

TEST(Session, QuickImageAndRefinementKeepTheirOwnPrimaryHits) {
  Session session(mirror_and_glass_scene());
  Progress progress;
  RenderOverrides quick;
  quick.preview_divisor = 4;
  session.render_progressive({}, progress, nullptr, 4);
  Material m = session.scene().materials[0];
  m.kd = Rgb(0.5f);
  session.set_material(0, m);

  Scene reduced = session.scene();
  reduced.camera.width = 24;
  reduced.camera.height = 18;
  reduced.render.samples = 1;
  expect_identical(session.render(quick, progress), fresh_render(reduced), "quick image after the edit");
  EXPECT_TRUE(kept_ray_tracer(session).last_render_reused_primary_hits());
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "refinement after the edit");
  EXPECT_TRUE(kept_ray_tracer(session).last_render_reused_primary_hits());
}

TEST(Session, CancelledRayTraceLeavesNoStaleHits) {
  Scene s = mirror_and_glass_scene();
  s.camera.width = 320;
  s.camera.height = 240;
  Session session(s);
  // Cancelled about half way: the tiles done so far keep their hits.
  Progress halfway([](double fraction) { return fraction < 0.5; }, nullptr);
  try {
    session.render({}, halfway);
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::cancelled);
  }
  Material m = session.scene().materials[0];
  m.ks = Rgb(0.1f);
  m.n = 3.0f;
  session.set_material(0, m);
  Progress progress;
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "after a cancelled render");
}

TEST(Session, EditsAreValidatedWhereTheyAreMade) {
  Session session(small_default_scene(Method::raster, Shading::phong));
  Progress progress;
  session.render({}, progress);
  const Image before_edit = session.render({}, progress);
  Material m = session.scene().materials[0];
  m.kd = {0.5f, 2.0f, 0.5f};
  try {
    session.set_material(0, m);
    FAIL() << "kd 2 was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("materials[0].kd[1]"), std::string::npos) << e.what();
  }
  EXPECT_EQ(session.scene().materials[0].kd, small_default_scene(Method::raster, Shading::phong).materials[0].kd);
  expect_identical(session.render({}, progress), before_edit, "after the refused material edit");
  Light light = session.scene().lights[0];
  light.attenuation = glm::vec3(-1.0f, 0.0f, 0.0f);
  EXPECT_THROW(session.add_light(light), Error);
  EXPECT_THROW(session.set_light(0, light), Error);
  Camera camera = session.scene().camera;
  camera.width = 0;
  EXPECT_THROW(session.set_camera(camera), Error);
  RenderSettings settings = session.scene().render;
  settings.samples = 0;
  EXPECT_THROW(session.set_render_settings(settings), Error);
  EXPECT_THROW(session.set_ambient(Rgb(2.0f), Rgb(0.0f)), Error);
  expect_identical(session.render({}, progress), before_edit, "after the refused edits");
  m.kd = Rgb(0.5f);
  session.set_material(0, m);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "after the corrected edit");

  // A singular transform is refused by the edit itself (the geometry cannot
  // transform normals with it), and the session is left as it was.
  glm::mat4 singular(1.0f);
  singular[2][2] = 0.0f;
  const glm::mat4 before = session.scene().objects[0].world_from_object;
  try {
    session.set_object_transform(0, singular);
    FAIL() << "a singular transform was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("objects[0].transform"), std::string::npos) << e.what();
  }
  EXPECT_EQ(session.scene().objects[0].world_from_object, before);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "after the refused edit");
}

TEST(Session, ACallFromItsOwnRendersCallbackFailsInsteadOfDeadlocking) {
  Session session(small_default_scene(Method::raster, Shading::phong));
  Session other(small_default_scene(Method::raster, Shading::flat));
  std::string message;
  bool other_used = false;
  Progress progress(
      [&](double) {
        if (!message.empty()) return true;
        try {
          session.set_ambient(Rgb(0.1f), Rgb(0.0f));
          message = "accepted";
        } catch (const Error& e) {
          message = e.what();
        }
        other.set_ambient(Rgb(0.1f), Rgb(0.0f));  // another session may be used
        other_used = true;
        return true;
      },
      nullptr);
  session.render({}, progress);
  EXPECT_NE(message.find("own progress callback"), std::string::npos) << message;
  EXPECT_TRUE(other_used);
  // Edits made of several calls apply as one, nested in one hold.
  session.edit([](Session& s) {
    Material m = s.scene().materials[0];
    m.ks = Rgb(0.25f);
    s.set_material(0, m);
  });
  EXPECT_EQ(session.read([](Session& s) { return s.scene().materials[0].ks; }), Rgb(0.25f));
}

TEST(Session, OutOfRangeEditNamesTheItem) {
  Session session(make_default_scene());
  try {
    session.set_material(17, Material{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("materials[17]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace illum
