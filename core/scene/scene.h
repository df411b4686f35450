#pragma once
// The scene description: plain data, exactly what a scene file (format
// version 1, see tests/scenes/README.md and ../shared/scene-format.md) says.
// Nothing here is derived; structures built from it (world-space geometry,
// G-buffers, the Embree scene, radiosity patches) live with their renderers.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/glm.hpp>

namespace illum {

using Rgb = glm::vec3;  // linear RGB, components in [0,1] unless stated

struct Camera {
  enum class Projection { perspective, orthographic };
  Projection projection = Projection::perspective;
  // Camera-to-world, rigid (orthonormal rotation plus translation). The camera
  // looks down its local -Z with +Y up, as in OpenGL and Blender.
  glm::mat4 world_from_camera{1.0f};
  float fov_y = 40.0f;        // degrees, vertical, (0, 180)
  float ortho_height = 2.0f;  // world units, > 0
  int width = 640;            // pixels; pixel (0,0) is the top-left one
  int height = 480;
  float near = 0.01f;  // rasterizer clip distances, 0 < near < far
  float far = 1e4f;
};

// An image that multiplies a material value at each point of a surface,
// looked up by the surface's per-corner UV coordinates (extension, issue 14;
// tests/scenes/README.md, "Textures"). (u, v) = (0, 0) is the image's
// bottom-left corner and (1, 1) its top-right one, as in Blender and OpenGL.
struct TextureRef {
  // How the image's values become the material's: `srgb` (colour images)
  // decodes the sRGB transfer function to linear before filtering; `raw`
  // (non-colour data: shininess, masks) takes the stored values as they are.
  enum class ColorSpace { srgb, raw };
  // Outside [0, 1]: `repeat` tiles the image, `clamp` extends its edge
  // texels, `mirror` tiles it mirrored (OpenGL's GL_REPEAT,
  // GL_CLAMP_TO_EDGE, GL_MIRRORED_REPEAT; Blender's Repeat, Extend, Mirror).
  enum class Wrap { repeat, clamp, mirror };
  // The image file. The reader makes it absolute (the file's `uri` resolved
  // against the scene file's folder); a scene built in code may give it
  // relative to the working directory. The writer writes it relative to the
  // folder of the file it writes.
  std::string file;
  ColorSpace color_space = ColorSpace::srgb;
  Wrap wrap = Wrap::repeat;
  // Where the surface's (u, v) looks the image up (extension, issue 14:
  // Blender's Mapping node): (a u + b v + c, d u + e v + f) for rows
  // uv_rows[0] = (a, b, c) and uv_rows[1] = (d, e, f). Identity by default;
  // finite, and its 2 x 2 part a e - b d not 0 (an image collapsed onto a
  // line has no footprint to filter over).
  glm::vec3 uv_rows[2] = {{1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}};
  bool has_uv_transform() const {
    return uv_rows[0] != glm::vec3(1.0f, 0.0f, 0.0f) || uv_rows[1] != glm::vec3(0.0f, 1.0f, 0.0f);
  }
  bool operator==(const TextureRef& o) const {
    return file == o.file && color_space == o.color_space && wrap == o.wrap && uv_rows[0] == o.uv_rows[0] &&
           uv_rows[1] == o.uv_rows[1];
  }
};

struct Material {
  std::string name;
  Rgb kd{0.8f};                 // diffuse reflectivity
  Rgb ks{0.0f};                 // specular reflectivity
  float n = 1.0f;               // shininess (Phong exponent), >= 0
  std::optional<Rgb> ka;        // ambient reflectivity (OpenGL model); unset means = kd
  Rgb emission{0.0f};           // >= 0, unbounded: OpenGL emission, radiosity E
  Rgb reflect{0.0f};            // rho_rg per channel, ray tracing (a metal reflects its colour)
  float transmit = 0.0f;        // rho_tg, ray tracing
  float ior = 1.0f;             // >= 1
  Rgb tint{1.0f};               // colour of transmitted light
  bool fresnel = false;
  // Textures (extension): each multiplies its value per point. kd's also
  // multiplies ka (the ambient reflectivity), n's takes the red channel.
  std::optional<TextureRef> kd_texture, ks_texture, n_texture, emission_texture;

  bool textured() const { return kd_texture || ks_texture || n_texture || emission_texture; }
  Rgb ambient_reflectivity() const { return ka.value_or(kd); }
};

// Light kinds: a small closed set. Positions and directions are in world
// space, or in camera space when Light::eye_space is set.
struct PointLight {
  glm::vec3 position{0.0f};
};
struct DirectionalLight {
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // the way the light travels, unit
};
struct SpotLight {
  glm::vec3 position{0.0f};
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // axis of the cone, unit
  float cutoff = 45.0f;                    // cone half-angle, degrees, [0, 90]
  float exponent = 0.0f;                   // >= 0
};
using LightKind = std::variant<PointLight, DirectionalLight, SpotLight>;

enum class Falloff { none, linear };

// The emitting surface of a point or spot light (extension, issue 14): a
// rectangle or a disk (an ellipse) centred on the light's position, spanned
// by u and v (world units; the rectangle's edge vectors, the disk's two
// diameters). Ray tracing samples it with area_samples x area_samples
// stratified shadow feelers, each lighting from its own point with the
// light's cone and attenuation; the raster methods and radiosity light from
// the centre.
struct LightArea {
  enum class Shape { rectangle, disk };
  Shape shape = Shape::rectangle;
  glm::vec3 u{1.0f, 0.0f, 0.0f}, v{0.0f, 1.0f, 0.0f};
};

struct Light {
  LightKind kind;
  Rgb color{1.0f};                        // Ip of Phong's model
  Rgb ambient{0.0f};                      // OpenGL per-light colours
  std::optional<Rgb> diffuse, specular;   // unset means = color
  glm::vec3 attenuation{1.0f, 0.0f, 0.0f};  // kc, kl, kq (OpenGL)
  Falloff falloff = Falloff::none;        // Phong's 1/d on the diffuse term
  bool eye_space = false;                 // the light moves with the camera
  std::optional<LightArea> area;          // extension; absent = a point

  Rgb diffuse_color() const { return diffuse.value_or(color); }
  Rgb specular_color() const { return specular.value_or(color); }
};

struct Mesh {
  std::vector<glm::vec3> positions;          // object space
  std::vector<glm::uvec3> triangles;         // counter-clockwise seen from the front
  std::vector<glm::vec3> normals;            // per vertex, object space; empty = computed
  std::vector<std::uint32_t> material_indices;  // per triangle, into Object::materials; empty = all 0
  // Per corner (extension): uvs[3 t + k] for corner k of triangles[t], so a
  // seam needs no split vertices; empty = none (no textured material then).
  std::vector<glm::vec2> uvs;
};

// A mesh that several objects share (extension, issue 15: instancing;
// tests/scenes/README.md, "Instances"): the file's top-level `meshes`.
struct SharedMesh {
  std::string name;  // unique among the shared meshes
  Mesh mesh;         // object space; material_indices index each instance's own materials
};

struct Object {
  std::string name;
  std::vector<std::uint32_t> materials;  // indices into Scene::materials (slot 0 when single)
  glm::mat4 world_from_object{1.0f};
  Mesh mesh;  // empty when instance_of is set
  // An instance (extension): the object is Scene::meshes[*instance_of] placed
  // by world_from_object, with its own materials (the mesh's material slots
  // index this object's `materials`, so each instance overrides them).
  std::optional<std::uint32_t> instance_of;
};

enum class Method { raster, raytrace, radiosity };
enum class Model { phong, opengl };
enum class Shading { flat, gouraud, phong };
// How vertex normals are averaged when a mesh has none (Issue: equal is the
// seed's "usually good enough" choice and the format's default).
enum class NormalWeighting { equal, area, angle };
// How the OpenGL model restores unit normals after the inverse transpose
// (OpenGL 2.1 section 2.11.3): `normalize` is GL_NORMALIZE (exact for any
// transform); `rescale` is GL_RESCALE_NORMAL, one factor derived from the
// modelview matrix, exact only for uniform scaling (non-uniform scaling leaves
// normals that are not unit length, as real OpenGL does). Phong's model always
// normalizes.
enum class NormalRescale { normalize, rescale };

// How a radiosity image shows the solution (extension, issue 13): the
// lamps' direct light per pixel with shadow feelers (the ray tracer's
// diffuse term) plus the solution's indirect light interpolated, or the
// seed's display, the whole solution interpolated from the vertices.
enum class RadiosityDisplay { two_pass, gouraud };

struct RadiositySettings {
  float max_patch_size = 0.0f;  // world units; 0 = derived from the scene's bounds
  float tolerance = 1e-3f;      // residual bound at which the solver stops
  int max_iterations = 1000;
  RadiosityDisplay display = RadiosityDisplay::two_pass;
  // The mesh's accuracy against its cost (extension, issue 16): the four
  // knobs of the radiosity mesh a user tunes (core/radiosity/radiosity_mesh.h
  // says exactly what each does; the balances that stay fixed are constants
  // in radiosity_mesh.cpp). The ranges are tests/scenes/README.md's
  // (render.radiosity).
  float link_error = 0.02f;       // (0, 1]: a link is accepted below this share of the mean transfer
  int max_levels = 4;             // [0, 10]: subdivision levels below a base patch
  float cluster_distance = 3.0f;  // [1, 100]: clusters nearer than this many radii are opened
  int visibility_rays = 4;        // [1, 64]: visibility rays per link (partly occluded ones get more)
};

// A crop window of the image (Blender's Render Region, one tile of a farm
// render): columns [x, x + width) and rows [y, y + height) of the full
// camera.width x camera.height image, row 0 at the top. A render with a
// region returns a width x height image whose every pixel equals the same
// pixel of the full render. (extension)
struct PixelRegion {
  int x = 0, y = 0;           // >= 0, in pixels
  int width = 0, height = 0;  // >= 1, and x + width <= camera.width (likewise y)
  bool operator==(const PixelRegion&) const = default;
};

struct RenderSettings {
  Method method = Method::raster;
  Model model = Model::phong;
  Shading shading = Shading::gouraud;
  bool local_viewer = false;
  bool two_sided = false;
  int samples = 1;      // >= 1
  int max_depth = 5;    // >= 0
  int threads = 0;      // 0 = all cores
  NormalWeighting normal_weighting = NormalWeighting::equal;  // extension
  NormalRescale opengl_normals = NormalRescale::normalize;    // extension
  RadiositySettings radiosity;
  int area_samples = 4;  // extension: feelers per axis of an area light, [1, 64]
  std::optional<PixelRegion> region;  // extension; absent = the whole image
};

struct Scene {
  int version = 1;
  Camera camera;
  Rgb ambient{0.0f};
  Rgb background{0.0f};
  std::vector<Material> materials;
  std::vector<Light> lights;
  std::vector<Object> objects;
  std::vector<SharedMesh> meshes;  // extension: meshes objects are instances of
  RenderSettings render;
};

// The mesh an object shows: its own, or the shared one it is an instance of
// (instance_of must be in range: validate_scene checks it).
inline const Mesh& object_mesh(const Scene& scene, const Object& object) {
  return object.instance_of ? scene.meshes[*object.instance_of].mesh : object.mesh;
}

const char* method_name(Method m);
const char* model_name(Model m);
const char* shading_name(Shading s);
const char* color_space_name(TextureRef::ColorSpace c);  // "srgb", "raw"
const char* wrap_name(TextureRef::Wrap w);               // "repeat", "clamp", "mirror"

}  // namespace illum
