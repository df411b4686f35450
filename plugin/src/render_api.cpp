// Rendering into the caller's buffer, and writing images.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "abi_support.h"
#include "core/base/render_passes.h"
#include "core/image/image.h"
#include "core/radiosity/radiosity_renderer.h"
#include "desc_convert.h"

using namespace illum;
using namespace illum::abi;

static_assert(sizeof(glm::vec4) == 4 * sizeof(float), "pixels are copied as RGBA floats");

namespace {

// A radiosity solve that stopped at max_iterations: the result is written,
// the status says so and the last error carries the warning (illum.h,
// ILLUM_STATUS_NOT_CONVERGED). Only radiosity's result can be incomplete;
// other renderers' warnings are notes on a complete image.
void report_not_converged(const Session& session) {
  const std::string warning = session.last_warning();
  if (warning.rfind(RadiosityRenderer::kNotConverged, 0) == 0) throw AbiError(ILLUM_STATUS_NOT_CONVERGED, warning);
}

// The caller's cancel flag is a plain volatile int that any thread may set;
// Progress polls a std::atomic. This thread copies the one into the other
// every millisecond, well inside the 100 ms a cancel may take.
class CancelWatch {
 public:
  explicit CancelWatch(const volatile int32_t* flag) : flag_(flag) {
    if (!flag_) return;
    mirror_.store(*flag_ != 0 ? 1 : 0);
    thread_ = std::thread([this] {
      std::unique_lock lock(mutex_);
      while (!done_) {
        if (*flag_ != 0) mirror_.store(1);
        wake_.wait_for(lock, std::chrono::milliseconds(1));
      }
    });
  }
  ~CancelWatch() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  CancelWatch(const CancelWatch&) = delete;
  CancelWatch& operator=(const CancelWatch&) = delete;

  const std::atomic<int>* flag() const { return flag_ ? &mirror_ : nullptr; }

 private:
  const volatile int32_t* flag_;
  std::atomic<int> mirror_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread thread_;
};

RenderOverrides overrides_from(const IllumRenderOptions& o) {
  RenderOverrides r;
  r.method = method_from(o.method, "options.method", true);
  r.model = model_from(o.model, "options.model", true);
  r.shading = shading_from(o.shading, "options.shading", true);
  if (o.samples != 0) r.samples = checked_int(o.samples, "options.samples");
  if (o.threads != 0) r.threads = checked_int(o.threads, "options.threads");
  if (o.width != 0) r.width = checked_int(o.width, "options.width");
  if (o.height != 0) r.height = checked_int(o.height, "options.height");
  if (o.region_width != 0 || o.region_height != 0)
    r.region = PixelRegion{checked_int(o.region_x, "options.region_x"), checked_int(o.region_y, "options.region_y"),
                           checked_int(o.region_width, "options.region_width"),
                           checked_int(o.region_height, "options.region_height")};
  return r;
}

// The caller's pass buffers, checked (each pass once, known, of the
// method: the Session checks that) as the RenderOverrides' PassSet.
PassSet pass_set_from(const IllumPassBuffer* passes, std::uint32_t count) {
  PassSet set;
  if (count > 0) require_pointer(passes, "passes");
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::string name = "passes[" + std::to_string(i) + "]";
    check_desc(&passes[i], "IllumPassBuffer", name.c_str(), "illum_init_pass_buffer");
    if (passes[i].pass < 0 || passes[i].pass >= static_cast<std::int32_t>(kPassCount))
      throw Error(Status::invalid_argument, name + ".pass",
                  std::to_string(passes[i].pass) + " is not an IllumPass (0 to " + std::to_string(kPassCount - 1) + ")");
    const Pass pass = static_cast<Pass>(passes[i].pass);
    if (set.contains(pass)) throw Error(Status::invalid_argument, name + ".pass", std::string(pass_name(pass)) + " is asked for twice");
    set.insert(pass);
  }
  return set;
}

// Each pass buffer holds width x height x channels floats.
void check_pass_buffers(const IllumPassBuffer* passes, std::uint32_t count, std::size_t pixels) {
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::string name = "passes[" + std::to_string(i) + "]";
    const Pass pass = static_cast<Pass>(passes[i].pass);
    const std::size_t needed = pixels * static_cast<std::size_t>(pass_channels(pass));
    require_pointer(passes[i].values, (name + ".values").c_str());
    if (passes[i].float_count < needed)
      throw Error(Status::invalid_argument, name + ".float_count",
                  std::to_string(passes[i].float_count) + " floats is too short for the " + pass_name(pass) +
                      " pass (" + std::to_string(needed) + " floats)");
  }
}

// `values` (rows top-down, `row_floats` per row) into `out` in the caller's
// row order.
void copy_rows(const float* values, std::size_t height, std::size_t row_floats, bool bottom_up, float* out) {
  for (std::size_t y = 0; y < height; ++y) {
    const std::size_t source_row = bottom_up ? height - 1 - y : y;
    std::memcpy(out + y * row_floats, values + source_row * row_floats, row_floats * sizeof(float));
  }
}

IllumStatus render_with_buffers(const char* function, IllumScene scene, const IllumRenderOptions* options,
                                float* rgba, size_t float_count, const IllumPassBuffer* passes,
                                std::uint32_t pass_count);

}  // namespace

extern "C" {

ILLUM_API void illum_init_render_options(IllumRenderOptions* options) {
  if (!start_desc(options)) return;
  options->row_order = ILLUM_ROWS_TOP_DOWN;
  options->method = ILLUM_METHOD_DEFAULT;
  options->model = ILLUM_MODEL_DEFAULT;
  options->shading = ILLUM_SHADING_DEFAULT;
}

ILLUM_API IllumStatus illum_render_image(IllumScene scene, const IllumRenderOptions* options, float* rgba,
                                         size_t float_count) {
  return render_with_buffers("illum_render_image", scene, options, rgba, float_count, nullptr, 0);
}

ILLUM_API IllumStatus illum_render_passes(IllumScene scene, const IllumRenderOptions* options, float* rgba,
                                          size_t float_count, const IllumPassBuffer* passes, uint32_t pass_count) {
  return render_with_buffers("illum_render_passes", scene, options, rgba, float_count, passes, pass_count);
}

ILLUM_API void illum_init_pass_buffer(IllumPassBuffer* buffer) { start_desc(buffer); }

ILLUM_API IllumStatus illum_get_pass_info(int32_t pass, IllumPassInfo* info) {
  return guarded("illum_get_pass_info", [&] {
    check_desc(info, "IllumPassInfo", "info", "sizeof(IllumPassInfo) in struct_size");
    if (pass < 0 || pass >= static_cast<std::int32_t>(kPassCount))
      throw Error(Status::invalid_argument, "pass",
                  std::to_string(pass) + " is not an IllumPass (0 to " + std::to_string(kPassCount - 1) + ")");
    const Pass p = static_cast<Pass>(pass);
    info->channels = static_cast<std::uint32_t>(pass_channels(p));
    info->name = pass_name(p);
    info->methods = 0;
    for (Method m : {Method::raster, Method::raytrace, Method::radiosity})
      if (method_passes(m).contains(p)) info->methods |= 1u << static_cast<unsigned>(m);
  });
}

}  // extern "C"

namespace {

IllumStatus render_with_buffers(const char* function, IllumScene scene, const IllumRenderOptions* options,
                                float* rgba, size_t float_count, const IllumPassBuffer* passes,
                                std::uint32_t pass_count) {
  return guarded(function, [&] {
    IllumRenderOptions defaults;
    illum_init_render_options(&defaults);
    if (options) check_desc(options, "IllumRenderOptions", "options", "illum_init_render_options");
    const IllumRenderOptions& o = options ? *options : defaults;
    if (o.row_order != ILLUM_ROWS_TOP_DOWN && o.row_order != ILLUM_ROWS_BOTTOM_UP)
      throw Error(Status::invalid_argument, "options.row_order",
                  std::to_string(o.row_order) + " is not one of 0 (top-down), 1 (bottom-up)");
    RenderOverrides overrides = overrides_from(o);
    overrides.passes = pass_set_from(passes, pass_count);

    const std::shared_ptr<IllumSceneObject> object = find_scene(scene);
    CancelWatch watch(o.cancel_flag);
    Progress::Callback callback;
    if (o.progress) {
      const IllumProgressFn fn = o.progress;
      void* user = o.user_data;
      callback = [fn, user](double fraction) { return fn(user, static_cast<float>(fraction)) == 0; };
    }
    Progress progress(callback, watch.flag());
    // The image's size (a render region's, the options' or the scene's) is
    // known once the Session holds the scene: the buffer is checked then.
    std::size_t width = 0, height = 0;
    const auto check_buffer = [&](int w, int h) {
      width = static_cast<std::size_t>(w);
      height = static_cast<std::size_t>(h);
      const std::size_t needed = width * height * 4;
      require_pointer(rgba, "rgba");
      if (float_count < needed)
        throw Error(Status::invalid_argument, "float_count",
                    std::to_string(float_count) + " floats is too short for a " + std::to_string(width) + " x " +
                        std::to_string(height) + " RGBA image (" + std::to_string(needed) + " floats)");
      check_pass_buffers(passes, pass_count, width * height);
    };
    const RenderResult result = object->session.render_with_passes(overrides, progress, check_buffer);
    const Image& image = result.image;
    if (static_cast<std::size_t>(image.width) != width || static_cast<std::size_t>(image.height) != height)
      throw Error(Status::internal, "illum_render_image",
                  "the renderer returned " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                      " pixels instead of " + std::to_string(width) + " x " + std::to_string(height));

    const bool bottom_up = o.row_order == ILLUM_ROWS_BOTTOM_UP;
    copy_rows(&image.pixels[0][0], height, width * 4, bottom_up, rgba);
    for (std::uint32_t i = 0; i < pass_count; ++i) {
      const Pass pass = static_cast<Pass>(passes[i].pass);
      const PassBuffer* buffer = result.passes.find(pass);
      if (!buffer) throw Error(Status::internal, function, std::string("the ") + pass_name(pass) + " pass was not made");
      copy_rows(buffer->values.data(), height, width * static_cast<std::size_t>(pass_channels(pass)), bottom_up,
                passes[i].values);
    }
    report_not_converged(object->session);
  });
}

}  // namespace

extern "C" {

ILLUM_API IllumStatus illum_get_vertex_radiosity(IllumScene scene, uint32_t mesh_index, float* rgb,
                                                 size_t float_count) {
  return guarded("illum_get_vertex_radiosity", [&] {
    const std::shared_ptr<IllumSceneObject> object = find_scene(scene);
    const auto check_buffer = [&](std::size_t vertices) {
      const std::size_t needed = 3 * vertices;
      require_pointer(rgb, "rgb");
      if (float_count < needed)
        throw Error(Status::invalid_argument, "float_count",
                    std::to_string(float_count) + " floats is too short for " + std::to_string(vertices) +
                        " vertices (" + std::to_string(needed) + " floats)");
    };
    Progress progress;
    const std::vector<Rgb> brightness = object->session.vertex_radiosity(mesh_index, progress, check_buffer);
    static_assert(sizeof(Rgb) == 3 * sizeof(float), "brightness is copied as RGB floats");
    std::memcpy(rgb, brightness.data(), brightness.size() * sizeof(Rgb));
    report_not_converged(object->session);
  });
}

ILLUM_API IllumStatus illum_write_image(const char* path, const float* rgba, uint32_t width, uint32_t height,
                                        int32_t png_encoding) {
  return guarded("illum_write_image", [&] {
    require_pointer(path, "path");
    require_pointer(rgba, "rgba");
    if (width == 0 || height == 0)
      throw Error(Status::invalid_argument, "width, height",
                  std::to_string(width) + " x " + std::to_string(height) + " is empty");
    if (png_encoding != ILLUM_PNG_SRGB && png_encoding != ILLUM_PNG_LINEAR)
      throw Error(Status::invalid_argument, "png_encoding",
                  std::to_string(png_encoding) + " is not one of 0 (sRGB), 1 (linear)");
    Image image(checked_int(width, "width"), checked_int(height, "height"));
    std::memcpy(image.pixels.data(), rgba, image.pixels.size() * sizeof(glm::vec4));
    ImageWriteOptions options;
    options.png_encoding = png_encoding == ILLUM_PNG_LINEAR ? PngEncoding::linear : PngEncoding::srgb;
    write_image(path, image, options);
  });
}

}  // extern "C"
