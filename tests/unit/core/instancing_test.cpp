// Instances render exactly as the same scene with copied meshes (issue 15).
// The reference is the scene written without instances, rendered by the same
// code: what is held here is that instancing changes nothing in the picture.
//  - radiosity meshes the geometry's flattened() copy, and the rasterizer
//    places each instance's shared mesh with the flattening's own function
//    (core/raster/raster_geometry.h): both see the copies' geometry bit for
//    bit, so their images are bit-identical;
//  - the ray tracer intersects instances through Embree instances: Embree
//    carries the ray into object space (inverse transform), so t, u and v of
//    an instance hit are computed from other floats than the world-space
//    triangle's and may differ in their last bits; everything shaded from
//    them (positions, normals, materials) is computed exactly as for the
//    copies. The image may therefore differ by rounding only: a few 1e-6 in
//    value, and a whole pixel sample only where a ray grazes an edge or
//    silhouette within those bits. Measured on this scene: see the test.
#include <algorithm>
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "core/render/session.h"
#include "core/scene/scene_io.h"
#include "tests/support/instanced_scene.h"

namespace illum {
namespace {

Image render(const Scene& scene) {
  Progress progress;
  return render_scene(scene, {}, progress);
}

struct Difference {
  float max = 0.0f;
  int over_1e4 = 0;    // pixels with any channel more than 1e-4 apart
  int over_1_255 = 0;  // ... more than 1/255 apart
};

Difference compare(const Image& a, const Image& b) {
  Difference d;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const glm::vec4 e = glm::abs(a.pixels[i] - b.pixels[i]);
    const float m = std::max({e.r, e.g, e.b, e.a});
    d.max = std::max(d.max, m);
    d.over_1e4 += m > 1e-4f ? 1 : 0;
    d.over_1_255 += m > 1.0f / 255.0f ? 1 : 0;
  }
  return d;
}

bool bit_identical(const Image& a, const Image& b) {
  return a.width == b.width && a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(glm::vec4)) == 0;
}

TEST(Instancing, RasterAndRadiosityImagesAreBitIdenticalToCopiedMeshes) {
  for (Method method : {Method::raster, Method::radiosity}) {
    SCOPED_TRACE(method_name(method));
    const Scene s = test_support::instanced_scene(method);
    EXPECT_TRUE(bit_identical(render(s), render(test_support::flattened_copy(s))));
  }
}

TEST(Instancing, RayTracedImageEqualsCopiedMeshesToRounding) {
  Scene s = test_support::instanced_scene(Method::raytrace);
  s.render.samples = 2;
  const Image instanced = render(s);
  const Image copies = render(test_support::flattened_copy(s));
  // Not an empty picture: the instances are there.
  int lit = 0;
  for (const glm::vec4& p : copies.pixels) lit += p.r > 0.3f && p.b < 0.2f ? 1 : 0;  // the red tori
  EXPECT_GT(lit, 200);
  const Difference d = compare(instanced, copies);
  RecordProperty("max_difference", std::to_string(d.max));
  RecordProperty("pixels_over_1e-4", d.over_1e4);
  // Measured here (AVX2): max 9.7e-5, no pixel over 1e-4. Allowed: at most
  // 0.1 % of the pixels over 1/255 and 0.5 % over 1e-4 (a ray grazing an
  // edge within the rounding, on another CPU's Embree code path); an
  // instance shaded wrongly (normal, material, transform) changes thousands.
  const int pixels = s.camera.width * s.camera.height;
  EXPECT_LE(d.over_1_255, pixels / 1000) << "max " << d.max << ", over 1e-4: " << d.over_1e4;
  EXPECT_LE(d.over_1e4, pixels / 200) << "max " << d.max;
}

TEST(Instancing, ARayTracedSceneWithoutTransformsIsBitIdentical) {
  // With an identity transform Embree's object space is world space: no
  // rounding differs, and neither does any pixel. (One instance per mesh:
  // coincident copies would leave the nearest of equal hits to Embree.)
  Scene s = test_support::instanced_scene(Method::raytrace);
  s.objects = {s.objects[0], s.objects[1], s.objects[7]};
  for (Object& o : s.objects)
    if (o.instance_of) o.world_from_object = glm::mat4(1.0f);
  EXPECT_TRUE(bit_identical(render(s), render(test_support::flattened_copy(s))));
}

}  // namespace
}  // namespace illum
