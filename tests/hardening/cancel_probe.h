#pragma once
// Measures how long a render takes to stop once its cancel flag is set: the
// flag is set from another thread (as Blender's Esc and the C ABI's
// cancel_flag do) at a chosen delay after the render started, and the time
// until render_scene throws Error(cancelled) is the latency. The progress
// fraction last reported before the flag was set tells the stage it hit.
// Shared by tests/hardening (asserts a bound) and
// tests/bench/cancel_latency_bench.cpp (reports the figures).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/render/session.h"
#include "core/scene/default_scene.h"
#include "core/util/error.h"

namespace illum::hardening {

using Clock = std::chrono::steady_clock;

struct CancelProbe {
  double delay_s = 0.0;    // when the flag was set, after the start
  bool cancelled = false;  // false: the render finished before the flag was set
  double latency_s = 0.0;  // flag set -> Error(cancelled) thrown
  double fraction = 0.0;   // progress last reported before the flag
};

// The time an uncancelled render of `scene` takes.
inline double render_seconds(const Scene& scene) {
  Progress progress;
  const Clock::time_point t0 = Clock::now();
  render_scene(scene, {}, progress);
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

inline CancelProbe cancel_after(const Scene& scene, double delay_s) {
  std::atomic<int> flag{0};
  std::atomic<double> last_fraction{0.0};
  Progress progress(
      [&](double f) {
        last_fraction.store(f);
        return true;
      },
      &flag);
  CancelProbe probe;
  probe.delay_s = delay_s;
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  Clock::time_point set_at{};
  double fraction_at_set = 0.0;
  const Clock::time_point start = Clock::now();
  std::thread canceller([&] {
    std::unique_lock<std::mutex> lock(m);
    if (cv.wait_until(lock, start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(delay_s)),
                      [&] { return done; }))
      return;
    fraction_at_set = last_fraction.load();
    set_at = Clock::now();
    flag.store(1);
  });
  Clock::time_point stopped_at{};
  try {
    render_scene(scene, {}, progress);
  } catch (const Error& e) {
    stopped_at = Clock::now();
    if (e.status() != Status::cancelled) {
      {
        std::lock_guard<std::mutex> lock(m);
        done = true;
      }
      cv.notify_all();
      canceller.join();
      throw;
    }
  }
  {
    std::lock_guard<std::mutex> lock(m);
    done = true;
  }
  cv.notify_all();
  canceller.join();
  if (stopped_at != Clock::time_point{} && set_at != Clock::time_point{}) {
    probe.cancelled = true;
    probe.latency_s = std::chrono::duration<double>(stopped_at - set_at).count();
    probe.fraction = fraction_at_set;
  }
  return probe;
}

// The flag set from the progress callback as soon as the render reports a
// fraction >= `fraction` (the start of a stage, e.g. radiosity's lamps at 0.7,
// solve at 0.85, image at 0.95), for stages too short to hit by time.
inline CancelProbe cancel_at_fraction(const Scene& scene, double fraction) {
  std::atomic<int> flag{0};
  Clock::time_point set_at{};
  CancelProbe probe;
  Progress progress(
      [&](double f) {
        if (f >= fraction && flag.load() == 0) {
          probe.fraction = f;
          set_at = Clock::now();
          flag.store(1);
        }
        return true;
      },
      &flag);
  const Clock::time_point start = Clock::now();
  try {
    render_scene(scene, {}, progress);
  } catch (const Error& e) {
    if (e.status() != Status::cancelled) throw;
    if (set_at != Clock::time_point{}) {
      probe.cancelled = true;
      probe.latency_s = std::chrono::duration<double>(Clock::now() - set_at).count();
      probe.delay_s = std::chrono::duration<double>(set_at - start).count();
    }
  }
  return probe;
}

// Flag-setting delays spread over a render of `total_s` seconds, so that every
// stage longer than total_s / (count + 1) is hit at least once.
inline std::vector<double> probe_delays(double total_s, int count) {
  std::vector<double> d;
  d.push_back(0.0);  // before the first stage has begun
  for (int k = 1; k <= count; ++k) d.push_back(total_s * k / (count + 1));
  return d;
}

// A square grid of n x n quads in z = 0, [-2,2]^2, facing +Z: many small
// triangles, so that geometry, BVH build, tiles and radiosity patches all
// take measurable time.
inline Object grid_object(int n, std::uint32_t material, const std::string& name) {
  Object o;
  o.name = name;
  o.materials = {material};
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      o.mesh.positions.emplace_back(-2.0f + 4.0f * i / n, -2.0f + 4.0f * j / n, 0.0f);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      o.mesh.triangles.emplace_back(a, b, d);
      o.mesh.triangles.emplace_back(a, d, c);
    }
  return o;
}

// The scene each method is probed with: the default scene over a dense
// floor grid, a mirror for the ray tracer, a fine patch size for radiosity.
// `scale` grows the work (1 for tests, larger for the benchmark).
inline Scene probe_scene(Method method, int scale = 1) {
  Scene s = make_default_scene();
  s.render.method = method;
  s.render.threads = 2;
  s.camera.width = 160 * scale;
  s.camera.height = 120 * scale;
  Material mirror;
  mirror.name = "probe mirror";
  mirror.kd = Rgb(0.3f);
  mirror.ks = Rgb(0.3f);
  mirror.n = 20.0f;
  mirror.reflect = Rgb(method == Method::raytrace ? 0.5f : 0.0f);
  s.materials.push_back(mirror);
  Object grid = grid_object(method == Method::radiosity ? 24 * scale : 160 * scale,
                            static_cast<std::uint32_t>(s.materials.size() - 1), "probe grid");
  grid.world_from_object[3] = glm::vec4(0.0f, 0.0f, -0.01f, 1.0f);
  s.objects.push_back(grid);
  if (method == Method::raster) s.render.samples = 4;
  if (method == Method::radiosity) s.render.radiosity.max_patch_size = 0.25f / static_cast<float>(scale);
  return s;
}

}  // namespace illum::hardening
