#include "core/raytrace/ray_scene.h"

#include <atomic>
#include <cmath>
#include <cstring>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "core/geometry/scene_geometry.h"
#include "core/scene/primitives.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace illum {
namespace {

// A unit square [0,1]^2 at height z, facing +Z, as two triangles:
// (0,0)-(1,0)-(1,1) and (0,0)-(1,1)-(0,1).
SceneGeometry square_at(float z, float scale = 1.0f) {
  SceneGeometry g;
  g.positions = {{0, 0, z}, {scale, 0, z}, {scale, scale, z}, {0, scale, z}};
  g.normals.assign(4, glm::vec3(0, 0, 1));
  g.triangles = {{0, 1, 2}, {0, 2, 3}};
  g.face_normals.assign(2, glm::vec3(0, 0, 1));
  g.triangle_material = {0, 0};
  g.triangle_object = {0, 0};
  g.triangle_source = {0, 1};
  g.object_first_vertex = {0, 4};
  g.bounds_min = {0, 0, z};
  g.bounds_max = {scale, scale, z};
  return g;
}

TEST(RayScene, NearestHitGivesDistanceTriangleAndBarycentrics) {
  const RayScene scene(square_at(0.0f));
  // (0.75, 0.25) lies in triangle 0 = (0,0,0),(1,0,0),(1,1,0):
  // p = (1-u-v) v0 + u v1 + v v2 -> x = u + v, y = v -> v = 0.25, u = 0.5.
  const RayScene::Hit h = scene.intersect({{0.75f, 0.25f, 2.0f}, {0, 0, -1}});
  ASSERT_TRUE(h.hit());
  EXPECT_FLOAT_EQ(h.t, 2.0f);
  EXPECT_EQ(h.triangle, 0u);
  EXPECT_NEAR(h.u, 0.5f, 1e-6f);
  EXPECT_NEAR(h.v, 0.25f, 1e-6f);
  // (0.25, 0.75) lies in triangle 1 = (0,0,0),(1,1,0),(0,1,0): x = u, y = u + v.
  const RayScene::Hit h1 = scene.intersect({{0.25f, 0.75f, 2.0f}, {0, 0, -1}});
  ASSERT_TRUE(h1.hit());
  EXPECT_EQ(h1.triangle, 1u);
  EXPECT_NEAR(h1.u, 0.25f, 1e-6f);
  EXPECT_NEAR(h1.v, 0.5f, 1e-6f);
}

TEST(RayScene, RespectsTheParameterInterval) {
  const RayScene scene(square_at(0.0f));
  const Ray ray{{0.5f, 0.2f, 2.0f}, {0, 0, -1}};
  EXPECT_FALSE(scene.intersect(ray, 0.0f, 1.5f).hit());
  EXPECT_FALSE(scene.intersect(ray, 2.5f).hit());
  EXPECT_TRUE(scene.intersect(ray, 1.5f, 2.5f).hit());
  EXPECT_FALSE(scene.intersect({{0.5f, 0.2f, 2.0f}, {0, 0, 1}}).hit());
  EXPECT_FALSE(scene.intersect({{1.5f, 0.2f, 2.0f}, {0, 0, -1}}).hit());
}

TEST(RayScene, OccludedMatchesASegmentTest) {
  const RayScene scene(square_at(0.0f));
  EXPECT_TRUE(scene.occluded({0.5f, 0.2f, 1.0f}, {0, 0, -1}, 2.0f));
  EXPECT_FALSE(scene.occluded({0.5f, 0.2f, 1.0f}, {0, 0, -1}, 0.5f));
  EXPECT_TRUE(scene.occluded({0.5f, 0.2f, 1.0f}, {0, 0, -1}));  // to infinity
  EXPECT_FALSE(scene.occluded({0.5f, 0.2f, 1.0f}, {0, 0, 1}));
}

TEST(RayScene, StreamQueryAgreesWithSingleRays) {
  const RayScene scene(square_at(0.0f));
  std::vector<Ray> rays;
  for (int i = 0; i < 600; ++i) {
    const float x = -0.2f + 1.4f * static_cast<float>(i % 30) / 29.0f;
    const float y = -0.2f + 1.4f * static_cast<float>(i / 30) / 19.0f;
    rays.push_back({{x, y, 3.0f}, glm::normalize(glm::vec3(0.1f, 0.0f, -1.0f))});
  }
  std::vector<RayScene::Hit> hits(rays.size());
  scene.intersect(rays, hits, 0.0f, 100.0f, true);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const RayScene::Hit single = scene.intersect(rays[i], 0.0f, 100.0f);
    ASSERT_EQ(hits[i].triangle, single.triangle) << i;
    if (single.hit()) {
      EXPECT_EQ(hits[i].t, single.t) << i;
    }
  }
}

TEST(RayScene, PassThroughTrianglesDoNotBlockButAreReported) {
  // Two squares: z = 0 (triangles 0, 1) and z = 1 (triangles 2, 3); the
  // upper one passes light.
  SceneGeometry g = square_at(0.0f);
  const SceneGeometry upper = square_at(1.0f);
  g.positions.insert(g.positions.end(), upper.positions.begin(), upper.positions.end());
  g.triangles.push_back({4, 5, 6});
  g.triangles.push_back({4, 6, 7});
  g.bounds_max.z = 1.0f;
  const RayScene scene(g);
  const std::vector<std::uint8_t> pass = {0, 0, 1, 1};
  bool crossed = false;
  // From z = 2 down to z = 0.5: only the pass-through square is on the way.
  EXPECT_FALSE(scene.occluded({0.5f, 0.2f, 2.0f}, {0, 0, -1}, 1.5f, pass, crossed));
  EXPECT_TRUE(crossed);
  crossed = false;
  EXPECT_TRUE(scene.occluded({0.5f, 0.2f, 2.0f}, {0, 0, -1}, 3.0f, pass, crossed));
  crossed = false;
  EXPECT_FALSE(scene.occluded({0.5f, 0.2f, 0.5f}, {0, 0, -1}, 0.4f, pass, crossed));
  EXPECT_FALSE(crossed);

  // The stream version gives the same per segment.
  std::vector<RayScene::Segment> segments;
  for (int i = 0; i < 700; ++i) {
    const float x = -0.5f + 2.0f * static_cast<float>(i % 35) / 34.0f;
    const float z0 = 0.5f + 2.0f * static_cast<float>(i / 35) / 19.0f;
    segments.push_back({{x, 0.3f, z0}, {0, 0, -1}, 0.2f + 0.1f * static_cast<float>(i % 17)});
  }
  std::vector<std::uint8_t> blocked(segments.size()), crossed_by(segments.size(), 7);
  scene.occluded(segments, blocked, pass, crossed_by, true);
  std::vector<std::uint8_t> blocked_plain(segments.size());
  scene.occluded(segments, blocked_plain, {}, {}, false);
  for (std::size_t i = 0; i < segments.size(); ++i) {
    bool c = false;
    const RayScene::Segment& s = segments[i];
    EXPECT_EQ(blocked[i] != 0, scene.occluded(s.origin, s.direction, s.t_max, pass, c)) << i;
    // Where blocked, whether the pass-through square was met first is up to
    // the traversal order.
    if (!blocked[i]) {
      EXPECT_EQ(crossed_by[i] != 0, c) << i;
    }
    EXPECT_EQ(blocked_plain[i] != 0, scene.occluded(s.origin, s.direction, s.t_max)) << i;
  }
}

// Two tessellated spheres (the second passing light), hit by rays from many
// origins in many directions.
struct SpheresAndRays {
  SceneGeometry geometry;
  std::vector<std::uint8_t> pass;
  std::vector<Ray> rays;
  std::vector<RayScene::Segment> segments;
  std::vector<std::uint32_t> order;  // a scrambled permutation of the rays

  SpheresAndRays() {
    Scene s;
    s.materials.resize(2);
    for (int i = 0; i < 2; ++i) {
      Object o;
      o.name = "sphere" + std::to_string(i);
      o.materials = {static_cast<std::uint32_t>(i)};
      o.mesh = make_uv_sphere(64, 32, 1.0f);
      o.world_from_object[3] = glm::vec4(1.5f * static_cast<float>(i), 0.3f * static_cast<float>(i), 0.0f, 1.0f);
      s.objects.push_back(std::move(o));
    }
    geometry = build_scene_geometry(s, NormalWeighting::equal);
    for (std::uint32_t m : geometry.triangle_material) pass.push_back(m == 1 ? 1 : 0);
    for (int i = 0; i < 1000; ++i) {
      const float a = 0.37f * static_cast<float>(i), b = 0.11f * static_cast<float>(i % 97);
      const glm::vec3 origin(4.0f * std::cos(a), 4.0f * std::sin(a), 2.0f * std::sin(b));
      const glm::vec3 target(0.75f + 2.5f * std::sin(1.7f * a), 1.5f * std::cos(b), 1.5f * std::cos(a + b));
      rays.push_back({origin, glm::normalize(target - origin)});
      segments.push_back({origin, rays.back().direction, 1.0f + 0.01f * static_cast<float>(i % 500)});
    }
    order.resize(rays.size());
    std::iota(order.begin(), order.end(), 0u);
    for (std::size_t i = 0; i < order.size(); ++i) std::swap(order[i], order[(i * 7919) % order.size()]);
  }
};

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

// Embree intersects every lane of a packet on its own: each ray's hit is
// the single-ray query's to the bit, whatever rays share its packet.
TEST(RayScene, PacketQueriesAgreeWithSingleRaysBitForBit) {
  const SpheresAndRays f;
  const RayScene scene(f.geometry);
  EXPECT_GE(scene.packet_width(), 4);  // any x86-64 CPU has SSE
  std::vector<RayScene::Hit> hits(f.rays.size()), segment_hits(f.rays.size());
  scene.intersect_packets(f.rays, f.order, hits, true);
  scene.intersect_packets(f.segments, f.order, segment_hits, false);
  int hit_count = 0;
  for (std::size_t i = 0; i < f.rays.size(); ++i) {
    const RayScene::Hit single = scene.intersect(f.rays[i]);
    ASSERT_EQ(hits[i].triangle, single.triangle) << i;
    hit_count += single.hit();
    EXPECT_TRUE(same_bits(hits[i].t, single.t) && same_bits(hits[i].u, single.u) && same_bits(hits[i].v, single.v))
        << i;
    const RayScene::Segment& s = f.segments[i];
    const RayScene::Hit bounded = scene.intersect({s.origin, s.direction}, 0.0f, s.t_max);
    ASSERT_EQ(segment_hits[i].triangle, bounded.triangle) << i;
    EXPECT_TRUE(same_bits(segment_hits[i].t, bounded.t) && same_bits(segment_hits[i].u, bounded.u)) << i;
  }
  EXPECT_GT(hit_count, 300);
  EXPECT_LT(hit_count, 1000);

  std::vector<std::uint8_t> blocked(f.segments.size()), crossed(f.segments.size(), 7);
  scene.occluded_packets(f.segments, f.order, blocked, f.pass, crossed, true);
  int blocked_count = 0, crossed_count = 0;
  for (std::size_t i = 0; i < f.segments.size(); ++i) {
    const RayScene::Segment& s = f.segments[i];
    bool c = false;
    EXPECT_EQ(blocked[i] != 0, scene.occluded(s.origin, s.direction, s.t_max, f.pass, c)) << i;
    blocked_count += blocked[i];
    // Where blocked, whether a pass-through triangle was met first is up to
    // the traversal order.
    if (!blocked[i]) {
      EXPECT_EQ(crossed[i] != 0, c) << i;
      crossed_count += c;
    }
  }
  EXPECT_GT(blocked_count, 100);
  EXPECT_GT(crossed_count, 50);
}

TEST(RayScene, EmptyGeometryHitsNothing) {
  const RayScene scene(SceneGeometry{});
  EXPECT_FALSE(scene.intersect({{0, 0, 1}, {0, 0, -1}}).hit());
  EXPECT_FALSE(scene.occluded({0, 0, 1}, {0, 0, -1}));
}

TEST(RayScene, MovedSceneStillAnswers) {
  RayScene a(square_at(0.0f));
  RayScene b(std::move(a));
  EXPECT_TRUE(b.intersect({{0.5f, 0.2f, 1.0f}, {0, 0, -1}}).hit());
  RayScene c(square_at(5.0f));
  c = std::move(b);
  EXPECT_FLOAT_EQ(c.intersect({{0.5f, 0.2f, 1.0f}, {0, 0, -1}}).t, 1.0f);
}

TEST(RayScene, OffsetScalesWithPointAndExtent) {
  const RayScene small(square_at(0.0f, 1e-3f));
  const RayScene big(square_at(0.0f, 1e3f));
  const glm::vec3 n(0, 0, 1);
  const glm::vec3 p_small(5e-4f, 5e-4f, 0.0f), p_big(5e2f, 5e2f, 0.0f);
  // offset = 2^-18 (max|p_i| + extent), independently computed.
  EXPECT_FLOAT_EQ(small.offset_distance(p_small), (5e-4f + 1e-3f) / 262144.0f);
  EXPECT_FLOAT_EQ(big.offset_distance(p_big), (5e2f + 1e3f) / 262144.0f);
  EXPECT_FLOAT_EQ(big.offset_ray_origin(p_big, n, RayScene::Side::front).z, (5e2f + 1e3f) / 262144.0f);
  EXPECT_FLOAT_EQ(big.offset_ray_origin(p_big, n, RayScene::Side::back).z, -(5e2f + 1e3f) / 262144.0f);
}

TEST(RayScene, OffsetOriginsDoNotHitTheirOwnSurface) {
  // Points on a tilted square far from the origin: a ray leaving from the
  // offset origin away from the surface must not hit it again.
  SceneGeometry g = square_at(0.0f, 100.0f);
  const glm::mat3 tilt = glm::mat3(glm::vec3(1, 0, 0), glm::vec3(0, 0.8f, 0.6f), glm::vec3(0, -0.6f, 0.8f));
  for (glm::vec3& p : g.positions) p = tilt * p + glm::vec3(1000.0f, -2000.0f, 500.0f);
  g.bounds_min = glm::vec3(1e9f);
  g.bounds_max = glm::vec3(-1e9f);
  for (const glm::vec3& p : g.positions) {
    g.bounds_min = glm::min(g.bounds_min, p);
    g.bounds_max = glm::max(g.bounds_max, p);
  }
  const glm::vec3 n = glm::normalize(glm::cross(g.positions[1] - g.positions[0], g.positions[2] - g.positions[0]));
  const RayScene scene(g);
  int self_hits = 0;
  for (int i = 0; i < 400; ++i) {
    const glm::vec3 eye = glm::vec3(1050.0f, -2000.0f, 500.0f) + 300.0f * n;
    const glm::vec3 target = g.positions[0] + (g.positions[1] - g.positions[0]) * (0.05f + 0.9f * (i % 20) / 19.0f) +
                             (g.positions[3] - g.positions[0]) * (0.05f + 0.9f * (i / 20) / 19.0f);
    const glm::vec3 dir = glm::normalize(target - eye);
    const RayScene::Hit h = scene.intersect({eye, dir});
    ASSERT_TRUE(h.hit());
    const glm::vec3 p = eye + h.t * dir;
    const glm::vec3 origin = scene.offset_ray_origin(p, n, RayScene::Side::front);
    const glm::vec3 reflected = dir - 2.0f * glm::dot(dir, n) * n;
    // Nearly grazing and straight-out directions alike.
    if (scene.intersect({origin, reflected}).hit()) ++self_hits;
    if (scene.occluded(origin, glm::normalize(n + 0.01f * dir))) ++self_hits;
  }
  EXPECT_EQ(self_hits, 0);
}

TEST(RayScene, CancelledBuildThrowsCancelled) {
  std::atomic<int> flag{1};
  Progress progress(nullptr, &flag);
  try {
    RayScene scene(square_at(0.0f), &progress);
    FAIL() << "expected cancellation";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::cancelled);
  }
}

// A grid large enough that Embree's build reports progress: the callback's
// "stop" cancels the build itself.
SceneGeometry big_grid(int n) {
  const Mesh mesh = make_grid(n, n, 10.0f, 10.0f);
  SceneGeometry g;
  g.positions = mesh.positions;
  g.triangles = mesh.triangles;
  g.normals.assign(g.positions.size(), glm::vec3(0, 0, 1));
  g.face_normals.assign(g.triangles.size(), glm::vec3(0, 0, 1));
  g.triangle_material.assign(g.triangles.size(), 0);
  g.bounds_min = {-5, -5, 0};
  g.bounds_max = {5, 5, 0};
  return g;
}

TEST(RayScene, ProgressCallbackCanCancelTheBuild) {
  const SceneGeometry g = big_grid(400);  // 320,000 triangles
  int calls = 0;
  Progress progress([&](double) { return ++calls < 2; }, nullptr);
  try {
    RayScene scene(g, &progress);
    FAIL() << "expected cancellation, the callback ran " << calls << " times";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::cancelled);
  }
  EXPECT_GE(calls, 2);
}

TEST(RayScene, BuildBeyondTheMemoryCapIsOutOfMemory) {
  const SceneGeometry g = big_grid(100);  // 20,000 triangles: ~2.5 MB of BVH
  const std::uint64_t saved = memory_limit_bytes();
  set_memory_limit_bytes(1u << 20);
  try {
    RayScene scene(g);
    set_memory_limit_bytes(saved);
    FAIL() << "expected out_of_memory";
  } catch (const Error& e) {
    set_memory_limit_bytes(saved);
    EXPECT_EQ(e.status(), Status::out_of_memory);
  }
  // Within the cap it builds.
  EXPECT_EQ(RayScene(g).triangle_count(), 20000u);
}

TEST(RayScene, VertexIndexPastTheEndIsAnError) {
  SceneGeometry g = square_at(0.0f);
  g.triangles[1] = {0, 2, 7};
  EXPECT_THROW(RayScene{g}, Error);
}

}  // namespace
}  // namespace illum
