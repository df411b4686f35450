#include "core/image/exr_file.h"

#include <exception>
#include <mutex>
#include <vector>

#include <Imath/half.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>

#include "core/util/error.h"
#include "core/util/memory_limit.h"
#include "core/util/parallel.h"

namespace illum {
namespace {

Imf::Compression exr_compression(ExrCompression c) {
  switch (c) {
    case ExrCompression::none: return Imf::NO_COMPRESSION;
    case ExrCompression::rle: return Imf::RLE_COMPRESSION;
    case ExrCompression::zips: return Imf::ZIPS_COMPRESSION;
    case ExrCompression::zip: return Imf::ZIP_COMPRESSION;
    case ExrCompression::piz: return Imf::PIZ_COMPRESSION;
    case ExrCompression::dwaa: return Imf::DWAA_COMPRESSION;
    case ExrCompression::dwab: return Imf::DWAB_COMPRESSION;
  }
  return Imf::ZIP_COMPRESSION;
}

// OpenEXR compresses blocks of scanlines independently, one per worker of
// its global thread pool; the file is the same for any number of workers.
// The pool is OpenEXR's own (the one piece of parallelism not going through
// core/util/parallel.h), sized once to all cores.
void start_exr_threads() {
  static std::once_flag once;
  std::call_once(once, [] { Imf::setGlobalThreadCount(resolve_thread_count(0)); });
}

// A window puts the image at (x, y) in a full_width x full_height display
// window (a tile of a larger render); otherwise both windows are the image.
Imf::Header exr_windows(const Image& image, const ImageWriteOptions& options) {
  if (!options.window) return Imf::Header(image.width, image.height);
  const ImageWriteOptions::Window& w = *options.window;
  const Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(w.full_width - 1, w.full_height - 1));
  const Imath::Box2i data(Imath::V2i(w.x, w.y), Imath::V2i(w.x + image.width - 1, w.y + image.height - 1));
  return Imf::Header(display, data);
}

Imf::Header exr_header(const Image& image, const ImageWriteOptions& options) {
  Imf::Header header = exr_windows(image, options);
  header.compression() = exr_compression(options.exr_compression);
  const Imf::PixelType type = options.exr_half ? Imf::HALF : Imf::FLOAT;
  for (const char* name : {"R", "G", "B", "A"}) header.channels().insert(name, Imf::Channel(type));
  for (const ImageWriteOptions::Layer& layer : options.layers)
    for (const std::string& channel : layer.channels)
      header.channels().insert(layer.name + "." + channel, Imf::Channel(Imf::FLOAT));
  header.insert("illum:encoding", Imf::StringAttribute("linear"));
  header.insert("oiio:ColorSpace", Imf::StringAttribute("linear"));
  header.insert("Software", Imf::StringAttribute("Illum"));
  for (const auto& [name, value] : options.attributes) header.insert(name, Imf::StringAttribute(value));
  return header;
}

// Halves for a half file: OpenEXR converts pixel types when reading, not
// when writing.
std::vector<Imath::half> half_pixels(const Image& image) {
  const std::size_t width = static_cast<std::size_t>(image.width);
  std::vector<Imath::half> halves(image.pixels.size() * 4);
  Progress progress;
  parallel_for(static_cast<std::size_t>(image.height), 0, progress, [&](std::size_t y) {
    for (std::size_t i = y * width; i < (y + 1) * width; ++i)
      for (int c = 0; c < 4; ++c) halves[i * 4 + c] = Imath::half(image.pixels[i][c]);
  });
  return halves;
}

// Slices of interleaved RGBA at `pixels` (the image's own floats, or its
// halves). OpenEXR addresses pixels by their data-window coordinates, hence
// the offset base.
Imf::FrameBuffer exr_frame_buffer(const void* pixels, Imf::PixelType type, int width,
                                  const Imath::Box2i& data_window) {
  Imf::FrameBuffer frame;
  const std::ptrdiff_t sample = type == Imf::HALF ? sizeof(Imath::half) : sizeof(float);
  const std::ptrdiff_t x_stride = 4 * sample;
  const std::ptrdiff_t y_stride = x_stride * width;
  char* base = static_cast<char*>(const_cast<void*>(pixels)) - data_window.min.x * x_stride -
               data_window.min.y * y_stride;
  const char* names[] = {"R", "G", "B", "A"};
  for (int c = 0; c < 4; ++c) frame.insert(names[c], Imf::Slice(type, base + c * sample, x_stride, y_stride));
  return frame;
}

// The layers' slices, interleaved floats of their own channel count each.
void insert_layer_slices(const ImageWriteOptions& options, int width, const Imath::Box2i& data_window,
                         Imf::FrameBuffer& frame) {
  for (const ImageWriteOptions::Layer& layer : options.layers) {
    const std::ptrdiff_t x_stride = static_cast<std::ptrdiff_t>(layer.channels.size() * sizeof(float));
    const std::ptrdiff_t y_stride = x_stride * width;
    char* base = reinterpret_cast<char*>(const_cast<float*>(layer.values)) - data_window.min.x * x_stride -
                 data_window.min.y * y_stride;
    for (std::size_t c = 0; c < layer.channels.size(); ++c)
      frame.insert(layer.name + "." + layer.channels[c],
                   Imf::Slice(Imf::FLOAT, base + static_cast<std::ptrdiff_t>(c * sizeof(float)), x_stride, y_stride));
  }
}

}  // namespace

void write_exr_file(const std::filesystem::path& file, const std::string& subject, const Image& image,
                    const ImageWriteOptions& options) {
  start_exr_threads();
  try {
    const Imf::Header header = exr_header(image, options);
    Imf::OutputFile out(file.c_str(), header, Imf::globalThreadCount());
    std::vector<Imath::half> halves;
    if (options.exr_half) {
      check_memory(image.pixels.size(), 4 * sizeof(Imath::half), subject, "the image's half floats");
      halves = half_pixels(image);
    }
    const void* pixels = options.exr_half ? static_cast<const void*>(halves.data()) : image.pixels.data();
    const Imf::PixelType type = options.exr_half ? Imf::HALF : Imf::FLOAT;
    Imf::FrameBuffer frame = exr_frame_buffer(pixels, type, image.width, header.dataWindow());
    insert_layer_slices(options, image.width, header.dataWindow(), frame);
    out.setFrameBuffer(frame);
    out.writePixels(image.height);
  } catch (const std::exception& e) {
    throw Error(Status::io_error, subject, std::string("cannot write: ") + e.what());
  }
}

}  // namespace illum
