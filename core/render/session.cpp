#include "core/render/session.h"

#include <algorithm>
#include <atomic>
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

// What `renderer` is given of the geometry: instances as they are when it
// draws them itself (issue 15), else the flattened copy.
const SceneGeometry& geometry_for(const Renderer& renderer, const SceneGeometry& geometry) {
  return renderer.draws_instances() ? geometry : geometry.flattened();
}

std::unique_ptr<Renderer> make_renderer(Method method) {
  switch (method) {
    case Method::raster: return std::make_unique<RasterRenderer>();
    case Method::raytrace: return std::make_unique<RayTracer>();
    case Method::radiosity: return std::make_unique<RadiosityRenderer>();
  }
  throw Error(Status::invalid_argument, "render.method", "unknown method");
}

// The hold innermost on this thread (of any session), the start of a chain
// through Hold::outer_.
thread_local const void* innermost_hold = nullptr;

// Called in a handler of `e`: a cancellation while edits wait for the lock
// was caused by them rather than (only) by the caller, and the remedy
// differs (render again for the edited scene), so the message says so.
[[noreturn]] void rethrow_naming_an_edit(const Error& e, const std::atomic<int>& edits_pending) {
  if (e.status() != Status::cancelled || edits_pending.load() == 0) throw;
  throw Error(Status::cancelled,
              "cancelled: an edit of the scene from another thread interrupted it (render again for the edited "
              "scene)");
}

// A copy of the scene without its objects, changed by `change`, validated:
// an edit of anything but the meshes checked without walking every triangle.
template <class Change>
void validate_without_objects(const Scene& scene, Change&& change) {
  Scene check = scene_without_objects(scene);
  change(check);
  validate_scene(check);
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

void check_item_index(std::size_t index, std::size_t size, const char* array) {
  if (index >= size)
    throw Error(Status::invalid_argument, std::string(array) + "[" + std::to_string(index) + "]",
                "is out of range (the scene has " + std::to_string(size) + " " + array + ")");
}

namespace {

// An override's value, refused below `least` naming it and what it means.
int checked_override(int value, int least, const char* name, const char* rule) {
  if (value < least) throw Error(Status::invalid_argument, name, rule);
  return value;
}

}  // namespace

void apply_overrides(const RenderOverrides& o, Camera& camera, RenderSettings& r) {
  if (o.method) r.method = *o.method;
  if (o.model) r.model = *o.model;
  if (o.shading) r.shading = *o.shading;
  if (o.samples) r.samples = checked_override(*o.samples, 1, "samples", "must be at least 1");
  if (o.threads) r.threads = checked_override(*o.threads, 0, "threads", "must be 0 (all cores) or more");
  if (o.width) camera.width = checked_override(*o.width, 1, "width", "must be at least 1");
  if (o.height) camera.height = checked_override(*o.height, 1, "height", "must be at least 1");
  if (o.region) r.region = *o.region;
  if (o.preview_divisor) {
    const int d = checked_override(*o.preview_divisor, 1, "preview_divisor", "must be at least 1");
    camera.width = (camera.width + d - 1) / d;
    camera.height = (camera.height + d - 1) / d;
    r.samples = 1;
  }
}

Session::Session(Scene scene) : Session(ValidScene(std::move(scene))) {}
Session::Session(ValidScene scene) : scene_(std::move(scene)) {}
Session::~Session() = default;

Session::Hold::Hold(Session& session, Access access) : session_(session), access_(access) {
  for (auto* h = static_cast<const Hold*>(innermost_hold); h; h = h->outer_) {
    if (&h->session_ != &session) continue;
    if (h->access_ == Access::render || access == Access::render)
      throw Error(Status::invalid_argument, "scene",
                  "is being rendered on this thread; it cannot be used from its own progress callback");
    return;  // nested in a read or edit of this session: that hold serves
  }
  if (access == Access::edit) {
    // Announced until the lock is ours: the render holding it stops at its
    // next cancellation check.
    session.edits_pending_.fetch_add(1);
    try {
      lock_ = std::unique_lock(session.mutex_);
    } catch (...) {
      session.edits_pending_.fetch_sub(1);
      throw;
    }
    session.edits_pending_.fetch_sub(1);
  } else {
    lock_ = std::unique_lock(session.mutex_);
    // Started now, a render would only be interrupted by the edits waiting
    // for the lock: they go first, and it renders the edited scene.
    if (access == Access::render) session.edited_.wait(lock_, [&] { return session.edits_pending_.load() == 0; });
  }
  outer_ = static_cast<const Hold*>(innermost_hold);
  innermost_hold = this;
}

Session::Hold::~Hold() {
  if (!lock_.owns_lock()) return;
  innermost_hold = outer_;
  lock_.unlock();
  if (access_ == Access::edit) session_.edited_.notify_all();
}

void Session::invalidate(SceneChange change) {
  if (has_change(change, SceneChange::geometry)) geometry_.reset();
  for (auto& r : renderers_)
    if (r) r->invalidate(change);
}

template <class Item>
std::size_t Session::append(std::vector<Item> Scene::*items, Item item, SceneChange change) {
  const Hold hold(*this, Access::edit);
  validate_without_objects(scene_, [&](Scene& s) { (s.*items).push_back(item); });
  (scene_.*items).push_back(std::move(item));
  invalidate(change);
  return (scene_.*items).size() - 1;
}

std::size_t Session::add_material(Material material) {
  return append(&Scene::materials, std::move(material), SceneChange::materials);
}

std::size_t Session::add_light(Light light) { return append(&Scene::lights, std::move(light), SceneChange::lights); }

std::size_t Session::add_object(Object object) {
  const Hold hold(*this, Access::edit);
  validate_object(object, scene_.objects.size(), scene_.materials);
  scene_.objects.push_back(std::move(object));
  invalidate(SceneChange::geometry);
  return scene_.objects.size() - 1;
}

std::size_t Session::add_shared_mesh(SharedMesh mesh) {
  const Hold hold(*this, Access::edit);
  validate_shared_mesh(mesh, scene_.meshes.size(), scene_.meshes);
  scene_.meshes.push_back(std::move(mesh));
  return scene_.meshes.size() - 1;  // nothing shows it until an instance does
}

std::size_t Session::add_objects(std::vector<Object> objects) {
  const Hold hold(*this, Access::edit);
  const std::size_t first = scene_.objects.size();
  for (std::size_t i = 0; i < objects.size(); ++i)
    validate_object(objects[i], first + i, scene_.materials, scene_.meshes);
  scene_.objects.insert(scene_.objects.end(), std::make_move_iterator(objects.begin()),
                        std::make_move_iterator(objects.end()));
  invalidate(SceneChange::geometry);
  return first;
}

void Session::set_material(std::size_t index, Material material) {
  const Hold hold(*this, Access::edit);
  check_item_index(index, scene_.materials.size(), "materials");
  Scene check = scene_without_objects(scene_);
  check.materials[index] = material;
  validate_scene(check);
  // A texture needs UVs on every object using the material.
  if (material.textured())
    for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
      const std::vector<std::uint32_t>& used = scene_.objects[i].materials;
      if (std::find(used.begin(), used.end(), index) != used.end())
        validate_object(scene_.objects[i], i, check.materials);
    }
  scene_.materials[index] = std::move(material);
  invalidate(SceneChange::materials);
}

void Session::set_light(std::size_t index, Light light) {
  const Hold hold(*this, Access::edit);
  check_item_index(index, scene_.lights.size(), "lights");
  validate_without_objects(scene_, [&](Scene& s) { s.lights[index] = light; });
  scene_.lights[index] = std::move(light);
  invalidate(SceneChange::lights);
}

void Session::set_camera(const Camera& camera) {
  const Hold hold(*this, Access::edit);
  validate_without_objects(scene_, [&](Scene& s) { s.camera = camera; });
  scene_.camera = camera;
  invalidate(SceneChange::camera);
}

void Session::set_ambient(Rgb ambient, Rgb background) {
  const Hold hold(*this, Access::edit);
  validate_without_objects(scene_, [&](Scene& s) {
    s.ambient = ambient;
    s.background = background;
  });
  scene_.ambient = ambient;
  scene_.background = background;
  invalidate(SceneChange::lights);
}

void Session::set_render_settings(const RenderSettings& settings) {
  const Hold hold(*this, Access::edit);
  validate_without_objects(scene_, [&](Scene& s) { s.render = settings; });
  scene_.render = settings;
  invalidate(SceneChange::settings);  // geometry() notices a changed normal weighting itself
}

void Session::adopt_overrides(const RenderOverrides& overrides) {
  const Hold hold(*this, Access::edit);
  if (!overrides.passes.empty())
    throw Error(Status::invalid_argument, "passes", "are chosen per render (render_with_passes), not kept");
  Scene check = scene_without_objects(scene_);
  apply_overrides(overrides, check.camera, check.render);
  validate_scene(check);
  scene_.camera = check.camera;
  scene_.render = check.render;
  invalidate(SceneChange::camera | SceneChange::settings);
}

void Session::set_object_transform(std::size_t index, const glm::mat4& world_from_object) {
  const Hold hold(*this, Access::edit);
  check_item_index(index, scene_.objects.size(), "objects");
  // The transform's checks without the mesh's: a moved object's mesh is
  // unchanged and was checked when it came.
  Object moved;
  moved.materials = scene_.objects[index].materials;
  moved.world_from_object = world_from_object;
  validate_object(moved, index, scene_.materials);
  glm::mat4& transform = scene_.objects[index].world_from_object;
  const glm::mat4 previous = transform;
  transform = world_from_object;
  if (geometry_) {
    // A transform the geometry refuses leaves the session as it was: the
    // edit is undone and the half-updated geometry dropped.
    try {
      update_object_transform(*geometry_, scene_, index);
    } catch (...) {
      transform = previous;
      invalidate(SceneChange::geometry);
      throw;
    }
  }
  for (auto& r : renderers_)
    if (r) r->invalidate(SceneChange::geometry);
}

void Session::set_object_mesh(std::size_t index, Object object) {
  const Hold hold(*this, Access::edit);
  check_item_index(index, scene_.objects.size(), "objects");
  validate_object(object, index, scene_.materials);
  scene_.objects[index] = std::move(object);
  invalidate(SceneChange::geometry);
}

void Session::replace_scene(Scene scene) { replace_scene(ValidScene(std::move(scene))); }

void Session::replace_scene(ValidScene scene) {
  const Hold hold(*this, Access::edit);
  scene_ = std::move(scene);
  invalidate(SceneChange::geometry);
}

const SceneGeometry& Session::geometry(Progress* progress) {
  const Hold hold(*this, Access::read);
  return current_geometry(progress);
}

const SceneGeometry& Session::current_geometry(Progress* progress) {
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

Image Session::render(const RenderOverrides& overrides, Progress& progress, const ImageSizeCheck& check) {
  return render_with_passes(overrides, progress, check).image;
}

RenderResult Session::render_with_passes(const RenderOverrides& overrides, Progress& progress,
                                         const ImageSizeCheck& check) {
  const Hold hold(*this, Access::render);
  progress.set_interrupt_flag(&edits_pending_);
  try {
    return render_held(overrides, progress, check);
  } catch (const Error& e) {
    rethrow_naming_an_edit(e, edits_pending_);
  }
}

RenderResult Session::render_held(const RenderOverrides& overrides, Progress& progress, const ImageSizeCheck& check) {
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
  // What the overrides may have changed: the camera and the settings (a
  // region against the overridden resolution).
  Scene overridden;
  overridden.camera = scene_.camera;
  overridden.render = scene_.render;
  validate_scene(overridden);
  const std::optional<PixelRegion>& region = scene_.render.region;
  if (check) check(region ? region->width : scene_.camera.width, region ? region->height : scene_.camera.height);
  check_method_passes(overrides.passes, scene_.render.method, "passes");
  Renderer& renderer = renderer_for(scene_.render.method);
  progress.set_stage(0.0, 0.05);
  const SceneGeometry& g = geometry_for(renderer, current_geometry(&progress));
  progress.set_stage(0.05, 1.0);
  RenderResult out;
  out.image = renderer.render_passes(scene_, g, {.passes = overrides.passes, .views = overrides.views}, out.passes, progress);
  last_warning_ = renderer.warning();
  if (!region) return out;
  return {crop_to_region(out.image, *region),
          out.passes.buffers.empty() ? PassBuffers() : out.passes.cropped(region->x, region->y, region->width, region->height)};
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

std::vector<Rgb> Session::vertex_radiosity(std::size_t object_index, Progress& progress,
                                           const std::function<void(std::size_t vertices)>& check) {
  const Hold hold(*this, Access::render);
  progress.set_interrupt_flag(&edits_pending_);
  check_item_index(object_index, scene_.objects.size(), "objects");
  if (check) check(scene_.objects[object_index].mesh.positions.size());
  Renderer& radiosity = renderer_for(Method::radiosity);
  std::vector<Rgb> values;
  try {
    progress.set_stage(0.0, 0.05);
    const SceneGeometry& g = geometry_for(radiosity, current_geometry(&progress));
    progress.set_stage(0.05, 1.0);
    values = radiosity.vertex_radiosity(scene_, g, object_index, progress);
  } catch (const Error& e) {
    rethrow_naming_an_edit(e, edits_pending_);
  }
  last_warning_ = radiosity.warning();
  return values;
}

std::string Session::last_warning() const { return last_warning_; }

Image render_scene(const Scene& scene, const RenderOverrides& overrides, Progress& progress) {
  Session session(scene);
  return session.render(overrides, progress);
}

}  // namespace illum
