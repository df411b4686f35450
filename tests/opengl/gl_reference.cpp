#include "tests/opengl/gl_reference.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <cmath>
#include <cstddef>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>

#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "core/geometry/normals.h"

namespace illum::gl_reference {
namespace {

// One OSMesa context drawing into a float RGBA buffer of the camera's size.
class Context {
 public:
  Context(int width, int height) : width_(width), height_(height), buffer_(std::size_t(width) * height * 4) {
    // A compatibility profile: the fixed-function pipeline only exists there.
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_COMPAT_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 2, OSMESA_CONTEXT_MINOR_VERSION, 1, 0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_) throw std::runtime_error("OSMesaCreateContextAttribs failed (compatibility profile 2.1)");
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_FLOAT, width, height)) {
      OSMesaDestroyContext(ctx_);
      throw std::runtime_error("OSMesaMakeCurrent failed for a " + std::to_string(width) + "x" +
                               std::to_string(height) + " GL_FLOAT RGBA buffer");
    }
    // Row 0 of the buffer is the bottom row (OpenGL's window y is up).
    OSMesaPixelStore(OSMESA_Y_UP, 1);
  }
  ~Context() { OSMesaDestroyContext(ctx_); }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // The buffer as an Image, rows flipped so row 0 is the top, clamped to
  // [0, 1] as a fixed-point framebuffer holds the colour sum (OpenGL 2.1
  // section 3.9; a float buffer keeps a textured colour plus its separate
  // specular colour unclamped).
  Image image() const {
    Image out(width_, height_);
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) {
        const float* p = &buffer_[(std::size_t(height_ - 1 - y) * width_ + x) * 4];
        out.at(x, y) = glm::clamp(glm::vec4(p[0], p[1], p[2], p[3]), glm::vec4(0.0f), glm::vec4(1.0f));
      }
    return out;
  }

 private:
  int width_, height_;
  std::vector<float> buffer_;
  OSMesaContext ctx_ = nullptr;
};

void check_gl(const char* where) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) throw std::runtime_error(std::string("OpenGL error ") + std::to_string(e) + " after " + where);
}

glm::vec4 rgba(const Rgb& c) { return glm::vec4(c, 1.0f); }

// glFrustum / glOrtho from the camera's own fields (OpenGL 2.1 section
// 2.11.1): the symmetric view volume with the vertical field of view fov_y
// (or the height ortho_height) and the image's aspect ratio.
void load_projection(const Camera& camera) {
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  const double aspect = double(camera.width) / double(camera.height);
  if (camera.projection == Camera::Projection::orthographic) {
    const double top = 0.5 * camera.ortho_height, right = top * aspect;
    glOrtho(-right, right, -top, top, camera.near, camera.far);
  } else {
    const double top = camera.near * std::tan(0.5 * double(camera.fov_y) * 3.14159265358979323846 / 180.0);
    const double right = top * aspect;
    glFrustum(-right, right, -top, top, camera.near, camera.far);
  }
  glMatrixMode(GL_MODELVIEW);
}

// glLightfv with the modelview in force: the view matrix for world-space
// lights, the identity for eye_space ones (OpenGL 2.1 section 2.14.1: light
// positions and spot directions are transformed by the modelview when given).
void set_lights(const Scene& scene, const glm::mat4& camera_from_world) {
  GLint max_lights = 0;
  glGetIntegerv(GL_MAX_LIGHTS, &max_lights);
  if (scene.lights.size() > std::size_t(max_lights))
    throw std::runtime_error("the scene has " + std::to_string(scene.lights.size()) +
                             " lights; fixed-function OpenGL has " + std::to_string(max_lights));
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& light = scene.lights[i];
    const GLenum id = GLenum(GL_LIGHT0 + i);
    glEnable(id);
    glLoadMatrixf(glm::value_ptr(light.eye_space ? glm::mat4(1.0f) : camera_from_world));
    glLightfv(id, GL_AMBIENT, glm::value_ptr(rgba(light.ambient)));
    glLightfv(id, GL_DIFFUSE, glm::value_ptr(rgba(light.diffuse_color())));
    glLightfv(id, GL_SPECULAR, glm::value_ptr(rgba(light.specular_color())));
    glLightf(id, GL_CONSTANT_ATTENUATION, light.attenuation.x);
    glLightf(id, GL_LINEAR_ATTENUATION, light.attenuation.y);
    glLightf(id, GL_QUADRATIC_ATTENUATION, light.attenuation.z);
    if (const auto* p = std::get_if<PointLight>(&light.kind)) {
      glLightfv(id, GL_POSITION, glm::value_ptr(glm::vec4(p->position, 1.0f)));
      glLightf(id, GL_SPOT_CUTOFF, 180.0f);
    } else if (const auto* d = std::get_if<DirectionalLight>(&light.kind)) {
      // w = 0: the position is the direction towards the light.
      glLightfv(id, GL_POSITION, glm::value_ptr(glm::vec4(-d->direction, 0.0f)));
      glLightf(id, GL_SPOT_CUTOFF, 180.0f);
    } else {
      const SpotLight& s = std::get<SpotLight>(light.kind);
      if (s.exponent > 128.0f)
        throw std::runtime_error("spot exponent " + std::to_string(s.exponent) + " is above OpenGL's 128");
      glLightfv(id, GL_POSITION, glm::value_ptr(glm::vec4(s.position, 1.0f)));
      glLightfv(id, GL_SPOT_DIRECTION, glm::value_ptr(s.direction));
      glLightf(id, GL_SPOT_CUTOFF, s.cutoff);
      glLightf(id, GL_SPOT_EXPONENT, s.exponent);
    }
  }
  check_gl("glLightfv");
}

void set_material(const Material& m) {
  if (m.n > 128.0f) throw std::runtime_error("shininess " + std::to_string(m.n) + " is above OpenGL's 128");
  glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT, glm::value_ptr(rgba(m.ambient_reflectivity())));
  glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, glm::value_ptr(rgba(m.kd)));
  glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, glm::value_ptr(rgba(m.ks)));
  glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, glm::value_ptr(rgba(m.emission)));
  glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, m.n);
}

// One object's triangles as separate (unindexed) corners, so that flat
// shading can give each triangle its own normal and colour.
struct Corners {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec2> uvs;  // empty when the mesh has none
  std::vector<glm::vec4> colors;
  std::vector<std::uint32_t> material_slots;  // per triangle
};

Corners expand(const Mesh& mesh, ShadeModel shade_model, std::int32_t first_id) {
  std::vector<glm::vec3> vertex_normals = mesh.normals;
  if (vertex_normals.empty())
    vertex_normals = compute_vertex_normals(mesh.positions, mesh.triangles, NormalWeighting::equal);
  Corners c;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const glm::uvec3 tri = mesh.triangles[t];
    const glm::vec3 face = glm::cross(mesh.positions[tri.y] - mesh.positions[tri.x],
                                      mesh.positions[tri.z] - mesh.positions[tri.x]);
    const float len = glm::length(face);
    // The triangle's index as an exact 8-bit-per-channel colour (ids < 2^24).
    const std::uint32_t id = std::uint32_t(first_id) + std::uint32_t(t) + 1u;
    const glm::vec4 color(float(id & 255u) / 255.0f, float((id >> 8) & 255u) / 255.0f,
                          float((id >> 16) & 255u) / 255.0f, 1.0f);
    for (int k = 0; k < 3; ++k) {
      if (!mesh.uvs.empty()) c.uvs.push_back(mesh.uvs[t * 3 + k]);
      c.positions.push_back(mesh.positions[tri[k]]);
      c.normals.push_back(shade_model == ShadeModel::flat && len > 0.0f ? face / len : vertex_normals[tri[k]]);
      c.colors.push_back(color);
    }
    c.material_slots.push_back(mesh.material_indices.empty() ? 0u : mesh.material_indices[t]);
  }
  return c;
}

// A material's kd texture as the fixed pipeline takes it: the same linear
// values our texture lookups filter (the file decoded from sRGB when its
// color_space says so, as a GL_SRGB8 texture would be), as float texels with
// their first row at t = 0 (the image's bottom row: v = 0 is the bottom),
// MIP-mapped by GL_GENERATE_MIPMAP and filtered GL_LINEAR_MIPMAP_LINEAR.
GLuint upload_texture(const TextureRef& t) {
  ImageReadOptions options;
  options.decode_srgb = t.color_space == TextureRef::ColorSpace::srgb;
  const Image image = read_image(t.file, options);
  std::vector<float> texels(std::size_t(image.width) * image.height * 4);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const glm::vec4& p = image.at(x, image.height - 1 - y);
      std::copy(&p.x, &p.x + 4, &texels[(std::size_t(y) * image.width + x) * 4]);
    }
  GLuint id = 0;
  glGenTextures(1, &id);
  glBindTexture(GL_TEXTURE_2D, id);
  const GLint wrap = t.wrap == TextureRef::Wrap::clamp    ? GL_CLAMP_TO_EDGE
                     : t.wrap == TextureRef::Wrap::mirror ? GL_MIRRORED_REPEAT
                                                          : GL_REPEAT;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_GENERATE_MIPMAP, GL_TRUE);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F_ARB, image.width, image.height, 0, GL_RGBA, GL_FLOAT, texels.data());
  check_gl("glTexImage2D");
  return id;
}

// The textures uploaded into the current context, by file.
using Uploaded = std::map<std::string, GLuint>;

// Binds the material's kd texture (uploaded once per file) with
// GL_MODULATE, the specular colour added after the texture
// (GL_SEPARATE_SPECULAR_COLOR, OpenGL 2.1 section 3.9), or turns texturing
// off with the single colour (as our untextured materials are lit).
void bind_texture(const Material& m, Uploaded& uploaded) {
  glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, m.kd_texture ? GL_SEPARATE_SPECULAR_COLOR : GL_SINGLE_COLOR);
  if (!m.kd_texture) {
    glDisable(GL_TEXTURE_2D);
    return;
  }
  if (m.ks_texture || m.n_texture || m.emission_texture)
    throw std::runtime_error("material \"" + m.name + "\": the fixed pipeline here textures kd only");
  auto it = uploaded.find(m.kd_texture->file);
  if (it == uploaded.end()) it = uploaded.emplace(m.kd_texture->file, upload_texture(*m.kd_texture)).first;
  glBindTexture(GL_TEXTURE_2D, it->second);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
  glEnable(GL_TEXTURE_2D);
}

// `uploaded` is null for the unlit triangle-id pass.
void draw_object(const Scene& scene, const Object& object, const Corners& c, Uploaded* uploaded) {
  const bool lit = uploaded != nullptr;
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glVertexPointer(3, GL_FLOAT, 0, c.positions.data());
  glNormalPointer(GL_FLOAT, 0, c.normals.data());
  glColorPointer(4, GL_FLOAT, 0, c.colors.data());
  if (lit && !c.uvs.empty()) {
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glTexCoordPointer(2, GL_FLOAT, 0, c.uvs.data());
  }
  // Runs of triangles with the same material, one glDrawArrays each.
  std::size_t begin = 0;
  while (begin < c.material_slots.size()) {
    std::size_t end = begin + 1;
    while (end < c.material_slots.size() && c.material_slots[end] == c.material_slots[begin]) ++end;
    if (lit) {
      const Material& m = scene.materials.at(object.materials.at(c.material_slots[begin]));
      set_material(m);
      bind_texture(m, *uploaded);
    }
    glDrawArrays(GL_TRIANGLES, GLint(begin * 3), GLsizei((end - begin) * 3));
    begin = end;
  }
  glDisable(GL_TEXTURE_2D);
  glDisableClientState(GL_TEXTURE_COORD_ARRAY);
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  check_gl("glDrawArrays");
}

void common_state(const Scene& scene, const Camera& camera, bool id_pass) {
  glViewport(0, 0, camera.width, camera.height);
  glDisable(GL_DITHER);
  glDisable(GL_CULL_FACE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  const Rgb bg = id_pass ? Rgb(0.0f) : scene.background;
  glClearColor(bg.r, bg.g, bg.b, 0.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  load_projection(camera);
}

void draw_scene(const Scene& scene, ShadeModel shade_model, bool id_pass) {
  Uploaded uploaded;
  const glm::mat4 camera_from_world = glm::inverse(scene.camera.world_from_camera);
  std::int32_t first_id = 0;
  for (const Object& object : scene.objects) {
    const Corners c = expand(object.mesh, id_pass ? ShadeModel::flat : shade_model, first_id);
    first_id += std::int32_t(object.mesh.triangles.size());
    glLoadMatrixf(glm::value_ptr(camera_from_world * object.world_from_object));
    // A mirroring transform turns counter-clockwise triangles clockwise on
    // screen; the application keeps their front faces front (as our scene
    // geometry does) by flipping glFrontFace, which two-sided lighting reads.
    glFrontFace(glm::determinant(glm::mat3(object.world_from_object)) < 0.0f ? GL_CW : GL_CCW);
    draw_object(scene, object, c, id_pass ? nullptr : &uploaded);
  }
  glFinish();
}

}  // namespace

Image render(const Scene& scene, ShadeModel shade_model) {
  if (scene.render.model != Model::opengl) throw std::runtime_error("gl_reference::render needs render.model = opengl");
  Context context(scene.camera.width, scene.camera.height);
  common_state(scene, scene.camera, false);
  glEnable(GL_LIGHTING);
  glShadeModel(shade_model == ShadeModel::flat ? GL_FLAT : GL_SMOOTH);
  // OpenGL 2.1 section 2.11.3: GL_NORMALIZE renormalizes the transformed
  // normal; GL_RESCALE_NORMAL multiplies it by one factor from the modelview.
  glEnable(scene.render.opengl_normals == NormalRescale::normalize ? GL_NORMALIZE : GL_RESCALE_NORMAL);
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, glm::value_ptr(rgba(scene.ambient)));
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, scene.render.local_viewer ? GL_TRUE : GL_FALSE);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, scene.render.two_sided ? GL_TRUE : GL_FALSE);
  glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, GL_SINGLE_COLOR);  // bind_texture switches it per material

  set_lights(scene, glm::inverse(scene.camera.world_from_camera));
  check_gl("light model");
  draw_scene(scene, shade_model, false);
  return context.image();
}

std::vector<std::int32_t> render_triangle_ids(const Scene& scene) {
  Context context(scene.camera.width, scene.camera.height);
  common_state(scene, scene.camera, true);
  glDisable(GL_LIGHTING);
  glShadeModel(GL_FLAT);
  draw_scene(scene, ShadeModel::flat, true);
  const Image image = context.image();
  std::vector<std::int32_t> ids(image.pixels.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const glm::vec4& p = image.pixels[i];
    const auto byte = [](float v) { return std::uint32_t(std::lround(v * 255.0f)); };
    ids[i] = std::int32_t(byte(p.r) | (byte(p.g) << 8) | (byte(p.b) << 16)) - 1;
  }
  return ids;
}

std::string renderer_description() {
  Context context(4, 4);
  const auto str = [](GLenum e) {
    const GLubyte* s = glGetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return str(GL_RENDERER) + " / " + str(GL_VERSION);
}

}  // namespace illum::gl_reference
