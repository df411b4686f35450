#pragma once
// The process-wide registry of Embree scenes: one RayScene per geometry for
// everyone who traces it (the ray tracer, radiosity's visibility and image).
#include <memory>

#include "core/geometry/scene_geometry.h"
#include "core/raytrace/ray_scene.h"
#include "core/util/parallel.h"

namespace illum {

// The RayScene of `geometry`, shared by everyone who asks for the same
// geometry while someone still holds it: the ray tracer and radiosity's
// visibility queries use one Embree scene. Geometries are recognized by
// their content (a 64-bit hash of positions and triangles, plus the counts),
// so a rebuilt but unchanged SceneGeometry finds the existing scene, and a
// changed one gets a new scene. The process-wide registry holds only weak
// references: the scene is freed once the last holder drops it (e.g. on
// Renderer::invalidate(SceneChange::geometry)). Thread-safe; builds under a
// lock, so concurrent callers for the same geometry build once.
std::shared_ptr<const RayScene> shared_ray_scene(const SceneGeometry& geometry,
                                                 Progress* progress = nullptr);

}  // namespace illum
