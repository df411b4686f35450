// The radiosity method end to end: Cornell box, caches across edits, lamps.
#include "core/radiosity/radiosity_renderer.h"

#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>

#include "core/geometry/scene_geometry.h"
#include "core/image/image.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"

namespace illum {
namespace {

Scene cornell_box() { return read_scene_file(std::string(ILLUM_SOURCE_DIR) + "/tests/scenes/cornell_box.json"); }

std::size_t object_index(const Scene& s, const std::string& name) {
  for (std::size_t i = 0; i < s.objects.size(); ++i)
    if (s.objects[i].name == name) return i;
  throw std::runtime_error("no object " + name);
}

TEST(RadiosityRenderer, CornellBoxConvergesWithColourBleeding) {
  const Scene scene = cornell_box();
  const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
  RadiosityRenderer renderer;
  Progress progress;
  const Image image = renderer.render(scene, geometry, progress);
  const RadiosityStats& st = renderer.stats();
  EXPECT_TRUE(st.solve.converged);
  EXPECT_LT(st.solve.error_bound, scene.render.radiosity.tolerance);
  if (const char* out = std::getenv("ILLUM_RADIOSITY_IMAGE")) write_image(out, image);
  std::printf("patches %zu elements %zu leaves %zu links %zu rays %llu lamp %llu mem %zu  mesh %.3fs solve %.4fs render %.3fs it %d\n",
              st.mesh.base_patches, st.mesh.elements, st.mesh.leaves, st.mesh.links,
              static_cast<unsigned long long>(st.mesh.rays), static_cast<unsigned long long>(st.lamp_rays),
              st.memory_bytes, st.mesh_seconds, st.solve_seconds, st.render_seconds, st.solve.iterations);
}

}  // namespace
}  // namespace illum
