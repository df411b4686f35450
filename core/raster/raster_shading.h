#pragma once
// What the raster image's shading (raster_renderer.cpp) and its render
// passes (raster_passes.cpp) share: the split of textured materials, which
// side of a triangle the eye sees, and a sample's texture footprint.
#include <vector>

#include <glm/glm.hpp>

#include "core/geometry/camera_model.h"
#include "core/raster/visibility_buffer.h"
#include "core/scene/scene.h"
#include "core/texture/material_textures.h"
#include "core/texture/texture_footprint.h"

namespace illum {

// Textured materials under flat and Gouraud shading, per material (unused
// entries for untextured ones): `modulated` is the material with its ks, n
// and emission textures at their means and no specular colour, the part
// the kd texture multiplies (GL_MODULATE); `added` is its specular part
// alone, added after (GL_SEPARATE_SPECULAR_COLOR).
struct TextureSplit {
  std::vector<Material> modulated, added;
};

TextureSplit split_textured_materials(const Scene& scene, const MaterialTextures& textures);

// Whether the eye sees the side the face normal points to. Any point of the
// triangle's plane gives the same sign.
inline bool front_facing(const CameraModel& camera, const glm::vec3& face_normal, const glm::vec3& on_plane) {
  const glm::vec3 view = camera.orthographic() ? camera.backward() : camera.eye() - on_plane;
  return glm::dot(face_normal, view) > 0.0f;
}

// Which sample of which pixel is being shaded: its image position is only
// worked out for a textured material's footprint.
struct SamplePos {
  int x, y;  // the pixel
  int i, j;  // the sample within it (SampleGrid)
};

// The (u, v) footprint of sample `at` on triangle `map`: ray differentials
// to the next sample to the right and below.
TextureFootprint sample_footprint(const VisibilityBuffer& visibility, const CameraModel& camera,
                                  const TriangleUvMap& map, const VisibilitySample& s, SamplePos at);

}  // namespace illum
