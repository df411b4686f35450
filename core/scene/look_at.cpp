#include "core/scene/look_at.h"

namespace illum {

glm::mat4 look_at_matrix(const glm::vec3& position, const glm::vec3& look_at, const glm::vec3& up,
                         Status status) {
  const glm::vec3 forward = look_at - position;
  const float forward_length = glm::length(forward);
  if (!(forward_length > 0.0f)) throw Error(status, "camera.look_at", "equals camera.position");
  const glm::vec3 back = -forward / forward_length;
  const glm::vec3 right_raw = glm::cross(up, back);
  const float up_length = glm::length(up);
  if (!(up_length > 0.0f) || !(glm::length(right_raw) >= 1e-6f * up_length))
    throw Error(status, "camera.up",
                up_length > 0.0f ? "is parallel to the viewing direction" : "is the zero vector");
  const glm::vec3 right = glm::normalize(right_raw);
  return camera_frame(right, glm::cross(back, right), back, position);
}

glm::mat4 camera_frame(const glm::vec3& right, const glm::vec3& up, const glm::vec3& back, const glm::vec3& position) {
  glm::mat4 m(1.0f);
  m[0] = glm::vec4(right, 0.0f);
  m[1] = glm::vec4(up, 0.0f);
  m[2] = glm::vec4(back, 0.0f);
  m[3] = glm::vec4(position, 1.0f);
  return m;
}

}  // namespace illum
