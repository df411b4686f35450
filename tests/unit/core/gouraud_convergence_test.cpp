// Gouraud against Phong shading (the seed's "Shading Methods"): on a
// tessellated sphere under a spotlight with attenuation, with the OpenGL
// model, Gouraud shading "suffers from poor highlights": applying the model at
// the vertices only loses or smears the highlight on a coarse mesh, and the
// effect is "mitigated by using a larger number of smaller polygons". Both
// images of one tessellation have identical geometry (the same rasterized
// triangles), so their difference is the shading method's alone.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "core/render/session.h"
#include "core/scene/look_at.h"
#include "core/scene/primitives.h"

namespace illum {
namespace {

constexpr int image_size = 256;

Scene spot_sphere_scene(int segments, Shading shading, Rgb ks) {
  Scene s;
  s.render.method = Method::raster;
  s.render.model = Model::opengl;
  s.render.shading = shading;
  s.camera.width = s.camera.height = image_size;
  s.camera.fov_y = 30.0f;
  s.camera.near = 0.5f;
  s.camera.far = 20.0f;
  s.camera.world_from_camera = look_at_matrix({0.0f, -4.5f, 0.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f});
  s.ambient = Rgb(0.02f);
  Material m;
  m.name = "plastic";
  m.kd = {0.35f, 0.25f, 0.2f};
  m.ka = Rgb(0.2f);
  m.ks = ks;
  m.n = 60.0f;
  s.materials = {m};
  Light l;
  SpotLight spot;
  // Up and to the side of the camera, so the highlight sits between the
  // vertices of the coarse meshes (off the equator and the meridians).
  spot.position = {1.3f, -3.0f, 1.1f};
  spot.direction = glm::normalize(-spot.position);
  spot.cutoff = 30.0f;
  spot.exponent = 10.0f;
  l.kind = spot;
  l.diffuse = Rgb(1.0f);
  l.specular = Rgb(1.0f);
  l.attenuation = {0.6f, 0.08f, 0.02f};
  s.lights = {l};
  Object o;
  o.name = "sphere";
  o.materials = {0};
  o.mesh = make_uv_sphere(segments, segments / 2, 1.0f);
  s.objects = {o};
  return s;
}

Image render(const Scene& scene) {
  Progress progress;
  return Session(scene).render(RenderOverrides{}, progress);
}

float grey(const glm::vec4& c) { return (c.r + c.g + c.b) / 3.0f; }

struct HighlightStats {
  double rms = 0.0;           // Gouraud - Phong over the highlight region
  float peak_phong = 0.0f;    // brightest pixel of the region, Phong shading
  float peak_gouraud = 0.0f;  // same, Gouraud shading
  std::size_t phong_area = 0, gouraud_area = 0;  // pixels where the specular part exceeds half its peak
};

// The highlight region: where Phong shading of the finest mesh puts a
// specular term (the specular-on minus the specular-off render) above 0.02.
class GouraudConvergence : public ::testing::Test {
 protected:
  static constexpr Rgb ks{0.6f, 0.6f, 0.6f};

  static void SetUpTestSuite() {
    const Image with = render(spot_sphere_scene(256, Shading::phong, ks));
    const Image without = render(spot_sphere_scene(256, Shading::phong, Rgb(0.0f)));
    region_.assign(with.pixels.size(), false);
    for (std::size_t i = 0; i < with.pixels.size(); ++i)
      region_[i] = with.pixels[i].a == 1.0f && grey(with.pixels[i]) - grey(without.pixels[i]) > 0.02f;
  }

  static HighlightStats measure(int segments) {
    const Image gouraud = render(spot_sphere_scene(segments, Shading::gouraud, ks));
    const Image phong = render(spot_sphere_scene(segments, Shading::phong, ks));
    const Image gouraud_diffuse = render(spot_sphere_scene(segments, Shading::gouraud, Rgb(0.0f)));
    const Image phong_diffuse = render(spot_sphere_scene(segments, Shading::phong, Rgb(0.0f)));
    HighlightStats h;
    std::size_t n = 0;
    float peak_spec_phong = 0.0f, peak_spec_gouraud = 0.0f;
    for (std::size_t i = 0; i < region_.size(); ++i) {
      if (!region_[i]) continue;
      const float d = grey(gouraud.pixels[i]) - grey(phong.pixels[i]);
      h.rms += double(d) * d;
      ++n;
      h.peak_phong = std::max(h.peak_phong, grey(phong.pixels[i]));
      h.peak_gouraud = std::max(h.peak_gouraud, grey(gouraud.pixels[i]));
      peak_spec_phong = std::max(peak_spec_phong, grey(phong.pixels[i]) - grey(phong_diffuse.pixels[i]));
      peak_spec_gouraud = std::max(peak_spec_gouraud, grey(gouraud.pixels[i]) - grey(gouraud_diffuse.pixels[i]));
    }
    // Areas over the whole image: a smeared highlight spreads past the region.
    for (std::size_t i = 0; i < phong.pixels.size(); ++i) {
      if (grey(phong.pixels[i]) - grey(phong_diffuse.pixels[i]) > 0.5f * peak_spec_phong) ++h.phong_area;
      if (grey(gouraud.pixels[i]) - grey(gouraud_diffuse.pixels[i]) > 0.5f * peak_spec_gouraud) ++h.gouraud_area;
    }
    h.rms = std::sqrt(h.rms / double(std::max<std::size_t>(n, 1)));
    std::printf("segments %3d: RMS(Gouraud - Phong) over %zu highlight pixels = %.5f; peak Phong %.3f Gouraud %.3f; "
                "half-peak specular area Phong %zu Gouraud %zu px\n",
                segments, n, h.rms, double(h.peak_phong), double(h.peak_gouraud), h.phong_area, h.gouraud_area);
    return h;
  }

  static std::vector<bool> region_;
};

std::vector<bool> GouraudConvergence::region_;

TEST_F(GouraudConvergence, HighlightDifferenceShrinksMonotonicallyWithTessellation) {
  std::vector<double> rms;
  for (int segments : {8, 16, 32, 64, 128}) rms.push_back(measure(segments).rms);
  for (std::size_t i = 1; i < rms.size(); ++i) EXPECT_LT(rms[i], rms[i - 1]) << "step " << i;
  // Converging, not merely decreasing.
  EXPECT_LT(rms.back(), 0.1 * rms.front());
}

// The seed: "specular reflections only show up for a small range of
// viewpoints" and "interpolation smears out highlights, making them larger
// than they should be". On 8 segments the highlight falls between vertices:
// its peak is mostly lost and what is left is spread over a far larger area;
// on 128 segments Gouraud's highlight has Phong's peak and size.
TEST_F(GouraudConvergence, CoarseMeshLosesAndSmearsTheHighlight) {
  const HighlightStats coarse = measure(8);
  EXPECT_LT(coarse.peak_gouraud, 0.5f * coarse.peak_phong);
  EXPECT_GT(coarse.gouraud_area, 3 * coarse.phong_area);
  const HighlightStats fine = measure(128);
  EXPECT_NEAR(fine.peak_gouraud, fine.peak_phong, 0.02f);
  EXPECT_NEAR(double(fine.gouraud_area), double(fine.phong_area), 0.1 * double(fine.phong_area));
}

}  // namespace
}  // namespace illum
