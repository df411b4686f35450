#pragma once
// The camera-to-world matrix of a look-at camera. It lives with the scene
// (rather than with CameraModel in core/geometry) because the scene reader
// turns a file's position/look_at/up into Camera::world_from_camera, and
// illum_geometry depends on illum_scene, not the other way round.
#include <glm/glm.hpp>

#include "core/util/error.h"

namespace illum {

// The rigid camera-to-world matrix of a camera at `position` looking at
// `look_at` with `up` roughly upwards: the camera's -Z points at `look_at`
// and +Y is `up` made orthogonal to it (Gram-Schmidt). Throws
// Error(status, "camera.look_at" / "camera.up", ...) when `look_at` equals
// `position` or `up` is (nearly) parallel to the viewing direction or zero.
glm::mat4 look_at_matrix(const glm::vec3& position, const glm::vec3& look_at, const glm::vec3& up,
                         Status status = Status::invalid_argument);

// The camera-to-world matrix whose columns are the camera's axes (+X right,
// +Y up, +Z back, unit and orthogonal) and its position (w = 1): what both
// look_at_matrix and rigid_camera_matrix assemble.
glm::mat4 camera_frame(const glm::vec3& right, const glm::vec3& up, const glm::vec3& back, const glm::vec3& position);

}  // namespace illum
