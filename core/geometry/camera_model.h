#pragma once
// The camera of the scene format as matrices and rays. The rasterizer's
// projection and the ray tracer's primary rays both come from here, so the two
// methods line up pixel for pixel.
#include <vector>

#include <glm/glm.hpp>

#include "core/geometry/sample_grid.h"
#include "core/scene/look_at.h"  // look_at_matrix, shared with the scene reader
#include "core/scene/scene.h"
#include "core/util/parallel.h"

namespace illum {

struct Ray {
  glm::vec3 origin;
  glm::vec3 direction;  // unit
};

class CameraModel {
 public:
  // `width`/`height` may differ from the camera's resolution (supersampled or
  // overridden renders); the field of view stays the camera's.
  CameraModel(const Camera& camera, int width, int height);

  const glm::mat4& camera_from_world() const { return camera_from_world_; }
  const glm::mat4& world_from_camera() const { return world_from_camera_; }
  // OpenGL-style clip_from_camera: maps the view volume to w-divided NDC in
  // [-1,1]^3 with near at -1; NDC +y is up.
  const glm::mat4& clip_from_camera() const { return clip_from_camera_; }
  const glm::vec3& eye() const { return eye_; }
  const glm::vec3& backward() const { return backward_; }  // camera +Z in world, unit
  bool orthographic() const { return orthographic_; }
  int width() const { return width_; }
  int height() const { return height_; }

  // The ray through image position (px, py) in pixels, x to the right and y
  // downwards from the top-left corner; a pixel's centre is (x + 0.5, y + 0.5).
  Ray primary_ray(float px, float py) const;

  // Unit vector from world point p towards the eye (the backward axis for an
  // orthographic camera).
  glm::vec3 to_eye(const glm::vec3& p) const;

 private:
  glm::mat4 world_from_camera_, camera_from_world_, clip_from_camera_;
  glm::vec3 eye_, backward_;
  float half_height_, half_width_;  // of the image plane at distance 1 (or the ortho view)
  int width_, height_;
  bool orthographic_;
};

// The one equality of cameras, for every cache keyed on a view: all fields
// are compared, near and far clip too (they matter to the rasterizer only;
// a ray-based cache dropped by a clip edit is merely rebuilt).
bool same_camera(const Camera& a, const Camera& b);

// The primary rays of a tile, pixel by pixel (row by row) and within each
// pixel sample by sample of `grid`: one coherent stream for Embree, in the
// order the ray tracer and radiosity average samples back into pixels.
std::vector<Ray> tile_primary_rays(const CameraModel& camera, const Tile& tile, const SampleGrid& grid);

// The indices of `tiles` a render of `scene` needs: those that overlap
// scene.render.region, or all of them without a region. A renderer runs
// only these and leaves the rest of its image unset; the Session crops.
std::vector<std::size_t> tiles_to_render(const std::vector<Tile>& tiles, const Scene& scene);

}  // namespace illum
