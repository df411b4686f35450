#include "core/geometry/camera_model.h"

#include <cmath>

#include "core/util/error.h"

namespace illum {

CameraModel::CameraModel(const Camera& camera, int width, int height)
    : world_from_camera_(camera.world_from_camera),
      camera_from_world_(glm::inverse(camera.world_from_camera)),
      eye_(camera.world_from_camera[3]),
      backward_(glm::normalize(glm::vec3(camera.world_from_camera[2]))),
      width_(width),
      height_(height),
      orthographic_(camera.projection == Camera::Projection::orthographic) {
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  const float n = camera.near, f = camera.far;
  if (orthographic_) {
    half_height_ = camera.ortho_height * 0.5f;
    half_width_ = half_height_ * aspect;
    clip_from_camera_ = glm::mat4(0.0f);
    clip_from_camera_[0][0] = 1.0f / half_width_;
    clip_from_camera_[1][1] = 1.0f / half_height_;
    clip_from_camera_[2][2] = -2.0f / (f - n);
    clip_from_camera_[3][2] = -(f + n) / (f - n);
    clip_from_camera_[3][3] = 1.0f;
  } else {
    half_height_ = std::tan(glm::radians(camera.fov_y) * 0.5f);
    half_width_ = half_height_ * aspect;
    // glFrustum with the symmetric view volume (OpenGL 2.1 section 2.11.1).
    clip_from_camera_ = glm::mat4(0.0f);
    clip_from_camera_[0][0] = 1.0f / half_width_;
    clip_from_camera_[1][1] = 1.0f / half_height_;
    clip_from_camera_[2][2] = -(f + n) / (f - n);
    clip_from_camera_[2][3] = -1.0f;
    clip_from_camera_[3][2] = -2.0f * f * n / (f - n);
  }
}

Ray CameraModel::primary_ray(float px, float py) const {
  const float x = (2.0f * px / static_cast<float>(width_) - 1.0f) * half_width_;
  const float y = (1.0f - 2.0f * py / static_cast<float>(height_)) * half_height_;
  if (orthographic_) {
    const glm::vec3 origin = glm::vec3(world_from_camera_ * glm::vec4(x, y, 0.0f, 1.0f));
    return {origin, -backward_};
  }
  const glm::vec3 dir = glm::vec3(world_from_camera_ * glm::vec4(x, y, -1.0f, 0.0f));
  return {eye_, glm::normalize(dir)};
}

glm::vec3 CameraModel::to_eye(const glm::vec3& p) const {
  if (orthographic_) return backward_;
  const glm::vec3 d = eye_ - p;
  const float len = glm::length(d);
  return len > 0.0f ? d / len : backward_;
}

bool same_camera(const Camera& a, const Camera& b) {
  return a.projection == b.projection && a.world_from_camera == b.world_from_camera && a.fov_y == b.fov_y &&
         a.ortho_height == b.ortho_height && a.width == b.width && a.height == b.height && a.near == b.near &&
         a.far == b.far;
}

std::vector<Ray> tile_primary_rays(const CameraModel& camera, const Tile& tile, const SampleGrid& grid) {
  std::vector<Ray> rays;
  rays.reserve(static_cast<std::size_t>(tile.x1 - tile.x0) * static_cast<std::size_t>(tile.y1 - tile.y0) *
               static_cast<std::size_t>(grid.count()));
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x)
      for (int j = 0; j < grid.ny; ++j)
        for (int i = 0; i < grid.nx; ++i)
          rays.push_back(
              camera.primary_ray(static_cast<float>(x) + grid.offset_x(i), static_cast<float>(y) + grid.offset_y(j)));
  return rays;
}

std::vector<std::size_t> tiles_to_render(const std::vector<Tile>& tiles, const Scene& scene) {
  std::vector<std::size_t> out;
  out.reserve(tiles.size());
  const std::optional<PixelRegion>& r = scene.render.region;
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const Tile& t = tiles[i];
    if (!r || (t.x0 < r->x + r->width && r->x < t.x1 && t.y0 < r->y + r->height && r->y < t.y1)) out.push_back(i);
  }
  return out;
}

}  // namespace illum
