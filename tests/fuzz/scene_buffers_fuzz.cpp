// Fuzzes the scene reader's binary buffers: the input is scene JSON, a NUL
// byte, then the bytes of a buffer file. The bytes after the NUL are written
// to <folder>/b.bin (and, after a second NUL, <folder>/c.bin) in a private
// temp folder, and the JSON is read as <folder>/scene.json, so uris,
// offsets, counts, sizes and the floats and indices inside the buffers are all
// under the fuzzer's control. Reading must give a valid scene or throw
// illum::Error; an accepted scene's world-space geometry is then built, which
// must not crash either. The memory cap is lowered so that no declared count
// can make the reader allocate much.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/geometry/scene_geometry.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"

namespace {

void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path folder = [] {
    illum::set_memory_limit_bytes(64ull << 20);
    const std::filesystem::path f =
        std::filesystem::temp_directory_path() / ("illum-fuzz-buffers-" + std::to_string(::getpid()));
    std::filesystem::create_directories(f);
    return f;
  }();
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const std::size_t split = all.find('\0');
  const std::string_view json = all.substr(0, split);
  std::string_view rest = split == std::string_view::npos ? std::string_view() : all.substr(split + 1);
  const std::size_t second = rest.find('\0');
  const std::string_view b = rest.substr(0, second);
  const std::string_view c = second == std::string_view::npos ? std::string_view() : rest.substr(second + 1);
  write_file(folder / "b.bin", b);
  write_file(folder / "c.bin", c);
  write_file(folder / "scene.json", json);
  try {
    const illum::Scene scene = illum::read_scene_file(folder / "scene.json");
    illum::validate_scene(scene);
    illum::build_scene_geometry(scene, scene.render.normal_weighting);
  } catch (const illum::Error&) {
  }
  return 0;
}
