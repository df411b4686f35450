#pragma once
// One renderer per method (raster, raytrace, radiosity) behind one small
// interface. Interfaces only (core/base/ sits below the methods, which
// implement it, and core/render/, which links them and drives them). A renderer may keep what it built from the geometry (BVH,
// G-buffer, radiosity links) between calls; Session tells it what changed.
#include <cstddef>
#include <string>
#include <vector>

#include "core/base/render_passes.h"
#include "core/geometry/scene_geometry.h"
#include "core/image/image.h"
#include "core/scene/scene.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace illum {

// What an edit invalidated, from least to most: a renderer keeps every cache
// that does not depend on the changed part.
enum class SceneChange {
  none = 0,
  materials = 1 << 0,  // material values (kd, ks, n, ...)
  lights = 1 << 1,     // light values or count
  camera = 1 << 2,     // camera pose or projection or resolution
  settings = 1 << 3,   // render settings (samples, model, shading, ...)
  geometry = 1 << 4,   // any mesh or transform: everything
};
inline SceneChange operator|(SceneChange a, SceneChange b) {
  return static_cast<SceneChange>(static_cast<int>(a) | static_cast<int>(b));
}
inline bool has_change(SceneChange set, SceneChange bit) {
  return (static_cast<int>(set) & static_cast<int>(bit)) != 0;
}

class Renderer {
 public:
  virtual ~Renderer() = default;

  // Renders scene (settings in scene.render; output size scene.camera.width x
  // height) from its world-space geometry. Output alpha is 1 where a surface
  // was hit and 0 on background (averaged over samples). Pixels are clamped
  // to [0,1]. With scene.render.region set, only the pixels inside it must
  // be set (each exactly as without a region); the Session crops to it.
  // Throws Error (cancelled, out_of_memory, ...). The image of
  // render_passes without passes: every method renders through that one
  // entry point.
  Image render(const Scene& scene, const SceneGeometry& geometry, Progress& progress) {
    PassBuffers none;
    return render_passes(scene, geometry, {}, none, progress);
  }

  // The same image, and the passes of request.passes (core/base/
  // render_passes.h) written into `passes` (sized to the camera's width x
  // height; inside a region only the region's pixels need be set). A pass
  // the method does not make is Error(Status::unsupported) naming it
  // (check_method_passes).
  virtual Image render_passes(const Scene& scene, const SceneGeometry& geometry, const RenderRequest& request,
                              PassBuffers& passes, Progress& progress) = 0;

  // Drops whatever depended on `change`. The default keeps nothing.
  virtual void invalidate(SceneChange change) { (void)change; }

  // Whether render() takes a geometry with instances as it is (SceneGeometry
  // ::instances, drawn from the shared meshes); the others are given its
  // flattened() copy.
  virtual bool draws_instances() const { return false; }

  // The solution at the vertices of scene.objects[object_index] (same order
  // as its mesh.positions; linear RGB in the units of emission, not
  // clamped), brought up to date first: for a method whose solution lives
  // on the surfaces (radiosity). The others have none and throw
  // Error(Status::unsupported).
  virtual std::vector<Rgb> vertex_radiosity(const Scene& scene, const SceneGeometry& geometry,
                                            std::size_t object_index, Progress& progress) {
    (void)scene, (void)geometry, (void)object_index, (void)progress;
    throw Error(Status::unsupported, "render.method", "this method has no solution at the vertices (radiosity has)");
  }

  // What the last render or solve wants its user told although it
  // succeeded (a radiosity solve that stopped before its tolerance, with the
  // bound it reached); empty when nothing.
  virtual std::string warning() const { return {}; }
};

}  // namespace illum
