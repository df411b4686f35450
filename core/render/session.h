#pragma once
// A Session holds one scene and everything computed from it (world-space
// geometry, each method's renderer with its caches), and takes edits. The C
// ABI's IllumScene handle, the CLI and the tests all render through it, so a
// one-shot render and an interactive one are the same code.
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "core/image/image.h"
#include "core/base/renderer.h"
#include "core/scene/scene.h"
#include "core/scene/scene_io.h"
#include "core/util/parallel.h"

namespace illum {

// Per-render overrides of the scene's settings (CLI flags, C ABI options).
struct RenderOverrides {
  std::optional<Method> method;
  std::optional<Model> model;
  std::optional<Shading> shading;
  std::optional<int> samples;
  std::optional<int> threads;
  std::optional<int> width, height;
  // A quick first image (the viewport's feedback while edits stream in):
  // width and height (after the overrides above) divided by this, rounded
  // up, and one sample per pixel. The image is exactly a fresh render at
  // that resolution with one sample. >= 1; 1 keeps the resolution.
  std::optional<int> preview_divisor;
  // Render only this crop window of the (overridden) resolution; replaces
  // the scene's render.region. The image is region->width x height.
  std::optional<PixelRegion> region;
  // Render passes to fill besides the image (core/base/render_passes.h):
  // Session::render_with_passes returns them; each must be one of the
  // method's (Error(invalid_argument, "passes") names one that is not).
  PassSet passes;
  // Whether the renderer keeps this view's samples for a later edit
  // (core/base/render_passes.h); a one-shot caller discards them.
  ViewKeeping views = ViewKeeping::keep;
};

// An image and its passes (region-sized like the image).
struct RenderResult {
  Image image;
  PassBuffers passes;
};

// Applies the overrides to a camera and settings (Error names the bad one).
void apply_overrides(const RenderOverrides& overrides, Camera& camera, RenderSettings& settings);

// Throws Error(invalid_argument, "<array>[<index>]", "is out of range (the
// scene has <size> <array>)") unless index < size: the one message for an
// index that names no item, whoever checks it (Session's edits, the C ABI's
// queries).
void check_item_index(std::size_t index, std::size_t size, const char* array);

// Thread safety: the Session owns the one lock of its scene. Any call may
// come from any thread; calls on one session are serialized. An edit from
// another thread interrupts a render in flight (it ends with
// Error(Status::cancelled) saying an edit interrupted it, and leaves no
// partial image to the caller), waits for it to stop, then applies; the
// caller renders again. A render about to start lets the edits announced so
// far go first, so a render and an edit never take turns failing each
// other. A call on a session from inside one of its own renders' progress
// callbacks (same thread) fails with Error(invalid_argument) instead of
// deadlocking.
class Session {
 public:
  // The scene is validated (Error names the offending field by its JSON path).
  explicit Session(Scene scene = {});
  // A scene validated already (read_scene_file's) is adopted as it is.
  explicit Session(ValidScene scene);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // The scene, unsynchronized: for a caller that makes every call on this
  // session from one thread. Others read through read().
  const Scene& scene() const { return scene_; }

  // Runs body(*this) holding the session's lock, waiting for a render in
  // flight on another thread to finish first; body may call scene(),
  // geometry() and the edit methods (which then apply as one).
  template <class Body>
  decltype(auto) read(Body&& body) {
    const Hold hold(*this, Access::read);
    return body(*this);
  }
  // The same for an edit made of several calls (a read-modify-write): a
  // render in flight on another thread is interrupted instead of waited for.
  template <class Body>
  decltype(auto) edit(Body&& body) {
    const Hold hold(*this, Access::edit);
    return body(*this);
  }

  // Additions and edits. Each validates what it changes first, with the
  // messages validate_scene gives for a scene file (Error names the field by
  // its JSON path: "materials[2].kd[1]", "objects[3].mesh.triangles[17]"),
  // and leaves the session as it was when it throws; each invalidates only
  // what depends on it.
  std::size_t add_material(Material material);
  std::size_t add_light(Light light);
  std::size_t add_object(Object object);
  // Instancing (extension, issue 15): a shared mesh, checked as meshes[k] of
  // a file would be, and objects that are instances of the shared meshes
  // (or have their own), checked with them; returns the first new index.
  std::size_t add_shared_mesh(SharedMesh mesh);
  std::size_t add_objects(std::vector<Object> objects);

  void set_material(std::size_t index, Material material);
  void set_light(std::size_t index, Light light);
  void set_camera(const Camera& camera);
  void set_ambient(Rgb ambient, Rgb background);
  void set_render_settings(const RenderSettings& settings);
  // The overrides made the scene's own, for a caller that exports the
  // overridden scene as well as rendering it (`illum pov`, `illum compare`):
  // applied to the camera and settings (apply_overrides' errors name the
  // override) and checked in one edit as set_camera and set_render_settings
  // check theirs. Passes are chosen per render (render_with_passes): a
  // non-empty overrides.passes is refused.
  void adopt_overrides(const RenderOverrides& overrides);
  void set_object_transform(std::size_t index, const glm::mat4& world_from_object);
  // Replaces objects[index] whole (its mesh, material slots, transform and
  // name): a mesh edit; every method's geometry is rebuilt.
  void set_object_mesh(std::size_t index, Object object);
  // The whole scene: validated, or adopted as it is when it is a ValidScene
  // (a scene read from a file is then validated once on load, not twice).
  void replace_scene(Scene scene);
  void replace_scene(ValidScene scene);

  // World-space geometry, built on first use after a geometry change.
  const SceneGeometry& geometry(Progress* progress = nullptr);

  // Called by render, holding the lock, with the size of the image it is
  // about to return (after the overrides and the region), before any work:
  // it may throw to refuse (the C ABI checks the caller's buffer).
  using ImageSizeCheck = std::function<void(int width, int height)>;

  // Renders with the overrides (checked with the scene's camera and
  // settings: the scene itself was validated by the edits).
  Image render(const RenderOverrides& overrides, Progress& progress, const ImageSizeCheck& check = {});
  // The same with overrides.passes filled.
  RenderResult render_with_passes(const RenderOverrides& overrides, Progress& progress,
                                  const ImageSizeCheck& check = {});

  // A progressive render: first the quick image of `preview_divisor`
  // (handed to on_preview on this thread as soon as it is done), then the
  // full image of `overrides`, returned. Each is exactly what render() gives
  // for its overrides. An edit from another thread cancels whichever is in
  // flight (Error(Status::cancelled)); the caller starts again. An edit
  // applied between the two makes the full image that of the edited scene.
  Image render_progressive(const RenderOverrides& overrides, Progress& progress,
                           const std::function<void(const Image&)>& on_preview, int preview_divisor = 4);

  // The radiosity solution at the vertices of objects[object_index] (same
  // order as its mesh.positions; linear RGB in the units of emission, not
  // clamped), solving first when the scene changed since the last solve.
  // What the Blender add-on bakes into a colour attribute.
  // `check`, if given, is called first, holding the lock, with that
  // object's vertex count (it may throw to refuse).
  std::vector<Rgb> vertex_radiosity(std::size_t object_index, Progress& progress,
                                    const std::function<void(std::size_t vertices)>& check = {});

  // The warning of the last render or vertex_radiosity (Renderer::warning;
  // a radiosity solve that stopped before its tolerance), empty when none.
  // Not to be called while a render runs.
  std::string last_warning() const;

  // The renderer the session keeps for `method`, nullptr before its first
  // render: for tests and benchmarks to read what the last render did (e.g.
  // RayTracer::last_render_reused_primary_hits). Not to be used while a
  // render runs.
  const Renderer* kept_renderer(Method method) const { return renderers_[static_cast<int>(method)].get(); }

 private:
  // How a call holds the session: see the class comment.
  enum class Access { read, edit, render };
  // The session's lock, held by one call. A call nested in another on the
  // same thread (the edits inside edit()) shares the outer hold; any call
  // nested in a render (its progress callback) throws.
  class Hold {
   public:
    Hold(Session& session, Access access);
    ~Hold();
    Hold(const Hold&) = delete;
    Hold& operator=(const Hold&) = delete;

   private:
    Session& session_;
    Access access_;
    std::unique_lock<std::mutex> lock_;
    const Hold* outer_ = nullptr;  // the next hold out on this thread (any session)
    friend class Session;
  };

  Renderer& renderer_for(Method method);
  void invalidate(SceneChange change);
  // add_material and add_light: checked, appended, invalidated.
  template <class Item>
  std::size_t append(std::vector<Item> Scene::*items, Item item, SceneChange change);
  const SceneGeometry& current_geometry(Progress* progress);
  RenderResult render_held(const RenderOverrides& overrides, Progress& progress, const ImageSizeCheck& check);

  std::mutex mutex_;
  std::condition_variable edited_;  // an edit released the lock
  // How many edits wait for the lock; a render's Progress polls it as its
  // interrupt flag, so non-zero stops the render.
  std::atomic<int> edits_pending_{0};

  Scene scene_;
  std::unique_ptr<SceneGeometry> geometry_;
  struct GeometryKey {
    NormalWeighting weighting = NormalWeighting::equal;
    bool camera_dependent = false;
    glm::mat4 world_from_camera{1.0f};
    bool operator==(const GeometryKey&) const = default;
  };
  GeometryKey geometry_key_;
  std::unique_ptr<Renderer> renderers_[3];
  std::string last_warning_;
};

// Renders a scene once: Session(scene).render(overrides, progress).
Image render_scene(const Scene& scene, const RenderOverrides& overrides, Progress& progress);

}  // namespace illum
