// The rasterizer draws instances from their shared meshes (issue 15): each
// instance's vertices placed by its own transform in the vertex stage
// (RasterGeometry), no flattened copy. The reference is the same scene with
// every instance written as its own copy of the mesh, rendered by the same
// renderer: a regression net holding that instancing changes no bit of the
// picture (the placement is the flattening's own function, so the floats
// are the same), not an independent reference of the shading itself.
#include "core/raster/raster_renderer.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "core/geometry/scene_geometry.h"
#include "core/raster/raster_geometry.h"
#include "tests/support/instanced_scene.h"

namespace illum {
namespace {

bool same_bits(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height && a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(glm::vec4)) == 0;
}

bool same_bits(const PassBuffers& a, const PassBuffers& b) {
  if (a.buffers.size() != b.buffers.size()) return false;
  for (std::size_t i = 0; i < a.buffers.size(); ++i)
    if (a.buffers[i].pass != b.buffers[i].pass || a.buffers[i].values.size() != b.buffers[i].values.size() ||
        std::memcmp(a.buffers[i].values.data(), b.buffers[i].values.data(),
                    a.buffers[i].values.size() * sizeof(float)) != 0)
      return false;
  return true;
}

Image render(const Scene& scene, const SceneGeometry& g) {
  RasterRenderer renderer;
  Progress progress;
  return renderer.render(scene, g, progress);
}

// The instanced scene for the raster method, with `tweak` applied, and its
// copies.
struct Pair {
  Scene instanced, copies;
};

template <class Tweak>
Pair pair(Tweak&& tweak) {
  Scene s = test_support::instanced_scene(Method::raster);
  tweak(s);
  return {s, test_support::flattened_copy(s)};
}

struct Variant {
  Model model;
  Shading shading;
  NormalRescale normals;
  int samples;
  float near;  // 6: the near plane cuts through the tori (the clipper's path)
};

std::string name(const Variant& v) {
  return std::string(v.model == Model::phong ? "phong" : "opengl") + "/" +
         (v.shading == Shading::flat ? "flat" : v.shading == Shading::gouraud ? "gouraud" : "phong") +
         (v.normals == NormalRescale::rescale ? "/rescale" : "") + "/samples " + std::to_string(v.samples) +
         "/near " + std::to_string(v.near);
}

TEST(RasterInstances, ImagesAreBitIdenticalToCopiedMeshesForEveryShadingAndModel) {
  std::vector<Variant> variants;
  for (Model model : {Model::phong, Model::opengl})
    for (Shading shading : {Shading::flat, Shading::gouraud, Shading::phong})
      variants.push_back({model, shading, NormalRescale::normalize, 1, 0.1f});
  // GL_RESCALE_NORMAL emulation (the normals' factor per instance), 4
  // samples a pixel, and a near plane that clips instances.
  variants.push_back({Model::opengl, Shading::gouraud, NormalRescale::rescale, 1, 0.1f});
  variants.push_back({Model::opengl, Shading::phong, NormalRescale::rescale, 4, 0.1f});
  variants.push_back({Model::phong, Shading::phong, NormalRescale::normalize, 4, 6.0f});
  variants.push_back({Model::phong, Shading::gouraud, NormalRescale::normalize, 1, 6.0f});
  for (const Variant& v : variants) {
    SCOPED_TRACE(name(v));
    const Pair p = pair([&](Scene& s) {
      s.render.model = v.model;
      s.render.shading = v.shading;
      s.render.opengl_normals = v.normals;
      s.render.samples = v.samples;
      s.camera.near = v.near;
    });
    const SceneGeometry g = build_scene_geometry(p.instanced, p.instanced.render.normal_weighting);
    const SceneGeometry copies = build_scene_geometry(p.copies, p.copies.render.normal_weighting);
    ASSERT_TRUE(g.has_instances());
    ASSERT_FALSE(copies.has_instances());
    const Image instanced = render(p.instanced, g);
    EXPECT_TRUE(same_bits(instanced, render(p.copies, copies)));
    // Drawn from the shared meshes: no flattened copy was made.
    EXPECT_FALSE(g.flat_cache->flat);
    // Not an empty picture: the red tori (instances) are in it.
    int red = 0;
    for (const glm::vec4& px : instanced.pixels) red += px.r > 0.3f && px.g < 0.2f && px.b < 0.2f ? 1 : 0;
    EXPECT_GT(red, 100);
  }
}

TEST(RasterInstances, DrawsTheFlattenedOrderWithoutTheCopy) {
  const Scene s = test_support::instanced_scene(Method::raster);
  const SceneGeometry g = build_scene_geometry(s, s.render.normal_weighting);
  const RasterGeometry drawn(g);
  const SceneGeometry& flat = g.flattened();
  ASSERT_EQ(drawn.vertex_count(), flat.positions.size());
  ASSERT_EQ(drawn.triangle_count(), flat.triangles.size());
  EXPECT_EQ(drawn.parts().size(), 1 + g.instances.size());  // the floor, then one part per instance
  for (std::uint32_t t = 0; t < drawn.triangle_count(); ++t) {
    const RasterGeometry::Triangle tri = drawn.triangle(t);
    ASSERT_EQ(tri.corners, flat.triangles[t]) << t;
    ASSERT_EQ(tri.world.material, flat.triangle_material[t]) << t;
    ASSERT_EQ(tri.world.face_normal, flat.face_normals[t]) << t;
  }
  for (std::uint32_t v = 0; v < drawn.vertex_count(); ++v) {
    const RasterGeometry::Part& part = drawn.part_of_vertex(v);
    ASSERT_EQ(RasterGeometry::position(part, v), flat.positions[v]) << v;
    ASSERT_EQ(RasterGeometry::normal(part, v), flat.normals[v]) << v;
  }
}

// Kept caches are keyed on the geometry's generation, which a moved
// instance renews: the kept renderer gives the fresh image of the moved
// scene, for the visibility buffer, Gouraud's vertex colours and Phong's
// kept light factors alike.
TEST(RasterInstances, KeptCachesFollowAnInstancesNewTransform) {
  for (Shading shading : {Shading::gouraud, Shading::phong}) {
    SCOPED_TRACE(shading == Shading::gouraud ? "gouraud" : "phong");
    Scene s = test_support::instanced_scene(Method::raster);
    s.render.shading = shading;
    SceneGeometry g = build_scene_geometry(s, s.render.normal_weighting);
    RasterRenderer kept;
    Progress progress;
    kept.render(s, g, progress);
    s.materials[1].kd = Rgb(0.2f, 0.7f, 0.1f);  // a material edit: a re-shade
    kept.invalidate(SceneChange::materials);
    kept.render(s, g, progress);
    EXPECT_TRUE(kept.last_render_reshaded_only());
    s.materials[1].kd = Rgb(0.9f, 0.1f, 0.1f);
    kept.invalidate(SceneChange::materials);
    kept.render(s, g, progress);
    if (shading == Shading::phong) {
      EXPECT_TRUE(kept.last_render_used_kept_factors());
    }

    // Move torus.2 (object 3) in place, as Session::set_object_transform
    // does; the renderer is not told: the generation says it.
    const std::uint64_t before = g.generation;
    s.objects[3].world_from_object = glm::translate(s.objects[3].world_from_object, {0.3f, -0.5f, 0.2f});
    update_object_transform(g, s, 3);
    ASSERT_NE(g.generation, before);
    const Image moved = kept.render(s, g, progress);
    EXPECT_FALSE(kept.last_render_reshaded_only());
    EXPECT_FALSE(kept.last_render_used_kept_factors());
    const Scene copies = test_support::flattened_copy(s);
    EXPECT_TRUE(same_bits(moved, render(copies, build_scene_geometry(copies, copies.render.normal_weighting))));
    EXPECT_TRUE(same_bits(moved, render(s, g)));
  }
}

TEST(RasterInstances, PassesOfInstancesAreThoseOfCopiedMeshes) {
  const Pair p = pair([](Scene& s) { s.render.shading = Shading::gouraud; });
  const SceneGeometry g = build_scene_geometry(p.instanced, p.instanced.render.normal_weighting);
  const SceneGeometry copies = build_scene_geometry(p.copies, p.copies.render.normal_weighting);
  const RenderRequest request{method_passes(Method::raster)};
  Progress progress;
  PassBuffers a, b;
  RasterRenderer one, two;
  const Image ia = one.render_passes(p.instanced, g, request, a, progress);
  const Image ib = two.render_passes(p.copies, copies, request, b, progress);
  EXPECT_TRUE(same_bits(ia, ib));
  EXPECT_TRUE(same_bits(a, b));
}

}  // namespace
}  // namespace illum
