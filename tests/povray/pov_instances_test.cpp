// The POV-Ray export of a scene with instances (issue 15) is, text for text,
// the export of the same scene with each instance written as its own copy of
// the mesh: one mesh2 per instance, in world space, with its instance's
// materials (and uvs for a textured one). The rendered comparison of an
// instanced scene against POV-Ray is tests/scenes/raytrace_instances.json in
// the reference suite (povray_compare.raytrace_instances).
#include <gtest/gtest.h>

#include "core/geometry/scene_geometry.h"
#include "povray_compare/sdl_writer.h"
#include "tests/support/instanced_scene.h"

namespace illum {
namespace {

pov::SdlExport exported(const Scene& scene) {
  return pov::export_scene(scene, build_scene_geometry(scene, scene.render.normal_weighting));
}

TEST(PovInstances, ExportEqualsTheExportOfCopiedMeshes) {
  for (Method method : {Method::raytrace, Method::raster}) {
    SCOPED_TRACE(method_name(method));
    const Scene s = test_support::instanced_scene(method);
    const pov::SdlExport a = exported(s), b = exported(test_support::flattened_copy(s));
    EXPECT_EQ(a.sdl, b.sdl);
    EXPECT_EQ(a.ini, b.ini);
    EXPECT_EQ(a.approximations.size(), b.approximations.size());
    // Every instance is there: 1 ground + 7 instances.
    std::size_t meshes = 0;
    for (std::size_t at = 0; (at = a.sdl.find("mesh2 {  // object", at)) != std::string::npos; ++at) ++meshes;
    EXPECT_GE(meshes, 8u);
  }
}

}  // namespace
}  // namespace illum
