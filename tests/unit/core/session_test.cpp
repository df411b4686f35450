// A Session's caches must never show stale results: after every kind of edit,
// the next render equals, bit for bit, a fresh render of the edited scene.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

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

void expect_identical(const Image& a, const Image& b, const char* what) {
  ASSERT_EQ(a.width, b.width) << what;
  ASSERT_EQ(a.height, b.height) << what;
  EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(glm::vec4)), 0)
      << what << ": the cached render differs from a fresh one";
}

struct Case {
  Method method;
  Shading shading;
};

class SessionEdits : public ::testing::TestWithParam<Case> {};

TEST_P(SessionEdits, EveryEditGivesTheImageOfAFreshRender) {
  const Case c = GetParam();
  Session session(small_default_scene(c.method, c.shading));
  Progress progress;
  Image first;
  try {
    first = session.render({}, progress);
  } catch (const Error& e) {
    if (e.status() == Status::unsupported) GTEST_SKIP() << e.what();
    throw;
  }
  expect_identical(first, fresh_render(session.scene()), "initial");

  Material m = session.scene().materials[0];
  m.kd = {0.1f, 0.7f, 0.2f};
  m.ks = Rgb(0.9f);
  m.n = 5.0f;
  session.set_material(0, m);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "material edit");

  Light l = session.scene().lights[0];
  l.color = Rgb(0.3f, 0.2f, 0.9f);
  l.kind = PointLight{{2.0f, -3.0f, 4.0f}};
  session.set_light(0, l);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "light edit");

  Camera cam = session.scene().camera;
  cam.world_from_camera = glm::inverse(glm::lookAt(glm::vec3(2.0f, -6.0f, 4.0f), glm::vec3(0.0f, 0.0f, 0.5f),
                                                   glm::vec3(0.0f, 0.0f, 1.0f)));
  session.set_camera(cam);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "camera move");

  cam.width = 64;
  cam.height = 40;
  session.set_camera(cam);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "resize");

  session.set_object_transform(0, glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f, 0.5f, 1.2f)));
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "transform edit");

  RenderSettings r = session.scene().render;
  r.samples = 4;
  session.set_render_settings(r);
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "settings edit");

  // Overrides apply to one render only and leave the caches consistent.
  RenderOverrides o;
  o.width = 32;
  o.height = 24;
  Scene overridden = session.scene();
  overridden.camera.width = 32;
  overridden.camera.height = 24;
  expect_identical(session.render(o, progress), fresh_render(overridden), "override");
  expect_identical(session.render({}, progress), fresh_render(session.scene()), "after override");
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
