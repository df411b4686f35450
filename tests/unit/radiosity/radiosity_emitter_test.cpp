// Emitting patches gathered as area lights (core/radiosity/emitter_light.h,
// issue 13): the per-pixel and per-leaf feelers are jittered by a hash of
// their point, not by a thread's or tile's state, so the image and the
// solution are the same bit for bit for any thread count.
#include <string>

#include <gtest/gtest.h>

#include "core/geometry/scene_geometry.h"
#include "core/radiosity/radiosity_renderer.h"
#include "core/scene/scene_io.h"

namespace illum {
namespace {

TEST(RadiosityEmitters, CornellBoxIsTheSameForAnyThreadCount) {
  Scene scene = read_scene_file(std::string(ILLUM_SOURCE_DIR) + "/tests/scenes/cornell_box.json");
  scene.camera.width = scene.camera.height = 40;
  scene.render.samples = 2;
  const SceneGeometry geometry = build_scene_geometry(scene, NormalWeighting::equal);
  Image images[2];
  std::vector<Rgb> floors[2];
  const int threads[2] = {1, 3};
  for (int k = 0; k < 2; ++k) {
    scene.render.threads = threads[k];
    RadiosityRenderer renderer;
    Progress progress;
    images[k] = renderer.render(scene, geometry, progress);
    floors[k] = renderer.vertex_radiosity(0);
    EXPECT_GT(renderer.stats().render_feelers, 0u) << "the lamp patch is gathered per pixel";
  }
  ASSERT_EQ(images[0].pixels.size(), images[1].pixels.size());
  for (std::size_t i = 0; i < images[0].pixels.size(); ++i)
    ASSERT_EQ(images[0].pixels[i], images[1].pixels[i]) << "pixel " << i;
  EXPECT_EQ(floors[0], floors[1]);
}

}  // namespace
}  // namespace illum
