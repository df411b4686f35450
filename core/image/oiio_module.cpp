#include "core/image/oiio_module.h"

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <vector>

#include <dlfcn.h>

#include "core/util/error.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

struct Loaded {
  ImageCodec* codec = nullptr;
  TextureBackend* textures = nullptr;  // null in a module without the entry
  std::string failure;  // every place tried and why, when codec is null
};

// The folder of the executable or shared library this function is in.
fs::path own_folder() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&own_folder), &info) == 0 || info.dli_fname == nullptr) return {};
  std::error_code ec;
  const fs::path self = fs::canonical(info.dli_fname, ec);
  return ec ? fs::path() : self.parent_path();
}

std::vector<fs::path> candidates() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("ILLUM_IMAGE_MODULE"); env != nullptr && *env != '\0') out.emplace_back(env);
  const fs::path here = own_folder();
  if (!here.empty()) {
    out.push_back(here / oiio_module_file);
    out.push_back(here.parent_path() / "lib" / oiio_module_file);
  }
#ifdef ILLUM_IMAGE_MODULE_BUILD_PATH
  out.emplace_back(ILLUM_IMAGE_MODULE_BUILD_PATH);
#endif
  return out;
}

Loaded load() {
  Loaded loaded;
  for (const fs::path& path : candidates()) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      loaded.failure += (loaded.failure.empty() ? "" : "; ") + path.string() + ": not found";
      continue;
    }
    // RTLD_LOCAL: OpenImageIO's symbols stay out of the global scope (inside
    // Blender, its own copy is already there).
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    const char* why = handle ? nullptr : dlerror();
    auto entry = handle ? reinterpret_cast<ImageCodecEntry>(dlsym(handle, ILLUM_IMAGE_CODEC_ENTRY)) : nullptr;
    if (entry != nullptr) {
      loaded.codec = entry();
      if (auto textures = reinterpret_cast<TextureBackendEntry>(dlsym(handle, ILLUM_TEXTURE_BACKEND_ENTRY)))
        loaded.textures = textures();
      return loaded;
    }
    loaded.failure += (loaded.failure.empty() ? "" : "; ") + path.string() + ": " +
                      (why ? why : "no " ILLUM_IMAGE_CODEC_ENTRY " in it");
  }
  return loaded;
}

// The module, loaded once per process and never unloaded.
const Loaded& module(const std::string& subject, const std::string& purpose) {
  static std::once_flag once;
  static Loaded loaded;
  std::call_once(once, [] { loaded = load(); });
  if (loaded.codec == nullptr)
    throw Error(Status::io_error, subject,
                "cannot " + purpose + ": the OpenImageIO module " + oiio_module_file +
                    " could not be loaded (" + loaded.failure + ")");
  return loaded;
}

}  // namespace

ImageCodec& oiio_codec(const std::string& subject, const std::string& purpose) {
  return *module(subject, purpose).codec;
}

TextureBackend& oiio_textures(const std::string& subject, const std::string& purpose) {
  const Loaded& loaded = module(subject, purpose);
  if (loaded.textures == nullptr)
    throw Error(Status::io_error, subject,
                "cannot " + purpose + ": the OpenImageIO module " + oiio_module_file + " has no " +
                    ILLUM_TEXTURE_BACKEND_ENTRY + " (an older build of it?)");
  return *loaded.textures;
}

}  // namespace illum
