#pragma once
// A reference renderer for the OpenGL illumination model: it hands one of our
// Scene structs to a real OpenGL implementation (Mesa's off-screen OSMesa,
// compatibility profile) and draws it with the legacy fixed-function pipeline
// (glLightfv, glMaterialfv, glLightModel, glShadeModel, glFrustum/glOrtho,
// GL_NORMALIZE / GL_RESCALE_NORMAL), into a 32-bit float RGBA buffer.
//
// Nothing in here calls the code under test: the projection is built with
// glFrustum/glOrtho from the camera's own fields, lights are placed with
// glLightfv under the modelview in force (camera_from_world, or the identity
// for eye_space lights), normals are transformed by OpenGL itself. Only
// object-space vertex normals of meshes without normals come from
// compute_vertex_normals, as an application would compute them.
//
// Conventions: the returned Image has row 0 at the top (OpenGL's window y is
// up, so rows are flipped), pixel centres at (x + 0.5, y + 0.5) as in OpenGL,
// alpha 1 where a triangle was drawn and 0 on the background.
#include <cstdint>
#include <string>
#include <vector>

#include "core/image/image.h"
#include "core/scene/scene.h"

namespace illum::gl_reference {

// Which of Mesa's fixed-function equivalents of our shading methods to use.
// `flat`: GL_FLAT with each triangle's object-space face normal at all three
// corners (OpenGL then lights the provoking vertex, the triangle's last one:
// OpenGL 2.1 section 2.14.7); `smooth`: GL_SMOOTH with the vertex normals
// (Gouraud shading).
enum class ShadeModel { flat, smooth };

// Renders `scene` (camera resolution, scene.render.model must be opengl,
// two_sided, local_viewer, opengl_normals honoured) with OpenGL's lighting.
// Throws std::runtime_error when the scene uses what fixed-function OpenGL
// cannot express (more than GL_MAX_LIGHTS lights, shininess or spot
// exponent above 128) or OSMesa fails.
Image render(const Scene& scene, ShadeModel shade_model);

// Per pixel (row 0 at the top), the index of the triangle OpenGL drew there,
// counting all objects' triangles in order (object 0's first), or -1 for the
// background. Drawn with lighting off and each triangle's index as its flat
// colour.
std::vector<std::int32_t> render_triangle_ids(const Scene& scene);

// GL_RENDERER and GL_VERSION of the context, e.g. "llvmpipe (LLVM 15.0.6,
// 256 bits) / 2.1 Mesa 22.3.6".
std::string renderer_description();

}  // namespace illum::gl_reference
