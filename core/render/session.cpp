#include "core/render/session.h"

#include <algorithm>
#include <string>
#include <utility>

#include "core/geometry/scene_geometry.h"
#include "core/scene/scene_io.h"
#include "core/util/error.h"

#include "core/radiosity/radiosity_renderer.h"
#include "core/raster/raster_renderer.h"
#include "core/raytrace/ray_tracer.h"

namespace illum {
namespace {

std::unique_ptr<Renderer> make_renderer(Method method) {
  switch (method) {
    case Method::raster: return std::make_unique<RasterRenderer>();
    case Method::raytrace: return std::make_unique<RayTracer>();
    case Method::radiosity: return std::make_unique<RadiosityRenderer>();
  }
  throw Error(Status::invalid_argument, "render.method", "unknown method");
}

std::string index_path(const char* array, std::size_t index) {
  return std::string(array) + "[" + std::to_string(index) + "]";
}

void check_index(std::size_t index, std::size_t size, const char* array) {
  if (index >= size)
    throw Error(Status::invalid_argument, index_path(array, index),
                "no such item (there are " + std::to_string(size) + ")");
}

// The render region's pixels of a full-size image whose other pixels may be
// unset (the renderers render only the tiles the region needs).
Image crop_to_region(const Image& full, const PixelRegion& r) {
  Image out(r.width, r.height, Image::Uninitialized{});
  for (int y = 0; y < r.height; ++y)
    std::copy_n(&full.at(r.x, r.y + y), r.width, &out.at(0, y));
  return out;
}

}  // namespace

void apply_overrides(const RenderOverrides& o, Camera& camera, RenderSettings& r) {
  if (o.method) r.method = *o.method;
  if (o.model) r.model = *o.model;
  if (o.shading) r.shading = *o.shading;
  if (o.samples) {
    if (*o.samples < 1) throw Error(Status::invalid_argument, "samples", "must be at least 1");
    r.samples = *o.samples;
  }
  if (o.threads) {
    if (*o.threads < 0) throw Error(Status::invalid_argument, "threads", "must be 0 (all cores) or more");
    r.threads = *o.threads;
  }
  if (o.width) {
    if (*o.width < 1) throw Error(Status::invalid_argument, "width", "must be at least 1");
    camera.width = *o.width;
  }
  if (o.height) {
    if (*o.height < 1) throw Error(Status::invalid_argument, "height", "must be at least 1");
    camera.height = *o.height;
  }
  if (o.region) r.region = *o.region;
  if (o.preview_divisor) {
    const int d = *o.preview_divisor;
    if (d < 1) throw Error(Status::invalid_argument, "preview_divisor", "must be at least 1");
    camera.width = (camera.width + d - 1) / d;
    camera.height = (camera.height + d - 1) / d;
    r.samples = 1;
  }
}

Session::Session(Scene scene) : scene_(std::move(scene)) {}
Session::~Session() = default;

Session::PendingEdit::PendingEdit(Session& session) : session_(session) { session_.edits_pending_.fetch_add(1); }

Session::PendingEdit::~PendingEdit() { session_.edits_pending_.fetch_sub(1); }

std::unique_lock<std::mutex> Session::lock_for_edit() {
  const PendingEdit pending(*this);
  return std::unique_lock(mutex_);
}

void Session::invalidate(SceneChange change) {
  if (has_change(change, SceneChange::geometry)) geometry_.reset();
  for (auto& r : renderers_)
    if (r) r->invalidate(change);
}

std::size_t Session::add_material(Material material) {
  const auto lock = lock_for_edit();
  scene_.materials.push_back(std::move(material));
  invalidate(SceneChange::materials);
  return scene_.materials.size() - 1;
}

std::size_t Session::add_light(Light light) {
  const auto lock = lock_for_edit();
  scene_.lights.push_back(std::move(light));
  invalidate(SceneChange::lights);
  return scene_.lights.size() - 1;
}

std::size_t Session::add_object(Object object) {
  const auto lock = lock_for_edit();
  objects_validated_ = false;
  scene_.objects.push_back(std::move(object));
  invalidate(SceneChange::geometry);
  return scene_.objects.size() - 1;
}

void Session::set_material(std::size_t index, Material material) {
  const auto lock = lock_for_edit();
  check_index(index, scene_.materials.size(), "materials");
  scene_.materials[index] = std::move(material);
  invalidate(SceneChange::materials);
}

void Session::set_light(std::size_t index, Light light) {
  const auto lock = lock_for_edit();
  check_index(index, scene_.lights.size(), "lights");
  scene_.lights[index] = std::move(light);
  invalidate(SceneChange::lights);
}

void Session::set_camera(const Camera& camera) {
  const auto lock = lock_for_edit();
  scene_.camera = camera;
  invalidate(SceneChange::camera);
}

void Session::set_ambient(Rgb ambient, Rgb background) {
  const auto lock = lock_for_edit();
  scene_.ambient = ambient;
  scene_.background = background;
  invalidate(SceneChange::lights);
}

void Session::set_render_settings(const RenderSettings& settings) {
  const auto lock = lock_for_edit();
  scene_.render = settings;
  invalidate(SceneChange::settings);  // geometry() notices a changed normal weighting itself
}

void Session::set_object_transform(std::size_t index, const glm::mat4& world_from_object) {
  const auto lock = lock_for_edit();
  check_index(index, scene_.objects.size(), "objects");
  objects_validated_ = false;
  glm::mat4& transform = scene_.objects[index].world_from_object;
  const glm::mat4 previous = transform;
  transform = world_from_object;
  if (geometry_) {
    // A transform the geometry refuses (a singular one) leaves the session
    // as it was: the edit is undone and the half-updated geometry dropped.
    try {
      update_object_transform(*geometry_, scene_, index);
    } catch (...) {
      transform = previous;
      geometry_.reset();
      for (auto& r : renderers_)
        if (r) r->invalidate(SceneChange::geometry);
      throw;
    }
  }
  for (auto& r : renderers_)
    if (r) r->invalidate(SceneChange::geometry);
}

void Session::set_object_mesh(std::size_t index, Object object) {
  const auto lock = lock_for_edit();
  check_index(index, scene_.objects.size(), "objects");
  objects_validated_ = false;
  scene_.objects[index] = std::move(object);
  invalidate(SceneChange::geometry);
}

void Session::replace_scene(Scene scene) {
  const auto lock = lock_for_edit();
  objects_validated_ = false;
  scene_ = std::move(scene);
  invalidate(SceneChange::geometry);
}

const SceneGeometry& Session::geometry(Progress* progress) {
  // The geometry depends on the normal weighting and, for GL_RESCALE_NORMAL
  // emulation only, on the camera; anything else leaves it valid.
  GeometryKey key{scene_.render.normal_weighting, geometry_depends_on_camera(scene_.render),
                  scene_.camera.world_from_camera};
  if (!key.camera_dependent) key.world_from_camera = glm::mat4(1.0f);
  if (geometry_ && !(geometry_key_ == key)) {
    geometry_.reset();
    for (auto& r : renderers_)
      if (r) r->invalidate(SceneChange::geometry);
  }
  if (!geometry_) {
    geometry_ = std::make_unique<SceneGeometry>(
        build_scene_geometry(scene_, scene_.render.normal_weighting, progress));
    geometry_key_ = key;
  }
  return *geometry_;
}

Renderer& Session::renderer_for(Method method) {
  auto& slot = renderers_[static_cast<int>(method)];
  if (!slot) slot = make_renderer(method);
  return *slot;
}

Image Session::render(const RenderOverrides& overrides, Progress& progress) {
  std::unique_lock lock(mutex_);
  progress.set_interrupt_flag(&edits_pending_);
  progress.check_cancelled();
  // The overrides apply to this render only: they are swapped into the scene
  // and back out, so the (possibly large) meshes are never copied.
  const Camera saved_camera = scene_.camera;
  const RenderSettings saved_render = scene_.render;
  struct Restore {
    Session& s;
    const Camera& camera;
    const RenderSettings& render;
    ~Restore() {
      s.scene_.camera = camera;
      s.scene_.render = render;
    }
  } restore{*this, saved_camera, saved_render};
  apply_overrides(overrides, scene_.camera, scene_.render);
  if (objects_validated_) {
    // Everything but the objects, whose meshes no edit since touched: the
    // same rules and messages on a copy without the (large) objects, so a
    // re-shade does not walk every triangle again.
    validate_scene(scene_without_objects(scene_));
  } else {
    validate_scene(scene_);
    objects_validated_ = true;
  }
  Renderer& renderer = renderer_for(scene_.render.method);
  progress.set_stage(0.0, 0.05);
  const SceneGeometry& g = geometry(&progress);
  progress.set_stage(0.05, 1.0);
  Image image = renderer.render(scene_, g, progress);
  last_warning_ = renderer.warning();
  if (scene_.render.region) return crop_to_region(image, *scene_.render.region);
  return image;
}

Image Session::render_progressive(const RenderOverrides& overrides, Progress& progress,
                                  const std::function<void(const Image&)>& on_preview, int preview_divisor) {
  RenderOverrides quick = overrides;
  quick.preview_divisor = preview_divisor;
  const Image preview = render(quick, progress);
  if (on_preview) on_preview(preview);
  // The lock is released in between: an edit that arrived during the
  // preview (and cancelled nothing, the preview being done) is applied
  // first, and the full image is then of the edited scene; one still
  // waiting when this render starts cancels it like any edit.
  return render(overrides, progress);
}

std::vector<Rgb> Session::vertex_radiosity(std::size_t object_index, Progress& progress) {
  std::unique_lock lock(mutex_);
  progress.set_interrupt_flag(&edits_pending_);
  check_index(object_index, scene_.objects.size(), "objects");
  validate_scene(scene_);
  auto& radiosity = static_cast<RadiosityRenderer&>(renderer_for(Method::radiosity));
  progress.set_stage(0.0, 0.05);
  const SceneGeometry& g = geometry(&progress);
  progress.set_stage(0.05, 1.0);
  radiosity.solve(scene_, g, progress);
  last_warning_ = radiosity.warning();
  return radiosity.vertex_radiosity(object_index);
}

std::string Session::last_warning() const { return last_warning_; }

Image render_scene(const Scene& scene, const RenderOverrides& overrides, Progress& progress) {
  Session session(scene);
  return session.render(overrides, progress);
}

}  // namespace illum
