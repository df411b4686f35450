// The visibility stage: coverage (fill rule, watertightness, pixel centres),
// clipping, perspective-correct barycentrics, the orthographic camera and
// depth ties. Expected values come from the camera's formulas (rays through
// sample centres intersected with the triangles' planes), not from the code
// under test.
#include "core/raster/rasterizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "core/geometry/camera_model.h"
#include "core/geometry/sample_grid.h"
#include "core/util/error.h"

namespace illum {
namespace {

SceneGeometry make_geometry(const std::vector<glm::vec3>& positions, const std::vector<glm::uvec3>& triangles) {
  SceneGeometry g;
  g.positions = positions;
  g.triangles = triangles;
  g.normals.assign(positions.size(), glm::vec3(0.0f, 0.0f, 1.0f));
  for (const glm::uvec3& t : triangles) {
    const std::size_t n_pos = positions.size();
    if (t.x >= n_pos || t.y >= n_pos || t.z >= n_pos) {  // a deliberately broken triangle
      g.face_normals.push_back({0.0f, 0.0f, 1.0f});
      continue;
    }
    const glm::vec3 n = glm::normalize(glm::cross(positions[t.y] - positions[t.x], positions[t.z] - positions[t.x]));
    g.face_normals.push_back(n);
    g.normals[t.x] = g.normals[t.y] = g.normals[t.z] = n;
  }
  g.triangle_material.assign(triangles.size(), 0u);
  g.triangle_object.assign(triangles.size(), 0u);
  for (std::uint32_t i = 0; i < triangles.size(); ++i) g.triangle_source.push_back(i);
  return g;
}

// A perspective camera at the origin looking down -Z with +Y up.
Camera perspective_camera(int width, int height, float fov_y = 40.0f) {
  Camera c;
  c.width = width;
  c.height = height;
  c.fov_y = fov_y;
  c.near = 0.1f;
  c.far = 100.0f;
  return c;
}

// An orthographic camera at the origin looking down -Z whose view is exactly
// width x height world units: image x = world x + width/2, y = height/2 - world y.
Camera pixel_ortho_camera(int width, int height) {
  Camera c;
  c.projection = Camera::Projection::orthographic;
  c.width = width;
  c.height = height;
  c.ortho_height = static_cast<float>(height);
  c.near = 0.1f;
  c.far = 100.0f;
  return c;
}

glm::vec3 ortho_world(const Camera& c, float sx, float sy, float z) {
  return {sx - 0.5f * static_cast<float>(c.width), 0.5f * static_cast<float>(c.height) - sy, z};
}

// Deterministic pseudo-random numbers in [0, 1).
struct Lcg {
  std::uint64_t state = 12345;
  float next() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<float>((state >> 40) & 0xffffff) / 16777216.0f;
  }
};

struct Rendered {
  VisibilityBuffer vis;
  std::vector<std::uint32_t> counts;
};

Rendered rasterize(const Camera& camera, int samples, const SceneGeometry& g, int threads = 2) {
  Rendered r;
  Rasterizer rasterizer;
  Progress progress;
  rasterizer.rasterize_counting(camera, samples, g, threads, progress, r.vis, r.counts);
  return r;
}

// Calls f(sx, sy, px, py) for every sample: its sample-space index and its
// position in pixels (SampleGrid).
template <class F>
void for_each_sample(const Camera& camera, int samples, F f) {
  const SampleGrid grid(samples);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x)
      for (int j = 0; j < grid.ny; ++j)
        for (int i = 0; i < grid.nx; ++i)
          f(x * grid.nx + i, y * grid.ny + j, static_cast<float>(x) + grid.offset_x(i),
            static_cast<float>(y) + grid.offset_y(j));
}

// A quad [-1,1] x [-0.75,0.75] at z = -4 split into a jittered grid of
// nx x ny cells, each cell cut along a random diagonal.
SceneGeometry jittered_quad(int nx, int ny) {
  Lcg rng;
  std::vector<glm::vec3> p;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      float u = static_cast<float>(i) / nx, v = static_cast<float>(j) / ny;
      if (i > 0 && i < nx) u += (rng.next() - 0.5f) * 0.6f / nx;
      if (j > 0 && j < ny) v += (rng.next() - 0.5f) * 0.6f / ny;
      p.push_back({-1.0f + 2.0f * u, -0.75f + 1.5f * v, -4.0f});
    }
  std::vector<glm::uvec3> t;
  auto id = [&](int i, int j) { return static_cast<unsigned>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const unsigned a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (rng.next() < 0.5f) {
        t.push_back({a, b, c});
        t.push_back({a, c, d});
      } else {
        t.push_back({a, b, d});
        t.push_back({b, c, d});
      }
    }
  return make_geometry(p, t);
}

// Every sample whose ray hits the quad's interior (by more than `margin`) is
// covered exactly once, every sample clearly outside not at all, none twice.
void expect_quad_covered_once(const Camera& camera, int samples, const SceneGeometry& g) {
  const Rendered r = rasterize(camera, samples, g);
  const CameraModel model(camera, camera.width, camera.height);
  const float margin = 2e-3f;
  int inside = 0;
  for_each_sample(camera, samples, [&](int sx, int sy, float px, float py) {
    const Ray ray = model.primary_ray(px, py);
    const float t = (-4.0f - ray.origin.z) / ray.direction.z;
    const glm::vec3 hit = ray.origin + t * ray.direction;
    const float dx = 1.0f - std::abs(hit.x), dy = 0.75f - std::abs(hit.y);
    const std::uint32_t count = r.counts[r.vis.index(sx, sy)];
    ASSERT_LE(count, 1u) << "sample " << sx << "," << sy << " drawn twice";
    if (dx > margin && dy > margin) {
      ++inside;
      EXPECT_EQ(count, 1u) << "crack at sample " << sx << "," << sy;
    } else if (dx < -margin || dy < -margin) {
      EXPECT_EQ(count, 0u) << "sample " << sx << "," << sy << " outside the quad";
    }
  });
  EXPECT_GT(inside, 100);
}

TEST(Rasterizer, JitteredGridIsWatertight) {
  expect_quad_covered_once(perspective_camera(64, 48), 1, jittered_quad(16, 12));
  expect_quad_covered_once(perspective_camera(64, 48), 4, jittered_quad(16, 12));
  expect_quad_covered_once(perspective_camera(37, 29), 2, jittered_quad(40, 30));
}

TEST(Rasterizer, ThinFanIsWatertight) {
  // 50 points along each side of the quad, all joined to one interior point:
  // long thin triangles meeting at a vertex.
  std::vector<glm::vec3> p{{0.13f, -0.21f, -4.0f}};
  const glm::vec2 corners[5] = {{-1, -0.75f}, {1, -0.75f}, {1, 0.75f}, {-1, 0.75f}, {-1, -0.75f}};
  for (int side = 0; side < 4; ++side)
    for (int k = 0; k < 50; ++k) {
      const glm::vec2 q = glm::mix(corners[side], corners[side + 1], static_cast<float>(k) / 50.0f);
      p.push_back({q.x, q.y, -4.0f});
    }
  std::vector<glm::uvec3> t;
  const unsigned n = static_cast<unsigned>(p.size()) - 1;
  for (unsigned k = 0; k < n; ++k) t.push_back({0u, 1u + k, 1u + (k + 1) % n});
  expect_quad_covered_once(perspective_camera(64, 48), 1, make_geometry(p, t));
  expect_quad_covered_once(perspective_camera(64, 48), 9, make_geometry(p, t));
}

TEST(Rasterizer, TopLeftFillRuleDrawsSharedDiagonalOnce) {
  // A square from image (4.5, 4.5) to (12.5, 12.5): every edge, including the
  // shared diagonal, runs exactly through pixel centres.
  const Camera camera = pixel_ortho_camera(16, 16);
  const glm::vec3 tl = ortho_world(camera, 4.5f, 4.5f, -1.0f), tr = ortho_world(camera, 12.5f, 4.5f, -1.0f);
  const glm::vec3 br = ortho_world(camera, 12.5f, 12.5f, -1.0f), bl = ortho_world(camera, 4.5f, 12.5f, -1.0f);
  // Triangle 0 is above/right of the diagonal, triangle 1 below/left.
  const SceneGeometry g = make_geometry({tl, tr, br, bl}, {{0, 2, 1}, {0, 3, 2}});
  const Rendered r = rasterize(camera, 1, g);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      // Top and left edges are inside, bottom and right ones outside; the
      // diagonal is the left edge of triangle 0 (its interior lies to the
      // diagonal's right) and the right edge of triangle 1.
      const bool covered = x >= 4 && x <= 11 && y >= 4 && y <= 11;
      const std::size_t i = r.vis.index(x, y);
      EXPECT_EQ(r.counts[i], covered ? 1u : 0u) << x << "," << y;
      if (covered) {
        EXPECT_EQ(r.vis.at(x, y).triangle, x >= y ? 0u : 1u) << x << "," << y;
      }
    }
}

TEST(Rasterizer, PixelsAreSampledAtTheirCentres) {
  const Camera camera = pixel_ortho_camera(12, 4);
  // A band from image x = x0 to x0 + 3 over the whole height, as two triangles.
  auto band = [&](float x0) {
    const glm::vec3 a = ortho_world(camera, x0, -1.0f, -1.0f), b = ortho_world(camera, x0 + 3.0f, -1.0f, -1.0f);
    const glm::vec3 c = ortho_world(camera, x0 + 3.0f, 5.0f, -1.0f), d = ortho_world(camera, x0, 5.0f, -1.0f);
    return make_geometry({a, b, c, d}, {{0, 2, 1}, {0, 3, 2}});
  };
  auto columns = [&](float x0) {
    const Rendered r = rasterize(camera, 1, band(x0));
    std::vector<int> cols;
    for (int x = 0; x < 12; ++x) {
      const bool hit = r.vis.at(x, 1).triangle != no_triangle;
      for (int y = 0; y < 4; ++y) EXPECT_EQ(r.vis.at(x, y).triangle != no_triangle, hit);
      if (hit) cols.push_back(x);
    }
    return cols;
  };
  // Edges through the centres 2.5 and 5.5: the left one is in, the right one out.
  EXPECT_EQ(columns(2.5f), (std::vector<int>{2, 3, 4}));
  // A hundredth of a pixel either way moves the coverage by a whole column.
  EXPECT_EQ(columns(2.51f), (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(columns(2.49f), (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(columns(2.0f), (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(columns(2.6f), (std::vector<int>{3, 4, 5}));
}

// Barycentrics of p in triangle (a, b, c) (p on its plane).
glm::vec3 barycentrics(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& p) {
  const glm::vec3 n = glm::cross(b - a, c - a);
  const float area = glm::dot(n, n);
  return {glm::dot(glm::cross(c - b, p - b), n) / area, glm::dot(glm::cross(a - c, p - c), n) / area,
          glm::dot(glm::cross(b - a, p - a), n) / area};
}

// Compares the visibility buffer of one triangle with the ray cast through
// every pixel centre: coverage (away from the edges and from the near
// plane) and the stored barycentrics against the hit point's.
void expect_matches_ray_cast(const Camera& camera, const glm::vec3 (&v)[3], float tolerance) {
  const SceneGeometry g = make_geometry({v[0], v[1], v[2]}, {{0, 1, 2}});
  const Rendered r = rasterize(camera, 1, g);
  const CameraModel model(camera, camera.width, camera.height);
  const glm::vec3 n = glm::normalize(glm::cross(v[1] - v[0], v[2] - v[0]));
  int covered = 0;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const Ray ray = model.primary_ray(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
      const float denom = glm::dot(n, ray.direction);
      const float t = glm::dot(n, v[0] - ray.origin) / denom;
      const glm::vec3 hit = ray.origin + t * ray.direction;
      const glm::vec3 b = barycentrics(v[0], v[1], v[2], hit);
      // Distance in front of the eye along the view axis (the camera sits at
      // the origin looking down -Z).
      const float view_depth = -hit.z;
      const float edge = std::min({b.x, b.y, b.z});
      const bool expected = t > 0.0f && edge > 0.0f && view_depth > camera.near && view_depth < camera.far;
      const bool clear =
          std::abs(edge) > 1e-3f && std::abs(view_depth - camera.near) > 1e-3f && std::abs(denom) > 1e-3f;
      const VisibilitySample& s = r.vis.at(x, y);
      ASSERT_LE(r.counts[r.vis.index(x, y)], 1u);
      if (clear) {
        EXPECT_EQ(s.triangle != no_triangle, expected) << "pixel " << x << "," << y;
      }
      if (s.triangle != no_triangle) {
        ++covered;
        EXPECT_TRUE(std::isfinite(s.b1) && std::isfinite(s.b2) && std::isfinite(s.depth));
        EXPECT_GE(s.depth, -1.0f);
        EXPECT_LE(s.depth, 1.0f);
        EXPECT_NEAR(s.b1, b.y, tolerance) << "pixel " << x << "," << y;
        EXPECT_NEAR(s.b2, b.z, tolerance) << "pixel " << x << "," << y;
      }
    }
  EXPECT_GT(covered, 50);
}

TEST(Rasterizer, TriangleCrossingTheEyePlaneIsClipped) {
  // A floor triangle with two corners behind the camera (w < 0).
  const Camera camera = perspective_camera(80, 60);
  const glm::vec3 floor[3] = {{-20.0f, -1.0f, 5.0f}, {20.0f, -1.0f, 5.0f}, {0.0f, -1.0f, -40.0f}};
  expect_matches_ray_cast(camera, floor, 2e-3f);
  // The same with the corner order reversed (the other winding on screen).
  const glm::vec3 reversed[3] = {floor[0], floor[2], floor[1]};
  expect_matches_ray_cast(camera, reversed, 2e-3f);
}

TEST(Rasterizer, NearPlaneCutsAVisibleTriangle) {
  // A wall leaning towards the camera, its lower part nearer than `near`:
  // pixels whose hit is in front of the near plane stay empty.
  Camera camera = perspective_camera(64, 64, 60.0f);
  camera.near = 1.5f;
  const glm::vec3 wall[3] = {{-3.0f, -1.5f, -0.5f}, {3.0f, -1.5f, -0.5f}, {0.0f, 1.5f, -3.0f}};
  expect_matches_ray_cast(camera, wall, 2e-3f);
  // Past the far plane too.
  camera.near = 0.1f;
  camera.far = 2.0f;
  expect_matches_ray_cast(camera, wall, 2e-3f);
}

TEST(Rasterizer, InterpolationIsPerspectiveCorrect) {
  // A triangle receding from z = -2 to z = -12: screen-space (affine)
  // weights would be off by up to ~0.3 here.
  const Camera camera = perspective_camera(64, 64, 60.0f);
  const glm::vec3 v[3] = {{-1.0f, -1.0f, -2.0f}, {1.2f, -0.8f, -2.5f}, {0.3f, 3.0f, -12.0f}};
  expect_matches_ray_cast(camera, v, 1e-3f);
}

TEST(Rasterizer, HugeTriangleIsClippedToTheGuardBand) {
  // Corners far outside the view (beyond the fixed-point range without a
  // guard band) still give exact coverage and weights.
  const Camera camera = perspective_camera(48, 32);
  const glm::vec3 v[3] = {{-1e5f, -1e5f, -5.0f}, {1e5f, -1e5f, -5.0f}, {0.0f, 0.7f, -5.0f}};
  expect_matches_ray_cast(camera, v, 1e-3f);
}

TEST(Rasterizer, OrthographicProjectionIsParallel) {
  // In an orthographic view depth does not move coverage and weights are the
  // 2D barycentrics of the pixel centre in the xy plane.
  const Camera camera = pixel_ortho_camera(40, 30);
  const glm::vec3 v[3] = {ortho_world(camera, 3.2f, 2.7f, -1.0f), ortho_world(camera, 36.4f, 9.1f, -20.0f),
                          ortho_world(camera, 11.3f, 27.6f, -6.0f)};
  expect_matches_ray_cast(camera, v, 1e-3f);
  const SceneGeometry g = make_geometry({v[0], v[1], v[2]}, {{0, 1, 2}});
  const Rendered r = rasterize(camera, 1, g);
  const glm::vec2 a(v[0]), b(v[1]), c(v[2]);
  auto cross2 = [](glm::vec2 p, glm::vec2 q) { return p.x * q.y - p.y * q.x; };
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      const glm::vec2 p(ortho_world(camera, x + 0.5f, y + 0.5f, 0.0f));
      const float area = cross2(b - a, c - a);
      const float w1 = cross2(p - a, c - a) / area, w2 = cross2(b - a, p - a) / area;
      const bool inside = w1 > 1e-3f && w2 > 1e-3f && 1.0f - w1 - w2 > 1e-3f;
      const bool outside = w1 < -1e-3f || w2 < -1e-3f || 1.0f - w1 - w2 < -1e-3f;
      if (inside) {
        EXPECT_NE(r.vis.at(x, y).triangle, no_triangle) << x << "," << y;
      }
      if (outside) {
        EXPECT_EQ(r.vis.at(x, y).triangle, no_triangle) << x << "," << y;
      }
    }
}

TEST(Rasterizer, DepthTiesKeepTheEarlierTriangle) {
  const Camera camera = pixel_ortho_camera(16, 16);
  const glm::vec3 a = ortho_world(camera, 1, 1, -2), b = ortho_world(camera, 15, 1, -2),
                  c = ortho_world(camera, 1, 15, -2);
  const glm::vec3 near_a = ortho_world(camera, 1, 1, -1), near_b = ortho_world(camera, 15, 1, -1),
                  near_c = ortho_world(camera, 1, 15, -1);
  // 0 and 1 coincide; 2 is nearer but comes last; 3 coincides with 2.
  const SceneGeometry g =
      make_geometry({a, b, c, near_a, near_b, near_c}, {{0, 1, 2}, {0, 1, 2}, {3, 4, 5}, {3, 5, 4}});
  SceneGeometry far_only = g;
  far_only.triangles.resize(2);
  far_only.face_normals.resize(2);
  far_only.triangle_material.resize(2);
  const Rendered both = rasterize(camera, 1, g), coincident = rasterize(camera, 1, far_only);
  EXPECT_EQ(coincident.vis.at(4, 4).triangle, 0u);
  EXPECT_EQ(both.vis.at(4, 4).triangle, 2u);
}

TEST(Rasterizer, OutputIsIdenticalForAnyThreadCount) {
  const Camera camera = perspective_camera(100, 70);
  const SceneGeometry g = jittered_quad(60, 40);
  const Rendered one = rasterize(camera, 4, g, 1), two = rasterize(camera, 4, g, 2), three = rasterize(camera, 4, g, 3);
  ASSERT_EQ(one.vis.size(), two.vis.size());
  auto same = [&](const Rendered& a, const Rendered& b) {
    for (int sy = 0; sy < a.vis.sample_height(); ++sy)
      for (int sx = 0; sx < a.vis.sample_width(); ++sx) {
        const VisibilitySample &p = a.vis.at(sx, sy), &q = b.vis.at(sx, sy);
        if (p.triangle != q.triangle || p.depth != q.depth || p.b1 != q.b1 || p.b2 != q.b2) return false;
      }
    return true;
  };
  EXPECT_TRUE(same(one, two));
  EXPECT_TRUE(same(one, three));
}

TEST(Rasterizer, RejectsBadInput) {
  Rasterizer rasterizer;
  Progress progress;
  VisibilityBuffer vis;
  const SceneGeometry g = make_geometry({{0, 0, -1}, {1, 0, -1}, {0, 1, -1}}, {{0, 1, 5}});
  try {
    rasterizer.rasterize(perspective_camera(8, 8), 1, g, 1, progress, vis);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("triangles[0]"), std::string::npos) << e.what();
  }
  const SceneGeometry ok = make_geometry({{0, 0, -1}, {1, 0, -1}, {0, 1, -1}}, {{0, 1, 2}});
  EXPECT_THROW(rasterizer.rasterize(perspective_camera(8, 8), 0, ok, 1, progress, vis), Error);
  EXPECT_THROW(rasterizer.rasterize(perspective_camera(0, 8), 1, ok, 1, progress, vis), Error);
}

}  // namespace
}  // namespace illum
