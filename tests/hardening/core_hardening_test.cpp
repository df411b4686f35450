// Hardening through the core library: malformed scene files that the scene
// reader's own tests (tests/unit/scene) do not already cover, the memory cap
// at each place it guards, cancellation latency of every method at every
// stage, two sessions rendering at once, and determinism across thread counts
// and runs. Every bad input asserts the status and the message's content.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "core/render/session.h"
#include "core/scene/default_scene.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"
#include "tests/hardening/cancel_probe.h"

namespace illum {
namespace {

namespace fs = std::filesystem;
using hardening::Clock;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("illum_hardening_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Runs `f`, which must throw Error with `status` and a message holding every
// one of `parts`.
void expect_error(const std::function<void()>& f, Status status, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no error; expected " << status_name(status);
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), status) << e.what();
    const std::string message = e.what();
    for (const std::string& part : parts)
      EXPECT_NE(message.find(part), std::string::npos) << "message \"" << message << "\" lacks \"" << part << "\"";
  }
}

// Restores the process-wide memory cap after a test lowers it.
struct MemoryLimitGuard {
  std::uint64_t saved = memory_limit_bytes();
  ~MemoryLimitGuard() { set_memory_limit_bytes(saved); }
};

const char* valid_head = R"("illum": 1,
  "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "up": [0, 1, 0], "resolution": [8, 6]},
  "materials": [{"name": "grey"}])";

std::string with_objects(const std::string& objects) {
  return std::string("{") + valid_head + ", \"objects\": " + objects + "}";
}
const std::string quad_mesh = R"({"positions": [-1,-1,0, 1,-1,0, 1,1,0, -1,1,0], "triangles": [0,1,2, 0,2,3]})";

// ---- scene text: shapes of JSON the field-by-field tests do not reach

struct BadText {
  const char* name;
  std::string text;
  Status status;
  std::vector<std::string> parts;
};

std::string nested(char open, char close, int depth, const std::string& inner) {
  return std::string(depth, open) + inner + std::string(depth, close);
}

std::vector<BadText> bad_texts() {
  const Status parse = Status::parse_error;
  return {
      // A hostile file nests arrays a million deep: a recursive parser would
      // overflow the stack.
      {"ArraysNestedAMillionDeep", nested('[', ']', 1000000, ""), parse,
       {"hostile.json", "expected a JSON object at the top level"}},
      {"TopLevelArray", "[1, 2, 3]", parse, {"hostile.json", "expected a JSON object at the top level, got an array"}},
      {"TopLevelString", "\"illum\"", parse, {"hostile.json", "expected a JSON object at the top level, got a string"}},
      {"NulByteInsideTheText", std::string("{\"illum\": 1,\0 \"camera\": {}}", 26), parse,
       {"hostile.json:1:13", "malformed JSON"}},
      {"InvalidUtf8InAName",
       std::string("{") + valid_head + ", \"objects\": [{\"name\": \"q\xff\xfe\", \"material\": \"grey\", \"mesh\": " +
           quad_mesh + "}]}",
       parse, {"UTF-8"}},
      {"VersionFractional", std::string("{\"illum\": 1.5}"), parse, {"illum", "1.5"}},
      {"VersionString", std::string("{\"illum\": \"1\"}"), parse, {"illum", "string"}},
      {"VersionZero", std::string("{\"illum\": 0}"), parse, {"illum", "0"}},
      {"ResolutionBeyondInt",
       std::string("{\"illum\": 1, \"camera\": {\"position\": [0,0,3], \"look_at\": [0,0,0], \"up\": [0,1,0], "
                   "\"resolution\": [1e30, 4]}, \"materials\": [{\"name\": \"g\"}], \"objects\": []}"),
       parse, {"camera.resolution[0]"}},
      {"TriangleIndexBeyondUint32",
       with_objects(R"([{"name": "q", "material": "grey", "mesh": {"positions": [0,0,0, 1,0,0, 0,1,0],
                        "triangles": [0, 1, 4294967296]}}])"),
       parse, {"objects[0].mesh.triangles[2]", "4294967296"}},
      {"NameIsAnObject",
       with_objects(R"([{"name": {"first": "q"}, "material": "grey", "mesh": )" + quad_mesh + "}]"), parse,
       {"objects[0].name", "string"}},
      {"BufferUriEmpty",
       with_objects(R"([{"name": "q", "material": "grey", "mesh": {"positions": {"uri": "", "byte_offset": 0,
                        "count": 3}, "triangles": [0, 0, 0]}}])"),
       parse, {"objects[0].mesh.positions.uri"}},
      {"BufferOffsetNegative",
       with_objects(R"([{"name": "q", "material": "grey", "mesh": {"positions": {"uri": "b.bin", "byte_offset": -4,
                        "count": 3}, "triangles": [0, 0, 0]}}])"),
       parse, {"objects[0].mesh.positions.byte_offset", "-4"}},
      {"BufferOffsetHuge",
       with_objects(R"([{"name": "q", "material": "grey", "mesh": {"positions": {"uri": "b.bin",
                        "byte_offset": 18446744073709551615, "count": 3}, "triangles": [0, 0, 0]}}])"),
       parse, {"objects[0].mesh.positions"}},
  };
}

class SceneTextBadInput : public ::testing::TestWithParam<BadText> {};

TEST_P(SceneTextBadInput, IsRefusedWithAMessageNamingIt) {
  const BadText& c = GetParam();
  const fs::path dir = scratch(std::string("text_") + c.name);
  {
    std::ofstream(dir / "b.bin", std::ios::binary) << std::string(48, '\0');
  }
  expect_error([&] { validate_scene(parse_scene(c.text, dir, "hostile.json")); }, c.status, c.parts);
}

INSTANTIATE_TEST_SUITE_P(Hardening, SceneTextBadInput, ::testing::ValuesIn(bad_texts()),
                         [](const auto& info) { return std::string(info.param.name); });

// Keys starting with x_ are the format's room for experiments and are
// skipped, however deep the value inside them nests: no stack overflow.
TEST(HardeningSceneText, DeepNestingInsideAnExtensionKeyIsSkippedWithoutACrash) {
  const std::string text = std::string("{") + valid_head + ", \"x_deep\": " + nested('[', ']', 200000, "1") +
                           ", \"objects\": [{\"name\": \"q\", \"material\": \"grey\", \"mesh\": " + quad_mesh + "}]}";
  const Scene s = parse_scene(text, fs::temp_directory_path(), "deep.json");
  EXPECT_EQ(s.objects.size(), 1u);
}

// ---- scene files on disk

TEST(HardeningSceneFile, ADirectoryGivenAsTheSceneIsAnIoError) {
  const fs::path dir = scratch("dir_as_scene");
  fs::create_directories(dir / "scene.json");
  expect_error([&] { read_scene_file(dir / "scene.json"); }, Status::io_error, {"scene.json"});
}

TEST(HardeningSceneFile, ABufferThatIsADirectoryIsAnIoErrorNamingTheField) {
  const fs::path dir = scratch("dir_as_buffer");
  fs::create_directories(dir / "b.bin");
  std::ofstream(dir / "scene.json") << with_objects(
      R"([{"name": "q", "material": "grey", "mesh": {"positions": {"uri": "b.bin", "byte_offset": 0, "count": 3},
          "triangles": [0, 0, 0]}}])");
  expect_error([&] { read_scene_file(dir / "scene.json"); }, Status::io_error,
               {"objects[0].mesh.positions", "b.bin"});
}

TEST(HardeningSceneFile, ABufferUriWithAnEmbeddedNulIsRefused) {
  const fs::path dir = scratch("nul_uri");
  std::ofstream(dir / "b.bin", std::ios::binary) << std::string(48, '\0');
  const std::string text = with_objects(
      R"([{"name": "q", "material": "grey", "mesh": {"positions": {"uri": "b.bin\u0000../../etc/passwd",
          "byte_offset": 0, "count": 3}, "triangles": [0, 0, 0]}}])");
  expect_error([&] { parse_scene(text, dir, "scene.json"); }, Status::parse_error,
               {"objects[0].mesh.positions.uri", "contains a NUL character"});
}

// ---- the memory cap: refused with out_of_memory, naming the cap, before
// anything of that size is allocated

TEST(HardeningMemoryCap, ResolutionFarBeyondMemoryIsRefusedBeforeAllocating) {
  // 10^12 pixels of RGBA floats (16 TB): allocating first would throw
  // std::bad_alloc or be killed, not return this error.
  Scene s = make_default_scene();
  s.camera.width = 1000000;
  s.camera.height = 1000000;
  Progress progress;
  expect_error([&] { render_scene(s, {}, progress); }, Status::out_of_memory,
               {"camera.resolution", "over the memory limit of 8.0 GiB"});
}

TEST(HardeningMemoryCap, TriangleCountOverTheCapIsRefusedNamingTheCap) {
  MemoryLimitGuard guard;
  Scene s = make_default_scene();
  s.camera.width = 32;
  s.camera.height = 24;
  s.objects.push_back(hardening::grid_object(400, 0, "big"));  // 320 000 triangles, ~10 MB of geometry
  set_memory_limit_bytes(4ull << 20);
  Progress progress;
  expect_error([&] { render_scene(s, {}, progress); }, Status::out_of_memory,
               {"objects", "over the memory limit of 4.0 MiB"});
}

TEST(HardeningMemoryCap, InlineTriangleArrayOverTheCapIsRefusedByTheReader) {
  MemoryLimitGuard guard;
  std::string triangles;
  for (int i = 0; i < 200000; ++i) triangles += i ? ",0,1,2" : "0,1,2";
  const std::string text = with_objects(R"([{"name": "q", "material": "grey", "mesh": {"positions": [0,0,0,1,0,0,0,1,0],
      "triangles": [)" + triangles + "]}}]");
  set_memory_limit_bytes(1ull << 20);
  expect_error([&] { parse_scene(text, fs::temp_directory_path(), "big.json"); }, Status::out_of_memory,
               {"over the memory limit of 1.0 MiB"});
}

TEST(HardeningMemoryCap, RadiosityElementsOverTheCapAreRefusedBeforeMeshing) {
  MemoryLimitGuard guard;
  Scene s = make_default_scene();
  s.camera.width = 32;
  s.camera.height = 24;
  s.render.method = Method::radiosity;
  s.render.radiosity.max_patch_size = 0.0005f;  // ~10^9 cells on the 10 x 10 floor
  set_memory_limit_bytes(256ull << 20);
  Progress progress;
  const Clock::time_point t0 = Clock::now();
  expect_error([&] { render_scene(s, {}, progress); }, Status::out_of_memory,
               {"render.radiosity.max_patch_size", "over the memory limit of 256.0 MiB"});
  // Refused up front, not after building most of the mesh.
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 5.0);
}

TEST(HardeningMemoryCap, RadiosityLinksOverTheCapAreRefused) {
  MemoryLimitGuard guard;
  Scene s = make_default_scene();
  s.camera.width = 32;
  s.camera.height = 24;
  s.render.method = Method::radiosity;
  s.render.radiosity.max_patch_size = 0.1f;
  set_memory_limit_bytes(3ull << 20);
  Progress progress;
  expect_error([&] { render_scene(s, {}, progress); }, Status::out_of_memory,
               {"radiosity", "over the memory limit of 3.0 MiB"});
}

TEST(HardeningMemoryCap, RecursionDepthBeyondTheCapIsRefused) {
  Scene s = make_default_scene();
  s.render.method = Method::raytrace;
  s.render.max_depth = 100000;
  Progress progress;
  expect_error([&] { render_scene(s, {}, progress); }, Status::unsupported,
               {"render.max_depth", "is 100000", "at most 1000 levels"});
}

// ---- cancellation: every method, the flag set at points spread over the
// whole render so that every stage (geometry, BVH build, tiles; radiosity's
// meshing, form factors, lamps, solve, image) is hit. The bound is generous
// (machines under load); cancel_latency_bench reports the real figures.

class HardeningCancel : public ::testing::TestWithParam<Method> {};

TEST_P(HardeningCancel, EveryStageStopsWithinOneSecond) {
  const Scene scene = hardening::probe_scene(GetParam());
  const double total = hardening::render_seconds(scene);
  int cancelled = 0;
  double worst = 0.0;
  for (double delay : hardening::probe_delays(total, 6)) {
    const hardening::CancelProbe p = hardening::cancel_after(scene, delay);
    if (!p.cancelled) continue;
    ++cancelled;
    worst = std::max(worst, p.latency_s);
    EXPECT_LT(p.latency_s, 1.0) << "cancel at " << delay << " s (progress " << p.fraction << ") took "
                                << p.latency_s << " s";
  }
  EXPECT_GE(cancelled, 4) << "the render (" << total << " s) mostly finished before the flag was set";
  // Stages too short to hit by time: the flag set as each one begins.
  std::vector<double> stage_starts = {0.05};
  if (GetParam() == Method::radiosity) stage_starts = {0.05, 0.7, 0.85, 0.95};
  for (double f : stage_starts) {
    const hardening::CancelProbe p = hardening::cancel_at_fraction(scene, f);
    // A stage shorter than the ~10 ms between reports may finish unreported.
    if (!p.cancelled) continue;
    worst = std::max(worst, p.latency_s);
    EXPECT_LT(p.latency_s, 1.0) << "cancel at progress " << p.fraction << " took " << p.latency_s << " s";
  }
  RecordProperty("uncancelled_seconds", std::to_string(total));
  RecordProperty("worst_latency_seconds", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(Hardening, HardeningCancel,
                         ::testing::Values(Method::raster, Method::raytrace, Method::radiosity),
                         [](const auto& info) { return std::string(method_name(info.param)); });

// ---- concurrency and determinism

void expect_identical(const Image& a, const Image& b, const std::string& what) {
  ASSERT_EQ(a.width, b.width) << what;
  ASSERT_EQ(a.height, b.height) << what;
  EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(glm::vec4)), 0)
      << what << ": images differ";
}

Scene small_scene(Method method, Shading shading, int threads) {
  Scene s = make_default_scene();
  s.camera.width = 80;
  s.camera.height = 60;
  s.render.method = method;
  s.render.shading = shading;
  s.render.samples = 2;
  s.render.threads = threads;
  s.render.radiosity.max_patch_size = 1.0f;
  if (method == Method::raytrace) {
    s.materials[0].reflect = Rgb(0.4f);
    s.materials[0].transmit = 0.3f;
    s.materials[0].ior = 1.5f;
  }
  return s;
}

Image render_once(const Scene& s) {
  Progress progress;
  return render_scene(s, {}, progress);
}

struct DeterminismCase {
  Method method;
  Shading shading;
};

class HardeningDeterminism : public ::testing::TestWithParam<DeterminismCase> {};

TEST_P(HardeningDeterminism, OneAndTwoThreadsAndRunToRunAreBitIdentical) {
  const auto [method, shading] = GetParam();
  const Image one = render_once(small_scene(method, shading, 1));
  const Image two = render_once(small_scene(method, shading, 2));
  const Image again = render_once(small_scene(method, shading, 2));
  expect_identical(one, two, "1 thread vs 2 threads");
  expect_identical(two, again, "run to run");
  // And a session that renders twice (caches warm) gives the same image.
  Session session(small_scene(method, shading, 2));
  Progress progress;
  session.render({}, progress);
  expect_identical(session.render({}, progress), one, "second render of a session");
}

INSTANTIATE_TEST_SUITE_P(Hardening, HardeningDeterminism,
                         ::testing::Values(DeterminismCase{Method::raster, Shading::flat},
                                           DeterminismCase{Method::raster, Shading::gouraud},
                                           DeterminismCase{Method::raster, Shading::phong},
                                           DeterminismCase{Method::raytrace, Shading::phong},
                                           DeterminismCase{Method::radiosity, Shading::gouraud}),
                         [](const auto& info) {
                           return std::string(method_name(info.param.method)) + "_" +
                                  shading_name(info.param.shading);
                         });

class HardeningConcurrentSessions : public ::testing::TestWithParam<Method> {};

TEST_P(HardeningConcurrentSessions, TwoSessionsOnTwoThreadsGiveTheImagesOfOneAtATime) {
  Scene a = small_scene(GetParam(), Shading::phong, 2);
  Scene b = small_scene(GetParam(), Shading::gouraud, 2);
  b.camera.world_from_camera[3] += glm::vec4(0.5f, -0.5f, 0.2f, 0.0f);
  b.materials[1].kd = Rgb(0.2f, 0.6f, 0.3f);
  const Image alone_a = render_once(a), alone_b = render_once(b);
  for (int round = 0; round < 3; ++round) {
    Session sa(a), sb(b);
    Image together_a, together_b;
    std::thread ta([&] {
      Progress progress;
      together_a = sa.render({}, progress);
    });
    std::thread tb([&] {
      Progress progress;
      together_b = sb.render({}, progress);
    });
    ta.join();
    tb.join();
    expect_identical(together_a, alone_a, "session a, round " + std::to_string(round));
    expect_identical(together_b, alone_b, "session b, round " + std::to_string(round));
  }
}

TEST(HardeningConcurrentSessionsMixed, ThreeMethodsAtOnceGiveTheImagesOfOneAtATime) {
  const Method methods[3] = {Method::raster, Method::raytrace, Method::radiosity};
  Image alone[3], together[3];
  for (int m = 0; m < 3; ++m) alone[m] = render_once(small_scene(methods[m], Shading::phong, 1));
  std::vector<std::thread> threads;
  for (int m = 0; m < 3; ++m)
    threads.emplace_back([&, m] { together[m] = render_once(small_scene(methods[m], Shading::phong, 1)); });
  for (std::thread& t : threads) t.join();
  for (int m = 0; m < 3; ++m) expect_identical(together[m], alone[m], method_name(methods[m]));
}

INSTANTIATE_TEST_SUITE_P(Hardening, HardeningConcurrentSessions,
                         ::testing::Values(Method::raster, Method::raytrace, Method::radiosity),
                         [](const auto& info) { return std::string(method_name(info.param)); });

}  // namespace
}  // namespace illum
