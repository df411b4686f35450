#pragma once
// Where a pixel (or a sample) lands in a texture: the (u, v) of the point and
// the two axes of its footprint in (u, v), the derivatives a filtered lookup
// needs so that a minified texture is averaged over the footprint instead of
// point sampled (which aliases: a checkerboard receding to the horizon turns
// into moire).
//
// Two ways to get the footprint, one mapping from the surface to (u, v):
//  - ray differentials (Igehy, "Tracing Ray Differentials", SIGGRAPH 1999),
//    for rays from the camera: the rays through the neighbouring pixel (or
//    sample) positions are intersected with the triangle's plane, exact for
//    a planar triangle;
//  - a ray cone (Amanatides, "Ray Tracing with Cones", SIGGRAPH 1984; as
//    Akenine-Moller et al., "Texture Level of Detail Strategies for
//    Real-Time Ray Tracing", Ray Tracing Gems 2019, use it), for secondary
//    rays: a width growing linearly along the path, projected onto the
//    surface (stretched by 1/cos of the angle of incidence).
#include <glm/glm.hpp>

#include "core/geometry/camera_model.h"

namespace illum {

struct TextureFootprint {
  glm::vec2 uv{0.0f};
  glm::vec2 duv_dx{0.0f}, duv_dy{0.0f};  // the footprint's two axes, in (u, v)
};

// The affine map from a triangle's plane to its (u, v), from the corners'
// world positions and UVs.
class TriangleUvMap {
 public:
  TriangleUvMap() = default;  // every (u, v) 0
  TriangleUvMap(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, const glm::vec2& uv0,
                const glm::vec2& uv1, const glm::vec2& uv2);

  // (u, v) at barycentric weights b1, b2 of corners 1 and 2.
  glm::vec2 uv_at(float b1, float b2) const { return uv0_ + b1 * du1_ + b2 * du2_; }
  // The world point at b1, b2.
  glm::vec3 point_at(float b1, float b2) const { return p0_ + b1 * e1_ + b2 * e2_; }
  // The change of (u, v) along world displacement d (its part in the plane).
  glm::vec2 uv_delta(const glm::vec3& d) const;
  const glm::vec3& normal() const { return normal_; }  // unit (zero for a degenerate triangle)
  const glm::vec3& origin() const { return p0_; }

 private:
  glm::vec3 p0_{0.0f}, e1_{0.0f}, e2_{0.0f}, normal_{0.0f};
  glm::vec2 uv0_{0.0f}, du1_{0.0f}, du2_{0.0f};
  float g11_ = 0.0f, g12_ = 0.0f, g22_ = 0.0f;  // the inverse Gram matrix of e1, e2
};

// A ray cone: its width (world units) at distance t along the ray is
// width + spread * t.
struct RayCone {
  float width = 0.0f;   // at the ray's origin
  float spread = 0.0f;  // width gained per unit distance

  float width_at(float t) const { return width + spread * t; }
  // The cone of a ray leaving a hit at distance t (a reflection or a
  // refraction): it starts with the width there, and its spread is doubled,
  // conservatively, since a curved mirror or lens spreads the rays further
  // and the hit does not know the surface's curvature (a wider footprint
  // only blurs; a narrower one would alias).
  RayCone bounced(float t) const { return {width_at(t), 2.0f * spread}; }
  // The cone of a camera's rays: one pixel wide (the pixel's angle for a
  // perspective camera; a pixel's width for an orthographic one), divided by
  // `samples_per_axis` when a pixel holds several samples.
  static RayCone primary(const CameraModel& camera, int samples_per_axis = 1);
};

// Ray differentials for `ray`, a ray from the camera that hit the triangle
// at barycentrics b1, b2: `ray_dx` and `ray_dy` go through the image
// positions one sample step to the right and down. A neighbour ray parallel
// to the plane gives `cone`'s footprint instead.
TextureFootprint differential_footprint(const TriangleUvMap& map, float b1, float b2, const Ray& ray,
                                        const Ray& ray_dx, const Ray& ray_dy, const RayCone& cone);

// Ray differentials for a camera ray known only by itself (the ray tracer's
// primary rays do not carry their pixel): its neighbours one sample step to
// the right and down are the rays through the image-plane points one
// sample's width away (a perspective camera's rays share the eye; an
// orthographic camera's are parallel and offset), as
// CameraModel::primary_ray makes them; then differential_footprint.
TextureFootprint camera_ray_footprint(const CameraModel& camera, int samples_per_axis, const TriangleUvMap& map,
                                      float b1, float b2, const Ray& ray);

// The footprint of a cone of `width` arriving along unit `direction` at
// barycentrics b1, b2: a circle of that diameter across the ray, stretched
// along the plane by 1 / cos(incidence) (clamped at 1000).
TextureFootprint cone_footprint(const TriangleUvMap& map, float b1, float b2, const glm::vec3& direction,
                                float width);

}  // namespace illum
