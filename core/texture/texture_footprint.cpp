#include "core/texture/texture_footprint.h"

#include <algorithm>
#include <cmath>

namespace illum {

TriangleUvMap::TriangleUvMap(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, const glm::vec2& uv0,
                             const glm::vec2& uv1, const glm::vec2& uv2)
    : p0_(p0), e1_(p1 - p0), e2_(p2 - p0), normal_(0.0f), uv0_(uv0), du1_(uv1 - uv0), du2_(uv2 - uv0) {
  const glm::vec3 n = glm::cross(e1_, e2_);
  const float len = glm::length(n);
  if (len > 0.0f) normal_ = n / len;
  // d = b1 e1 + b2 e2 for d in the plane: (b1, b2) = G^-1 (d.e1, d.e2) with
  // G the Gram matrix of e1, e2 (least squares for d off the plane).
  const double a = glm::dot(e1_, e1_), b = glm::dot(e1_, e2_), c = glm::dot(e2_, e2_);
  const double det = a * c - b * b;
  if (det > 0.0) {
    g11_ = static_cast<float>(c / det);
    g12_ = static_cast<float>(-b / det);
    g22_ = static_cast<float>(a / det);
  }
}

glm::vec2 TriangleUvMap::uv_delta(const glm::vec3& d) const {
  const float r1 = glm::dot(d, e1_), r2 = glm::dot(d, e2_);
  const float b1 = g11_ * r1 + g12_ * r2, b2 = g12_ * r1 + g22_ * r2;
  return b1 * du1_ + b2 * du2_;
}

RayCone RayCone::primary(const CameraModel& camera, int samples_per_axis) {
  // clip_from_camera scales the image plane's half height at distance 1 (or
  // the orthographic view's) to 1.
  const float half_height = 1.0f / camera.clip_from_camera()[1][1];
  const float pixel = 2.0f * half_height / static_cast<float>(camera.height() * std::max(samples_per_axis, 1));
  return camera.orthographic() ? RayCone{pixel, 0.0f} : RayCone{0.0f, pixel};
}

namespace {

// Where `ray` meets the plane of `map`, relative to `hit`; false when it
// runs (nearly) parallel to the plane.
bool plane_offset(const TriangleUvMap& map, const Ray& ray, const glm::vec3& hit, glm::vec3& offset) {
  const float denom = glm::dot(ray.direction, map.normal());
  if (!(std::fabs(denom) > 1e-6f)) return false;
  const float t = glm::dot(map.origin() - ray.origin, map.normal()) / denom;
  if (!std::isfinite(t)) return false;
  offset = ray.origin + t * ray.direction - hit;
  return true;
}

}  // namespace

TextureFootprint differential_footprint(const TriangleUvMap& map, float b1, float b2, const Ray& ray,
                                        const Ray& ray_dx, const Ray& ray_dy, const RayCone& cone) {
  const glm::vec3 hit = map.point_at(b1, b2);
  glm::vec3 dx, dy;
  if (!plane_offset(map, ray_dx, hit, dx) || !plane_offset(map, ray_dy, hit, dy))
    return cone_footprint(map, b1, b2, ray.direction, cone.width_at(glm::length(hit - ray.origin)));
  return {map.uv_at(b1, b2), map.uv_delta(dx), map.uv_delta(dy)};
}

TextureFootprint camera_ray_footprint(const CameraModel& camera, int samples_per_axis, const TriangleUvMap& map,
                                      float b1, float b2, const Ray& ray) {
  const glm::mat4& world_from_camera = camera.world_from_camera();
  // One sample's width on the image plane at distance 1 (or of the
  // orthographic view), in world units along the camera's x and -y axes.
  const float half_height = 1.0f / camera.clip_from_camera()[1][1];
  const float step = 2.0f * half_height / static_cast<float>(camera.height() * std::max(samples_per_axis, 1));
  const glm::vec3 right = glm::vec3(world_from_camera[0]) * step;
  const glm::vec3 down = -glm::vec3(world_from_camera[1]) * step;
  const RayCone cone = RayCone::primary(camera, samples_per_axis);
  if (camera.orthographic())
    return differential_footprint(map, b1, b2, ray, {ray.origin + right, ray.direction},
                                  {ray.origin + down, ray.direction}, cone);
  // The direction scaled to reach the image plane at distance 1.
  const float forward = -glm::dot(ray.direction, camera.backward());
  if (!(forward > 1e-6f)) return cone_footprint(map, b1, b2, ray.direction, cone.width_at(0.0f));
  const glm::vec3 d = ray.direction / forward;
  return differential_footprint(map, b1, b2, ray, {ray.origin, glm::normalize(d + right)},
                                {ray.origin, glm::normalize(d + down)}, cone);
}

TextureFootprint cone_footprint(const TriangleUvMap& map, float b1, float b2, const glm::vec3& direction,
                                float width) {
  const glm::vec3& n = map.normal();
  if (n == glm::vec3(0.0f)) return {map.uv_at(b1, b2), glm::vec2(0.0f), glm::vec2(0.0f)};
  // a1 across the ray in the plane, a2 along the ray's projection on it.
  glm::vec3 a1 = glm::cross(n, direction);
  const float len = glm::length(a1);
  if (len > 1e-6f) {
    a1 /= len;
  } else {  // head-on: any direction in the plane
    a1 = glm::cross(n, std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0));
    a1 = glm::normalize(a1);
  }
  const glm::vec3 a2 = glm::cross(n, a1);
  const float cos_i = std::max(std::fabs(glm::dot(n, direction)), 1e-3f);
  return {map.uv_at(b1, b2), map.uv_delta(width * a1), map.uv_delta((width / cos_i) * a2)};
}

}  // namespace illum
