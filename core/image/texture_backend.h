#pragma once
// The boundary between core and the OpenImageIO module's texture lookups
// (OpenImageIO's TextureSystem inside libillum_image_oiio.so, see
// image_codec.h for why OpenImageIO lives in a module). core/texture is the
// one user; renderers see core/texture/material_textures.h, never this.
//
// Plain C++ between two sides built by the same compiler; nothing throws
// across it (open returns its reason in `error`).
#include <string>

namespace illum {

// One filtered lookup. (s, t) are OpenImageIO's texture coordinates: s to the
// right, t DOWN from the image's top-left corner (the caller turns a
// Blender/OpenGL v into t = 1 - v); the derivatives are the footprint's two
// axes in (s, t) per pixel (or per sample) step in x and y.
struct TextureQuery {
  float s = 0.0f, t = 0.0f;
  float dsdx = 0.0f, dtdx = 0.0f, dsdy = 0.0f, dtdy = 0.0f;
  enum class Wrap { repeat, clamp, mirror };
  Wrap wrap = Wrap::repeat;
};

class TextureBackend {
 public:
  // An opened texture; valid for the rest of the process.
  struct Texture;
  virtual ~TextureBackend() = default;
  // Opens `file` as a MIP-mapped texture, decoding sRGB to linear first when
  // `srgb` (so that the MIP levels and the filter average linear values).
  // Returns the texture, or null with `error` saying why (the file cannot be
  // decoded, ...). Opening the same file with the same `srgb` again, while it
  // has not changed on disk, returns the same texture without decoding it
  // again. Thread-safe.
  virtual const Texture* open(const std::string& file, bool srgb, std::string& error) = 0;
  // The filtered RGB value (grey images give their one channel in all
  // three; alpha is ignored). Thread-safe.
  virtual void lookup(const Texture* texture, const TextureQuery& query, float rgb[3]) = 0;
  // The image's mean RGB (of the linear values) and its size in texels.
  virtual void mean(const Texture* texture, float rgb[3]) = 0;
  virtual void size(const Texture* texture, int& width, int& height) = 0;
};

// The module's texture entry; bump the suffix when TextureBackend changes.
#define ILLUM_TEXTURE_BACKEND_ENTRY "illum_texture_backend_v1"
using TextureBackendEntry = TextureBackend* (*)();

}  // namespace illum
