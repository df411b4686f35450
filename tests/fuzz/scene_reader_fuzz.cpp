// Fuzzes the scene-file reader: any byte string must either parse into a
// scene that passes validation or throw illum::Error; nothing else (no crash,
// no other exception, no unbounded allocation: the memory cap is lowered).
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string_view>

#include "core/scene/scene_io.h"
#include "core/util/error.h"
#include "core/util/memory_limit.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool init = [] {
    illum::set_memory_limit_bytes(256ull << 20);
    return true;
  }();
  (void)init;
  // Buffers resolve inside the corpus-free temp folder, which holds no files:
  // uris can only fail (missing, or escaping the folder).
  static const std::filesystem::path base = std::filesystem::temp_directory_path() / "illum-fuzz-empty";
  std::filesystem::create_directories(base);
  try {
    const illum::Scene scene =
        illum::parse_scene(std::string_view(reinterpret_cast<const char*>(data), size), base, "fuzz.json");
    illum::validate_scene(scene);
  } catch (const illum::Error&) {
  }
  return 0;
}
