// Texture lookups through the OpenImageIO module: sRGB decoding, raw data,
// orientation (v up), wrap modes, filtering with the footprint, the material
// a texture makes, errors naming the material and the file, the same bits
// on any thread, and the footprint's geometry (ray differentials and cones)
// against closed forms.
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/image/image.h"
#include "core/scene/look_at.h"
#include "core/texture/material_textures.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

class TextureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("illum_texture_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // Writes `image` as a 16-bit PNG storing `encoding`'s values.
  std::string write_png(const std::string& name, const Image& image, PngEncoding encoding) {
    const fs::path p = dir_ / name;
    ImageWriteOptions o;
    o.png_encoding = encoding;
    write_image(p, image, o);
    return p.string();
  }
  // A scene with one material whose kd texture is `file`.
  static Scene scene_with(const std::string& file, TextureRef::ColorSpace cs, TextureRef::Wrap wrap) {
    Scene s;
    Material m;
    m.name = "floor";
    m.kd = Rgb(1.0f);
    m.kd_texture = TextureRef{file, cs, wrap};
    s.materials.push_back(m);
    return s;
  }
  static TextureFootprint point(float u, float v) { return {{u, v}, {1e-6f, 0.0f}, {0.0f, 1e-6f}}; }
  fs::path dir_;
};

// An 8 x 8 checkerboard of 1-texel squares, 0 and 1.
Image checker(int n) {
  Image image(n, n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) image.at(x, y) = glm::vec4(glm::vec3(((x + y) % 2 == 0) ? 1.0f : 0.0f), 1.0f);
  return image;
}

TEST_F(TextureTest, SrgbImageIsDecodedToLinearAndRawIsNot) {
  Image grey(4, 4, glm::vec4(0.2f, 0.5f, 0.8f, 1.0f));
  // Stored sRGB-encoded: a colour texture gives back the linear values.
  const std::string srgb = write_png("srgb.png", grey, PngEncoding::srgb);
  const MaterialTextures a(scene_with(srgb, TextureRef::ColorSpace::srgb, TextureRef::Wrap::repeat));
  const Rgb c = a.kd_factor(0, point(0.5f, 0.5f));
  EXPECT_NEAR(c.r, 0.2f, 2e-4f);
  EXPECT_NEAR(c.g, 0.5f, 2e-4f);
  EXPECT_NEAR(c.b, 0.8f, 2e-4f);
  // The same file as raw data: the stored (encoded) numbers.
  const MaterialTextures b(scene_with(srgb, TextureRef::ColorSpace::raw, TextureRef::Wrap::repeat));
  EXPECT_NEAR(b.kd_factor(0, point(0.5f, 0.5f)).r, srgb_from_linear(0.2f), 2e-4f);
}

TEST_F(TextureTest, VZeroIsTheImagesBottomRow) {
  Image image(2, 2);
  image.at(0, 0) = image.at(1, 0) = glm::vec4(1, 0, 0, 1);  // top row red
  image.at(0, 1) = image.at(1, 1) = glm::vec4(0, 0, 1, 1);  // bottom row blue
  const MaterialTextures t(scene_with(write_png("rows.png", image, PngEncoding::linear), TextureRef::ColorSpace::raw,
                                      TextureRef::Wrap::clamp));
  EXPECT_NEAR(t.kd_factor(0, point(0.5f, 0.1f)).b, 1.0f, 1e-4f);
  EXPECT_NEAR(t.kd_factor(0, point(0.5f, 0.9f)).r, 1.0f, 1e-4f);
}

TEST_F(TextureTest, WrapModesRepeatClampAndMirror) {
  Image ramp(4, 1);
  for (int x = 0; x < 4; ++x) ramp.at(x, 0) = glm::vec4(glm::vec3(0.125f + 0.25f * x), 1.0f);
  const std::string file = write_png("ramp.png", ramp, PngEncoding::linear);
  auto at = [&](TextureRef::Wrap w, float u) {
    return MaterialTextures(scene_with(file, TextureRef::ColorSpace::raw, w)).kd_factor(0, point(u, 0.5f)).r;
  };
  // u = 1.125 is texel 0's centre one period on; clamped it is the last texel.
  EXPECT_NEAR(at(TextureRef::Wrap::repeat, 1.125f), 0.125f, 1e-4f);
  EXPECT_NEAR(at(TextureRef::Wrap::clamp, 1.125f), 0.875f, 1e-4f);
  EXPECT_NEAR(at(TextureRef::Wrap::mirror, 1.125f), 0.875f, 1e-4f);
}

TEST_F(TextureTest, FootprintAveragesAMinifiedChecker) {
  const std::string file = write_png("checker.png", checker(64), PngEncoding::linear);
  const MaterialTextures t(scene_with(file, TextureRef::ColorSpace::raw, TextureRef::Wrap::repeat));
  // A texel centre, point sampled: its own value.
  const float texel = 1.0f / 64.0f;
  EXPECT_NEAR(t.kd_factor(0, point(0.5f * texel, 1.0f - 0.5f * texel)).r, 1.0f, 1e-4f);
  // A footprint of 16 x 16 texels: the mean, 0.5.
  const TextureFootprint wide{{0.3f, 0.6f}, {16.0f * texel, 0.0f}, {0.0f, 16.0f * texel}};
  EXPECT_NEAR(t.kd_factor(0, wide).r, 0.5f, 1e-3f);
  // Anisotropic: 16 texels long, one texel wide, still averaged.
  const TextureFootprint thin{{0.3f, 0.6f}, {16.0f * texel, 0.0f}, {0.0f, texel}};
  EXPECT_NEAR(t.kd_factor(0, thin).r, 0.5f, 0.05f);
}

TEST_F(TextureTest, UvTransformLooksTheImageUpWhereItsMatrixSays) {
  // Four quadrants of distinct colours (bottom-left red, bottom-right
  // green, top-left blue, top-right white), clamped at the edges.
  Image image(2, 2);
  image.at(0, 1) = glm::vec4(1, 0, 0, 1);
  image.at(1, 1) = glm::vec4(0, 1, 0, 1);
  image.at(0, 0) = glm::vec4(0, 0, 1, 1);
  image.at(1, 0) = glm::vec4(1, 1, 1, 1);
  const std::string file = write_png("quadrants.png", image, PngEncoding::linear);
  Scene s = scene_with(file, TextureRef::ColorSpace::raw, TextureRef::Wrap::clamp);
  const MaterialTextures plain(s);
  // (u, v) -> (v, 1 - u): a quarter turn. Closed form: the surface's
  // bottom-left (0.1, 0.1) reads the image at (0.1, 0.9), its top-left blue.
  s.materials[0].kd_texture->uv_rows[0] = glm::vec3(0.0f, 1.0f, 0.0f);
  s.materials[0].kd_texture->uv_rows[1] = glm::vec3(-1.0f, 0.0f, 1.0f);
  const MaterialTextures turned(s);
  EXPECT_NEAR(glm::distance(turned.kd_factor(0, point(0.1f, 0.1f)), Rgb(0, 0, 1)), 0.0f, 1e-4f);
  EXPECT_NEAR(glm::distance(turned.kd_factor(0, point(0.9f, 0.1f)), Rgb(1, 0, 0)), 0.0f, 1e-4f);
  EXPECT_NEAR(glm::distance(turned.kd_factor(0, point(0.9f, 0.9f)), Rgb(0, 1, 0)), 0.0f, 1e-4f);
  // The footprint turns with the point: a transformed lookup is the plain
  // lookup of the transformed footprint, bit for bit.
  const TextureFootprint f{{0.3f, 0.2f}, {0.05f, 0.01f}, {-0.02f, 0.04f}};
  const TextureFootprint g{{0.2f, 0.7f}, {0.01f, -0.05f}, {0.04f, 0.02f}};
  EXPECT_EQ(turned.kd_factor(0, f), plain.kd_factor(0, g));
  // A scale of 4 in u shrinks the image along u: the footprint widens 4x.
  s.materials[0].kd_texture->uv_rows[0] = glm::vec3(4.0f, 0.0f, -1.0f);
  s.materials[0].kd_texture->uv_rows[1] = glm::vec3(0.0f, 1.0f, 0.0f);
  const MaterialTextures scaled(s);
  const TextureFootprint wide{{0.3f * 4.0f - 1.0f, 0.2f}, {0.2f, 0.01f}, {-0.08f, 0.04f}};
  EXPECT_EQ(scaled.kd_factor(0, f), plain.kd_factor(0, wide));
}

TEST_F(TextureTest, MaterialTakesTheTextureTimesItsValues) {
  const std::string file = write_png("c.png", Image(2, 2, glm::vec4(0.5f, 0.25f, 1.0f, 1.0f)), PngEncoding::linear);
  Scene s = scene_with(file, TextureRef::ColorSpace::raw, TextureRef::Wrap::repeat);
  s.materials[0].kd = Rgb(0.8f);
  s.materials[0].ks = Rgb(1.0f);
  s.materials[0].n = 40.0f;
  s.materials[0].emission = Rgb(2.0f);
  s.materials[0].n_texture = s.materials[0].ks_texture = s.materials[0].kd_texture;
  Material plain;
  plain.name = "plain";
  s.materials.push_back(plain);
  TexturedMaterial scratch;
  {
    const MaterialTextures t(s);  // Phong's model: emission is not modulated by kd's texture
    const Material& m = t.at(s.materials, 0, point(0.5f, 0.5f), scratch);
    EXPECT_NEAR(m.kd.g, 0.2f, 1e-4f);
    EXPECT_NEAR(m.ambient_reflectivity().b, 0.8f, 1e-4f);
    EXPECT_NEAR(m.ks.r, 0.5f, 1e-4f);
    EXPECT_NEAR(m.n, 20.0f, 1e-3f);
    EXPECT_EQ(m.emission, Rgb(2.0f));
    EXPECT_EQ(&t.at(s.materials, 1, point(0.5f, 0.5f), scratch), &s.materials[1]);
  }
  s.render.model = Model::opengl;  // GL_MODULATE: the primary colour, emission included
  const MaterialTextures t(s);
  EXPECT_NEAR(t.at(s.materials, 0, point(0.5f, 0.5f), scratch).emission.g, 0.5f, 1e-4f);
}

TEST_F(TextureTest, CorruptImageIsAnErrorNamingTheMaterialAndTheFile) {
  const fs::path bad = dir_ / "broken.png";
  std::ofstream(bad) << "not a PNG at all";
  try {
    MaterialTextures t(scene_with(bad.string(), TextureRef::ColorSpace::srgb, TextureRef::Wrap::repeat));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::io_error);
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("materials[0].kd_texture: material \"floor\": the texture \"" + bad.string() +
                             "\" cannot be used: ", 0),
              0u)
        << what;
  }
}

// Renders must be the same bits on any number of threads: a lookup's value
// may not depend on which thread makes it, nor on what that thread's tile
// cache holds from earlier lookups (OpenImageIO's per-thread micro-cache,
// the tiles resident). 4096 lookups over a 1024 x 1024 texture (16 tiles at
// full resolution) with footprints from point-like to a 1 x 200 texel
// sliver, at angles, made in order on one thread and then scattered over
// three threads in a shuffled order.
TEST_F(TextureTest, LookupsAreTheSameBitsOnAnyThreadInAnyOrder) {
  Image image(1024, 1024);
  for (int y = 0; y < 1024; ++y)
    for (int x = 0; x < 1024; ++x) {
      const float red = ((x / 37 + y / 23) % 2 == 0) ? 0.9f : 0.1f;
      image.at(x, y) = glm::vec4(red, 0.3f + 0.5f * static_cast<float>(x) / 1024.0f, 0.2f, 1.0f);
    }
  const std::string file = write_png("cells.png", image, PngEncoding::srgb);
  const MaterialTextures t(scene_with(file, TextureRef::ColorSpace::srgb, TextureRef::Wrap::repeat));
  constexpr std::size_t kLookups = 4096;
  const auto footprint = [](std::size_t i) {
    const float k = static_cast<float>(i) / static_cast<float>(kLookups);
    const float angle = 6.2831853f * k * 5.0f, length = (0.001f + 200.0f * k * k) / 1024.0f;
    const glm::vec2 major(std::cos(angle) * length, std::sin(angle) * length);
    const glm::vec2 minor(-std::sin(angle) / 1024.0f, std::cos(angle) / 1024.0f);
    return TextureFootprint{{3.7f * k - 1.2f, 0.37f + 11.3f * k}, major, minor};
  };
  std::vector<Rgb> serial(kLookups), threaded(kLookups);
  for (std::size_t i = 0; i < kLookups; ++i) serial[i] = t.kd_factor(0, footprint(i));
  Progress progress;
  parallel_for(kLookups, 3, progress, [&](std::size_t n) {
    const std::size_t i = (n * 2731) % kLookups;  // 2731 is prime: a permutation
    threaded[i] = t.kd_factor(0, footprint(i));
  });
  for (std::size_t i = 0; i < kLookups; ++i)
    ASSERT_EQ(std::memcmp(&serial[i], &threaded[i], sizeof(Rgb)), 0) << "lookup " << i;
}

TEST(TextureFootprint, UvMapFollowsTheTriangle) {
  // uv = (x, y) / 2 on the z = 0 plane.
  const TriangleUvMap map({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0}, {1, 0}, {0, 1});
  EXPECT_EQ(map.uv_at(0.25f, 0.5f), glm::vec2(0.25f, 0.5f));
  const glm::vec2 d = map.uv_delta({1.0f, -0.5f, 7.0f});  // the part off the plane does not count
  EXPECT_NEAR(d.x, 0.5f, 1e-6f);
  EXPECT_NEAR(d.y, -0.25f, 1e-6f);
}

TEST(TextureFootprint, DifferentialsOfAFloorSeenFromAboveAreOnePixel) {
  // Looking straight down from z = 10 with a 90 degree field of view on a
  // 100 pixel image: the floor at distance 10 is 20 units wide, a pixel is
  // 0.2 units; uv = (x, y) / 2, so a pixel is 0.1 in u.
  Camera cam;
  cam.world_from_camera = look_at_matrix({0, 0, 10}, {0, 0, 0}, {0, 1, 0});
  cam.fov_y = 90.0f;
  cam.width = cam.height = 100;
  const CameraModel camera(cam, 100, 100);
  const TriangleUvMap map({-50, -50, 0}, {50, -50, 0}, {-50, 50, 0}, {-25, -25}, {25, -25}, {-25, 25});
  const Ray r = camera.primary_ray(50.5f, 50.5f);
  const float t = -r.origin.z / r.direction.z;
  const glm::vec3 p = r.origin + t * r.direction;
  const float b1 = (p.x + 50.0f) / 100.0f, b2 = (p.y + 50.0f) / 100.0f;
  const TextureFootprint f = differential_footprint(map, b1, b2, r, camera.primary_ray(51.5f, 50.5f),
                                                    camera.primary_ray(50.5f, 51.5f), RayCone::primary(camera));
  EXPECT_NEAR(glm::length(f.duv_dx), 0.1f, 1e-4f);
  EXPECT_NEAR(glm::length(f.duv_dy), 0.1f, 1e-4f);
  // The cone from the same camera gives the same width head-on.
  const TextureFootprint c = cone_footprint(map, b1, b2, r.direction, RayCone::primary(camera).width_at(t));
  EXPECT_NEAR(glm::length(c.duv_dx), 0.1f, 1e-3f);
  EXPECT_NEAR(glm::length(c.duv_dy), 0.1f, 1e-3f);
}

TEST(TextureFootprint, CameraRayFootprintEqualsThePixelNeighboursDifferentials) {
  Camera cam;
  cam.world_from_camera = look_at_matrix({0.3f, -10, 1.5f}, {0, 0, 1}, {0, 0, 1});
  cam.width = 320;
  cam.height = 180;
  for (const auto projection : {Camera::Projection::perspective, Camera::Projection::orthographic}) {
    cam.projection = projection;
    const CameraModel camera(cam, 320, 180);
    const TriangleUvMap map({-50, -50, 0}, {50, -50, 0}, {-50, 50, 0}, {0, 0}, {25, 0}, {0, 25});
    const float px = 101.25f, py = 150.75f, step = 0.5f;  // 2 x 2 samples per pixel
    const Ray r = camera.primary_ray(px, py);
    const float t = -r.origin.z / r.direction.z;
    const glm::vec3 p = r.origin + t * r.direction;
    const float b1 = (p.x + 50.0f) / 100.0f, b2 = (p.y + 50.0f) / 100.0f;
    const TextureFootprint want =
        differential_footprint(map, b1, b2, r, camera.primary_ray(px + step, py), camera.primary_ray(px, py + step),
                               RayCone::primary(camera, 2));
    const TextureFootprint got = camera_ray_footprint(camera, 2, map, b1, b2, r);
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(got.duv_dx[k], want.duv_dx[k], 1e-3f * glm::length(want.duv_dx));
      EXPECT_NEAR(got.duv_dy[k], want.duv_dy[k], 1e-3f * glm::length(want.duv_dy));
    }
  }
}

TEST(TextureFootprint, ConeIsStretchedByTheAngleOfIncidence) {
  const TriangleUvMap map({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0}, {1, 0}, {0, 1});
  // 60 degrees from the normal: stretched by 1 / cos 60 = 2 along the ray.
  const glm::vec3 dir = glm::normalize(glm::vec3(0.0f, std::sin(glm::radians(60.0f)), -0.5f));
  const TextureFootprint f = cone_footprint(map, 0.2f, 0.2f, dir, 0.01f);
  const float a = glm::length(f.duv_dx), b = glm::length(f.duv_dy);
  EXPECT_NEAR(std::min(a, b), 0.01f, 1e-5f);
  EXPECT_NEAR(std::max(a, b), 0.02f, 1e-4f);
  EXPECT_EQ((RayCone{0.5f, 0.1f}.bounced(10.0f).width), 1.5f);
  EXPECT_EQ((RayCone{0.5f, 0.1f}.bounced(10.0f).spread), 0.2f);
}

}  // namespace
}  // namespace illum
