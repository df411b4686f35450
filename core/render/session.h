#pragma once
// A Session holds one scene and everything computed from it (world-space
// geometry, each method's renderer with its caches), and takes edits. The C
// ABI's IllumScene handle, the CLI and the tests all render through it, so a
// one-shot render and an interactive one are the same code.
#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "core/image/image.h"
#include "core/base/renderer.h"
#include "core/scene/scene.h"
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
};

// Applies the overrides to a camera and settings (Error names the bad one).
void apply_overrides(const RenderOverrides& overrides, Camera& camera, RenderSettings& settings);

// Thread safety: edits may come from any thread while a render is in flight.
// An edit interrupts that render (it ends with Error(Status::cancelled) and
// leaves no partial image to the caller), waits for it to stop, then applies;
// the caller renders again. Renders are serialized.
class Session {
 public:
  // Announces an edit on behalf of a caller that must first take a lock of
  // its own which a render also holds (the C ABI's handle lock). While it
  // lives, a render in flight stops at its next cancellation check and a
  // render that starts ends cancelled at once, so that lock is soon free.
  class PendingEdit {
   public:
    explicit PendingEdit(Session& session);
    ~PendingEdit();
    PendingEdit(const PendingEdit&) = delete;
    PendingEdit& operator=(const PendingEdit&) = delete;

   private:
    Session& session_;
  };

  explicit Session(Scene scene = {});
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const Scene& scene() const { return scene_; }

  // Additions (validated; Error names the offending field by its JSON path).
  std::size_t add_material(Material material);
  std::size_t add_light(Light light);
  std::size_t add_object(Object object);

  // Edits. Each invalidates only what depends on it.
  void set_material(std::size_t index, Material material);
  void set_light(std::size_t index, Light light);
  void set_camera(const Camera& camera);
  void set_ambient(Rgb ambient, Rgb background);
  void set_render_settings(const RenderSettings& settings);
  void set_object_transform(std::size_t index, const glm::mat4& world_from_object);
  // Replaces objects[index] whole (its mesh, material slots, transform and
  // name): a mesh edit. Checked like add_object, by the next render's
  // validation (Error names e.g. objects[2].mesh.triangles[17]); every
  // method's geometry is rebuilt.
  void set_object_mesh(std::size_t index, Object object);
  void replace_scene(Scene scene);

  // True while an edit waits for the render in flight: a render that ended
  // cancelled meanwhile was stopped by that edit, not (only) by its caller.
  bool edit_pending() const { return edits_pending_.load() != 0; }

  // World-space geometry, built on first use after a geometry change.
  const SceneGeometry& geometry(Progress* progress = nullptr);

  // Validates the scene, then renders with the overrides. Validation is
  // kept: the meshes (the costly part) are checked again only after an edit
  // of the objects; camera, settings, materials and lights every time.
  Image render(const RenderOverrides& overrides, Progress& progress);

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
  std::vector<Rgb> vertex_radiosity(std::size_t object_index, Progress& progress);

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
  Renderer& renderer_for(Method method);
  void invalidate(SceneChange change);
  // Interrupts a render in flight and holds the session for an edit.
  std::unique_lock<std::mutex> lock_for_edit();

  std::mutex mutex_;
  // How many edits wait for the render in flight; a render's Progress polls
  // it as its interrupt flag, so non-zero stops the render.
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
  bool objects_validated_ = false;  // the objects passed validate_scene and no object edit came since
  std::unique_ptr<Renderer> renderers_[3];
  std::string last_warning_;
};

// Renders a scene once: Session(scene).render(overrides, progress).
Image render_scene(const Scene& scene, const RenderOverrides& overrides, Progress& progress);

}  // namespace illum
