#pragma once
// Loads the OpenImageIO module (image_codec.h) on first use.
#include <string>

#include "core/image/image_codec.h"
#include "core/image/texture_backend.h"

namespace illum {

// The module's file name.
inline constexpr const char* oiio_module_file = "libillum_image_oiio.so";

// The loaded codec. Looks, in order, at $ILLUM_IMAGE_MODULE (a full path),
// beside the binary holding this code (the illum CLI or libillum.so), in
// ../lib/ from there (the Blender add-on's bin/ and lib/), and in the build
// tree it was built in. Loaded once per process and never unloaded. Throws
// Error(io_error, subject, ...) naming `purpose` and every place looked in
// when it cannot be loaded.
ImageCodec& oiio_codec(const std::string& subject, const std::string& purpose);

// The module's texture lookups (OpenImageIO's TextureSystem), loaded the same
// way on first use; the same errors.
TextureBackend& oiio_textures(const std::string& subject, const std::string& purpose);

}  // namespace illum
