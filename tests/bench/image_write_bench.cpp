// Writing a 1920x1080 render (issue 17): time and file size for each EXR
// compression through OpenEXR's thread pool, PNG at each zlib level through
// libpng, and the same files through the OpenImageIO module (the other
// design the issue names: every format behind one lazily loaded module).
// The image is the built-in default scene, ray traced at 1920x1080.
//
//   image_write_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// Counters: bytes (file size), cpu_ms_per_write (all threads of the
// process), MB_per_s (of the 16-byte-per-pixel image, over wall time).
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <string>

#include <sys/resource.h>
#include <unistd.h>

#include "core/image/image.h"
#include "core/image/oiio_module.h"
#include "core/image/png_file.h"
#include "core/image/image_codec.h"
#include "core/render/session.h"
#include "core/scene/default_scene.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

const Image& bench_image() {
  static const Image image = [] {
    Session session(make_default_scene());
    RenderOverrides overrides;
    overrides.method = Method::raytrace;
    overrides.width = 1920;
    overrides.height = 1080;
    Progress progress;
    session.geometry(&progress);
    Image rendered = session.render(overrides, progress);
    for (glm::vec4& p : rendered.pixels) p.a = 1.0f;  // as `illum render` writes it
    return rendered;
  }();
  return image;
}

fs::path bench_file(const std::string& name) {
  return fs::temp_directory_path() / ("illum_image_write_bench_" + std::to_string(::getpid()) + "_" + name);
}

void report(benchmark::State& state, const fs::path& path) {
  state.counters["bytes"] = static_cast<double>(fs::file_size(path));
  state.counters["MB_per_s"] = benchmark::Counter(
      static_cast<double>(bench_image().pixels.size() * sizeof(glm::vec4)) / 1e6, benchmark::Counter::kIsRate);
  fs::remove(path);
}

// CPU seconds of the whole process (every thread: OpenEXR's pool, our
// workers). On a shared, loaded machine wall time says little; the work done
// is what the choice of compression changes.
double process_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * t.tv_usec; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// Runs `write` once per iteration, then records the file's size, the
// process CPU time per write and the rate over wall time.
template <class Write>
void measure(benchmark::State& state, const fs::path& path, Write write) {
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) write();
  state.counters["cpu_ms_per_write"] =
      1e3 * (process_cpu_seconds() - cpu0) / static_cast<double>(state.iterations());
  report(state, path);
}


void BM_WriteExr(benchmark::State& state, ExrCompression compression, bool half) {
  const Image& image = bench_image();
  ImageWriteOptions options;
  options.exr_compression = compression;
  options.exr_half = half;
  const fs::path path = bench_file("a.exr");
  measure(state, path, [&] { write_image(path, image, options); });
}

void BM_WritePng(benchmark::State& state) {
  const Image& image = bench_image();
  ImageWriteOptions options;
  options.png_zlib_level = static_cast<int>(state.range(0));
  const fs::path path = bench_file("a.png");
  measure(state, path, [&] { write_image(path, image, options); });
}

// The OpenImageIO design: the same pixels through the module (OpenImageIO's
// own EXR writer, ZIP, one thread; its PNG writer at its default level).
void BM_WriteThroughOiioModule(benchmark::State& state, const char* extension) {
  const Image& image = bench_image();
  const fs::path path = bench_file(std::string("a") + extension);
  const bool floats = std::string(extension) == ".exr";
  std::vector<std::uint16_t> samples;
  if (!floats) samples = encode_samples16(image, PngEncoding::srgb);
  EncodedPixels pixels{image.width, image.height, 4, floats, false,
                       floats ? static_cast<const void*>(image.pixels.data()) : samples.data(), {}};
  ImageCodec& codec = oiio_codec(path.string(), "benchmark");
  measure(state, path, [&] {
    if (!floats) samples = encode_samples16(image, PngEncoding::srgb);  // part of the write in both designs
    const std::string why = codec.write(path.string(), pixels);
    if (!why.empty()) state.SkipWithError(why.c_str());
  });
}

// Loading the module itself, in a fresh process (the dlopen cost a CLI
// render would pay in that design): measured by the whole-process script;
// here only the first-call time within this process is reported.
void BM_OiioModuleFirstLoad(benchmark::State& state) {
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    oiio_codec("module", "benchmark");
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
}

BENCHMARK(BM_OiioModuleFirstLoad)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteExr, none, ExrCompression::none, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteExr, zip, ExrCompression::zip, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteExr, zips, ExrCompression::zips, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteExr, piz, ExrCompression::piz, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteExr, dwaa, ExrCompression::dwaa, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteExr, zip_half, ExrCompression::zip, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteExr, piz_half, ExrCompression::piz, true)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WritePng)->ArgName("zlib_level")->DenseRange(1, 6)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteThroughOiioModule, exr, ".exr")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteThroughOiioModule, png, ".png")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace illum

BENCHMARK_MAIN();
