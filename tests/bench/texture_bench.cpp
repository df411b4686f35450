// Issue 14, Must show: texture lookups cost at most 25 % of the render time
// of the checkerboard floor (tests/support/checker_floor_scene.h) at 1080p.
//
// Each method renders the scene twice per round: textured, and with the
// texture taken away and kd set to its mean (the same geometry, lights and
// pixels; no lookups). The lookups' share is (textured - plain) / textured,
// from the medians of the rounds, which alternate the two so that the
// machine's load falls on both alike. The share is printed with the medians
// and reported as a counter of the Textured runs.
//
//   texture_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// It also prints a summary line per method after its runs: the wall-clock
// and the CPU-time (all threads) medians and shares, the frame's lookups
// (pixels whose centre sees the floor) and the lookups' CPU time per lookup.
// On a loaded machine the CPU figures are the steadier; to compare two
// builds of the texture module, run this with ILLUM_IMAGE_MODULE set to
// each in turn, interleaved.
//
// Measured 2026-12-17 (2 cores, load average 7-9 from other builds; medians
// of 7 / 7 / 5 rounds): raster Gouraud textured 1255 ms vs plain 28 ms
// (share 97.7 %), raster Phong 1968 vs 94 ms (95.2 %), ray tracing 2706 vs
// 372 ms (86.3 %); BM_Lookup 2.1-2.4 us CPU per lookup. The 25 % target is
// NOT met: about 1M floor samples each cost one OpenImageIO anisotropic
// lookup (up to 32 bilinear taps per MIP level at these grazing angles),
// against a render that spends 15-40 ns per pixel (raster) or 350 ns (ray
// tracing). Fewer taps trade the filtering Must show away
// (oiio_texture.cpp: 8 taps 1.0 us but 1.66/255; trilinear 0.24 us but
// 2.9/255 from the supersampled render, over the 1/255 bound).
//
// Later the same day, 32 taps against 16 (oiio_texture.cpp kAnisotropicTaps,
// now kMaxAnisotropy: the fewest within the filtering bound, 0.925/255) in
// one go, load average 11, wall-clock medians: raster Gouraud 3384 -> 2392
// ms textured (plain 84 ms; share 97.5 -> 96.5 %), raster Phong 3342 -> 2512
// ms (plain 220-256; 92.3 -> 91.2 %), ray tracing 3984 -> 2355 ms (plain
// 471-624; 84.3 -> 80.0 %); BM_Lookup 3.1 -> 2.3 us CPU. perf on BM_Lookup:
// 65 % of a lookup in OpenImageIO's sample_bilinear (the taps), 8 % in its
// ellipse set-up. Still NOT met: 25 % would need lookups of about 10 ns
// (raster) or 0.1 us (ray tracing) each, below OpenImageIO's trilinear mode
// (0.24 us, which fails the filtering test).
//
// 2026-12-18, 64-texel tiles (before) against 256 (oiio_texture.cpp
// kTileSize), same images bit for bit, three interleaved rounds of each at
// load 11-15 on 2 cores, medians (CPU time, all threads): raster Gouraud
// lookups 793 -> 767 ns each, CPU share 97.4 -> 97.1 % (plain render 25 ms
// CPU); ray tracing 855 -> 755 ns, 77.3 -> 75.5 % (plain 283 ms CPU);
// BM_Lookup 2257 -> 1890 ns; raster Phong (two rounds each, load 17-21)
// 809 and 738 -> 697 and 715 ns, 94.1 and 93.8 -> 93.4 and 93.7 % (plain 57
// ms CPU). 1159680 lookups per frame. Still NOT met, and
// not within reach of OpenImageIO's anisotropic filter at the filtering
// bound: 25 % would need 7 ns per lookup under raster Gouraud and 81 ns
// under ray tracing (a third of the plain render's CPU time), less than its
// isotropic trilinear lookup (0.17-0.28 us in BM_Lookup, 2.9/255 from the
// supersampled render).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/geometry/camera_model.h"
#include "core/geometry/scene_geometry.h"
#include "core/raster/raster_renderer.h"
#include "core/raytrace/ray_tracer.h"
#include "core/texture/material_textures.h"
#include "tests/support/checker_floor_scene.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

struct Scenes {
  Scene textured, plain;
  SceneGeometry geometry;
};

const Scenes& scenes(Method method, Shading shading) {
  static std::vector<std::unique_ptr<Scenes>> made;
  static std::vector<std::pair<Method, Shading>> keys;
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (keys[i] == std::make_pair(method, shading)) return *made[i];
  static const fs::path texture = fs::temp_directory_path() / ("illum_bench_checker_" + std::to_string(::getpid()) + ".png");
  auto s = std::make_unique<Scenes>();
  s->textured = checker_floor_scene(texture, 1920, 1080, shading);
  s->textured.render.method = method;
  s->plain = s->textured;
  // The texture's linear mean: (0.8 + 0.05) / 2.
  s->plain.materials[0].kd_texture.reset();
  s->plain.materials[0].kd = Rgb(0.425f);
  s->geometry = build_scene_geometry(s->textured, s->textured.render.normal_weighting);
  keys.emplace_back(method, shading);
  made.push_back(std::move(s));
  return *made.back();
}

// A render's wall-clock time and the process's CPU time over it (all
// threads): on a loaded machine the CPU time is the steadier of the two.
struct Timing {
  double wall = 0.0, cpu = 0.0;
};

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Timing render_timing(const Scene& scene, const SceneGeometry& geometry) {
  std::unique_ptr<Renderer> renderer;
  if (scene.render.method == Method::raytrace)
    renderer = std::make_unique<RayTracer>();
  else
    renderer = std::make_unique<RasterRenderer>();
  Progress progress;
  const double cpu = process_cpu_seconds();
  const auto start = std::chrono::steady_clock::now();
  Image image = renderer->render(scene, geometry, progress);
  benchmark::DoNotOptimize(image.pixels.data());
  return {std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
          process_cpu_seconds() - cpu};
}

// The lookups of one frame: one per pixel whose centre sees the floor (one
// sample per pixel, the default, and the floor's one textured material).
std::size_t floor_lookups(const Scene& scene) {
  const CameraModel camera(scene.camera, scene.camera.width, scene.camera.height);
  const float extent = 200.0f;  // checker_floor_scene's half width
  std::size_t n = 0;
  for (int y = 0; y < scene.camera.height; ++y)
    for (int x = 0; x < scene.camera.width; ++x) {
      const Ray r = camera.primary_ray(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
      if (r.direction.z >= 0.0f) continue;
      const float t = -r.origin.z / r.direction.z;
      const glm::vec3 p = r.origin + t * r.direction;
      if (t <= scene.camera.far && std::fabs(p.x) <= extent && std::fabs(p.y) <= extent) ++n;
    }
  return n;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Medians {
  double textured = 0.0, plain = 0.0;
  double share() const { return (textured - plain) / textured; }
};

Medians medians(const std::vector<Timing>& textured, const std::vector<Timing>& plain, double Timing::*field) {
  std::vector<double> t, p;
  for (const Timing& x : textured) t.push_back(x.*field);
  for (const Timing& x : plain) p.push_back(x.*field);
  return {median(t), median(p)};
}

// One benchmark per method: each iteration renders both scenes (a fresh
// renderer each time: no kept buffers), alternating which goes first.
void BM_TextureShare(benchmark::State& state, Method method, Shading shading) {
  const Scenes& s = scenes(method, shading);
  render_timing(s.textured, s.geometry);  // opens and MIP-maps the texture once, outside the timing
  std::vector<Timing> textured, plain;
  for (auto _ : state) {
    const bool textured_first = textured.size() % 2 == 0;
    if (textured_first) textured.push_back(render_timing(s.textured, s.geometry));
    plain.push_back(render_timing(s.plain, s.geometry));
    if (!textured_first) textured.push_back(render_timing(s.textured, s.geometry));
    state.SetIterationTime(textured.back().wall);
  }
  const Medians wall = medians(textured, plain, &Timing::wall), cpu = medians(textured, plain, &Timing::cpu);
  const double lookups = static_cast<double>(floor_lookups(s.textured));
  const double lookup_ns = (cpu.textured - cpu.plain) / lookups * 1e9;  // CPU time per lookup, all threads
  state.counters["textured_ms"] = wall.textured * 1e3;
  state.counters["plain_ms"] = wall.plain * 1e3;
  state.counters["texture_share_pct"] = 100.0 * wall.share();
  state.counters["cpu_share_pct"] = 100.0 * cpu.share();
  state.counters["lookup_cpu_ns"] = lookup_ns;
  std::printf("%s %s 1920x1080, medians of %zu: wall textured %.1f ms, plain %.1f ms: texture share %.1f %%; "
              "CPU textured %.1f ms, plain %.1f ms: share %.1f %% (target <= 25 %%); %.0f lookups, %.0f ns CPU each\n",
              method_name(method), shading_name(shading), textured.size(), wall.textured * 1e3, wall.plain * 1e3,
              100.0 * wall.share(), cpu.textured * 1e3, cpu.plain * 1e3, 100.0 * cpu.share(), lookups, lookup_ns);
}

// One thread's lookups of the floor's texture along a row of footprints
// from near (2 texels) to far (a 1 x 64 texel sliver): the cost of one
// filtered lookup, for the figures above.
void BM_Lookup(benchmark::State& state) {
  const Scenes& s = scenes(Method::raster, Shading::gouraud);
  const MaterialTextures textures(s.textured);
  const float texel = 1.0f / 256.0f;
  std::size_t i = 0;
  for (auto _ : state) {
    const float k = static_cast<float>(i % 1024) / 1024.0f;
    const TextureFootprint f{{0.37f + 3.1f * k, 0.21f + 7.3f * k}, {2.0f * texel, 0.0f}, {0.0f, (2.0f + 62.0f * k) * texel}};
    benchmark::DoNotOptimize(textures.kd_factor(0, f));
    ++i;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(i));
}
BENCHMARK(BM_Lookup);

BENCHMARK_CAPTURE(BM_TextureShare, raster_gouraud, Method::raster, Shading::gouraud)
    ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(7);
BENCHMARK_CAPTURE(BM_TextureShare, raster_phong, Method::raster, Shading::phong)
    ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(7);
BENCHMARK_CAPTURE(BM_TextureShare, raytrace, Method::raytrace, Shading::gouraud)
    ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
}  // namespace illum

BENCHMARK_MAIN();
