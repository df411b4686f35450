// The radiosity mesh's accuracy settings (issue 16: settings nobody could
// reach): render.radiosity.link_error, max_levels, cluster_distance and
// visibility_rays, written in a scene file, read by the reader and handed
// through the Session to the renderer (the path of `illum render` and
// illum_load_scene), change the solve the way core/radiosity/radiosity_mesh.h says; at
// their defaults the solve is the one the renderer made before they were
// settable. The figures compared are the mesh's own counts (leaves, links,
// visibility rays), not timings.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/radiosity/radiosity_renderer.h"
#include "core/render/session.h"
#include "core/scene/scene_io.h"

namespace illum {
namespace {

// tests/scenes/cornell_box.json with `settings` merged into render.radiosity,
// read as a file's text is (parse_scene), then solved through a Session.
RadiosityMeshStats solve_with(const nlohmann::json& settings) {
  std::ifstream in(std::filesystem::path(ILLUM_SOURCE_DIR) / "tests" / "scenes" / "cornell_box.json");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j = nlohmann::json::parse(text.str());
  j["camera"]["resolution"] = {16, 16};
  j["render"]["method"] = "radiosity";
  for (const auto& [key, value] : settings.items()) j["render"]["radiosity"][key] = value;
  Session session(parse_scene(j.dump(), std::filesystem::path(ILLUM_SOURCE_DIR) / "tests" / "scenes"));
  Progress progress;
  session.render(RenderOverrides{}, progress);
  const auto* r = dynamic_cast<const RadiosityRenderer*>(session.kept_renderer(Method::radiosity));
  if (!r) throw std::logic_error("no radiosity renderer was kept");
  return r->stats().mesh;
}

TEST(RadiositySettings, DefaultsInTheFileSolveAsTheRenderersOwnDefaults) {
  const RadiosityMeshStats implicit = solve_with(nlohmann::json::object());
  const RadiosityMeshStats written = solve_with(
      {{"link_error", 0.02}, {"max_levels", 4}, {"cluster_distance", 3}, {"visibility_rays", 4}});
  EXPECT_EQ(written.leaves, implicit.leaves);
  EXPECT_EQ(written.links, implicit.links);
  EXPECT_EQ(written.rays, implicit.rays);
  EXPECT_GT(implicit.leaves, implicit.base_patches) << "the default mesh refines below its base patches";
}

TEST(RadiositySettings, EachSettingChangesTheMeshAsDocumented) {
  const RadiosityMeshStats base = solve_with(nlohmann::json::object());
  // max_levels 0: no element below its base patch.
  const RadiosityMeshStats whole = solve_with({{"max_levels", 0}});
  EXPECT_EQ(whole.leaves, whole.base_patches);
  EXPECT_LT(whole.links, base.links);
  // A smaller link error refines more.
  const RadiosityMeshStats fine = solve_with({{"link_error", 0.005}});
  EXPECT_GT(fine.leaves, base.leaves);
  EXPECT_GT(fine.links, base.links);
  // Clusters kept farther away are opened more often: more links.
  const RadiosityMeshStats far = solve_with({{"cluster_distance", 8}});
  EXPECT_GT(far.links, base.links);
  // More rays per link: more visibility rays for the same kind of mesh.
  const RadiosityMeshStats rays = solve_with({{"visibility_rays", 16}});
  EXPECT_GT(rays.rays, base.rays);
  std::printf("cornell_box links: default %zu, max_levels 0 %zu, link_error 0.005 %zu, cluster_distance 8 %zu\n",
              base.links, whole.links, fine.links, far.links);
}

TEST(RadiositySettings, AChangeThroughTheSessionRemeshes) {
  Scene scene = read_scene_file(std::filesystem::path(ILLUM_SOURCE_DIR) / "tests" / "scenes" / "cornell_box.json");
  scene.camera.width = scene.camera.height = 16;
  scene.render.method = Method::radiosity;
  Session session(std::move(scene));
  Progress progress;
  session.render(RenderOverrides{}, progress);
  const auto* r = dynamic_cast<const RadiosityRenderer*>(session.kept_renderer(Method::radiosity));
  ASSERT_NE(r, nullptr);
  const std::size_t before = r->stats().mesh.leaves;
  RenderSettings settings = session.scene().render;
  settings.radiosity.max_levels = 0;
  session.set_render_settings(settings);
  session.render(RenderOverrides{}, progress);
  EXPECT_TRUE(r->stats().remeshed);
  EXPECT_LT(r->stats().mesh.leaves, before);
  // Out of range, the edit is refused with the file's path and leaves the
  // settings as they were.
  settings.radiosity.max_levels = 11;
  try {
    session.set_render_settings(settings);
    ADD_FAILURE() << "max_levels 11 was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("render.radiosity.max_levels: is 11, at most 10"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(session.scene().render.radiosity.max_levels, 0);
}

}  // namespace
}  // namespace illum
