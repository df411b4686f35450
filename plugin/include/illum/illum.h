/*
 * Illum C ABI, version 1.
 *
 * Conventions (modelled on Embree's rtcore_device.h):
 *  - Objects are opaque handles, created by illum_new_* / illum_load_* and
 *    released by illum_release_*. A released or never-created handle is
 *    rejected with ILLUM_STATUS_INVALID_HANDLE, never dereferenced.
 *  - Every function returns an IllumStatus (except the two queries below). On
 *    failure, illum_get_last_error() returns a message for the calling thread
 *    that names what was wrong and where (a JSON path, an argument, a field).
 *  - No C++ exception ever crosses this boundary and no call aborts.
 *  - Description structs start with `struct_size`; fill them with the matching
 *    illum_init_* function first (it sets struct_size and every default), then
 *    change what you need. Later versions only append fields.
 *  - Matrices are 4x4 row-major floats, acting on column vectors (p' = M p), so
 *    translation is elements 3, 7 and 11: Blender's Matrix order.
 *  - Colours are linear RGB in [0,1] unless stated; angles are in degrees.
 *  - Only the functions below are exported from libillum.so.
 *  - Thread safety: any function may be called from any thread. Calls on one
 *    scene are serialized; different scenes render concurrently. An edit of
 *    a scene (every illum_set_* and illum_add_* taking the scene) made while
 *    another thread renders it does not wait for the render to finish: it
 *    interrupts it, the render returns ILLUM_STATUS_CANCELLED (its last error
 *    says an edit interrupted it), and the edit then applies. Queries
 *    (illum_get_*, illum_save_scene) wait for the render instead. See
 *    "interactive sessions" below.
 *  - A struct whose struct_size is smaller than this version's sizeof is
 *    rejected (ILLUM_STATUS_INVALID_ARGUMENT naming the struct); a larger one
 *    (a newer caller) is accepted and its extra fields ignored.
 */
#ifndef ILLUM_ILLUM_H
#define ILLUM_ILLUM_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#define ILLUM_API __declspec(dllexport)
#else
#define ILLUM_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

#define ILLUM_VERSION_MAJOR 0
#define ILLUM_VERSION_MINOR 1
#define ILLUM_VERSION_PATCH 0

/* Status codes. The numeric values are fixed forever. */
typedef enum IllumStatus {
  ILLUM_STATUS_OK = 0,
  ILLUM_STATUS_INVALID_ARGUMENT = 1, /* a value out of range, a null pointer, a bad index */
  ILLUM_STATUS_PARSE_ERROR = 2,      /* a scene file is malformed */
  ILLUM_STATUS_IO_ERROR = 3,         /* a file could not be read or written */
  ILLUM_STATUS_OUT_OF_MEMORY = 4,    /* over the memory limit, or allocation failed */
  ILLUM_STATUS_CANCELLED = 5,        /* the progress callback or cancel flag stopped it */
  ILLUM_STATUS_UNSUPPORTED = 6,      /* valid, but not available in this build or method */
  ILLUM_STATUS_INTERNAL = 7,         /* a bug in Illum; please report the message */
  ILLUM_STATUS_INVALID_HANDLE = 8    /* a handle that is null, released or never created */
} IllumStatus;

typedef enum IllumMethod {
  ILLUM_METHOD_DEFAULT = -1, /* in overrides: keep the scene's */
  ILLUM_METHOD_RASTER = 0,
  ILLUM_METHOD_RAYTRACE = 1,
  ILLUM_METHOD_RADIOSITY = 2
} IllumMethod;

typedef enum IllumModel {
  ILLUM_MODEL_DEFAULT = -1,
  ILLUM_MODEL_PHONG = 0,
  ILLUM_MODEL_OPENGL = 1
} IllumModel;

typedef enum IllumShading {
  ILLUM_SHADING_DEFAULT = -1,
  ILLUM_SHADING_FLAT = 0,
  ILLUM_SHADING_GOURAUD = 1,
  ILLUM_SHADING_PHONG = 2
} IllumShading;

typedef enum IllumLightType {
  ILLUM_LIGHT_POINT = 0,
  ILLUM_LIGHT_DIRECTIONAL = 1,
  ILLUM_LIGHT_SPOT = 2
} IllumLightType;

typedef enum IllumFalloff { ILLUM_FALLOFF_NONE = 0, ILLUM_FALLOFF_LINEAR = 1 } IllumFalloff;

typedef enum IllumRowOrder {
  ILLUM_ROWS_TOP_DOWN = 0, /* row 0 is the top of the image (image files) */
  ILLUM_ROWS_BOTTOM_UP = 1 /* row 0 is the bottom (Blender's render results) */
} IllumRowOrder;

typedef enum IllumPngEncoding { ILLUM_PNG_SRGB = 0, ILLUM_PNG_LINEAR = 1 } IllumPngEncoding;

typedef struct IllumSceneObject* IllumScene;

/* ---- queries ---------------------------------------------------------- */

/* (major << 16) | (minor << 8) | patch of the loaded library. */
ILLUM_API uint32_t illum_get_version(void);

/* The message of the last failed call on this thread; "" if none. The pointer
 * stays valid until the next Illum call on this thread. */
ILLUM_API const char* illum_get_last_error(void);

/* Process-wide cap on the memory one request may allocate (images, G-buffers,
 * geometry, radiosity links). Default 8 GiB, or the environment variable
 * ILLUM_MEMORY_LIMIT_MB when set. A request over the cap fails with
 * ILLUM_STATUS_OUT_OF_MEMORY before anything is allocated. */
ILLUM_API IllumStatus illum_set_memory_limit(uint64_t bytes);
ILLUM_API IllumStatus illum_get_memory_limit(uint64_t* bytes);

/* ---- scenes ----------------------------------------------------------- */

/* An empty scene: default camera, no materials, lights or meshes. */
ILLUM_API IllumStatus illum_new_scene(IllumScene* out_scene);
/* Reads and validates a scene file (format version 1). */
ILLUM_API IllumStatus illum_load_scene(const char* path, IllumScene* out_scene);
/* The built-in default scene of `illum render`. */
ILLUM_API IllumStatus illum_new_default_scene(IllumScene* out_scene);
ILLUM_API IllumStatus illum_release_scene(IllumScene scene);
/* Writes the scene as a scene file. With binary_buffers != 0, arrays go to
 * <path-without-extension>.bin beside it; otherwise they are inline. */
ILLUM_API IllumStatus illum_save_scene(IllumScene scene, const char* path, int binary_buffers);

typedef struct IllumCameraDesc {
  uint32_t struct_size;
  int32_t orthographic;          /* 0 perspective (default), 1 orthographic */
  float world_from_camera[16];   /* rigid; looks down local -Z, +Y up. Default identity */
  float fov_y;                   /* degrees, (0,180). Default 40 */
  float ortho_height;            /* world units, > 0. Default 2 */
  uint32_t width, height;        /* pixels, >= 1. Default 640 x 480 */
  float near_clip, far_clip;     /* 0 < near < far. Default 0.01, 1e4 */
} IllumCameraDesc;

typedef struct IllumWorldDesc {
  uint32_t struct_size;
  float ambient[3];    /* Ia (Phong) / global ambient (OpenGL). Default 0 */
  float background[3]; /* where no surface is hit. Default 0 */
} IllumWorldDesc;

typedef struct IllumMaterialDesc {
  uint32_t struct_size;
  const char* name;     /* unique, non-empty, UTF-8; copied */
  float kd[3];          /* default 0.8 */
  float ks[3];          /* default 0 */
  float n;              /* shininess, >= 0. Default 1 */
  int32_t has_ka;       /* 0: ka = kd (default) */
  float ka[3];
  float emission[3];    /* >= 0, unbounded. Default 0 */
  float reflect;        /* [0,1]. Default 0 */
  float transmit;       /* [0,1]. Default 0 */
  float ior;            /* >= 1. Default 1 */
  float tint[3];        /* default 1 */
  int32_t fresnel;      /* default 0 */
  /* A coloured reflection (a metal reflects its colour): with
     has_reflect_color, rho_rg per channel is reflect_color, each in [0,1],
     and `reflect` is ignored; 0 (the default) means rho_rg = reflect in
     every channel. Read back as has_reflect_color 1 only when the channels
     differ. */
  int32_t has_reflect_color;
  float reflect_color[3];
} IllumMaterialDesc;

typedef struct IllumLightDesc {
  uint32_t struct_size;
  int32_t type;              /* IllumLightType. Default point */
  float position[3];         /* point and spot */
  float direction[3];        /* directional and spot: the way light travels. Default (0,0,-1) */
  float color[3];            /* Ip (Phong). Default 1 */
  float ambient[3];          /* OpenGL. Default 0 */
  int32_t has_diffuse;       /* 0: diffuse = color (default) */
  float diffuse[3];
  int32_t has_specular;      /* 0: specular = color (default) */
  float specular[3];
  float attenuation[3];      /* kc, kl, kq >= 0, not all 0. Default (1,0,0) */
  int32_t falloff;           /* IllumFalloff. Default none */
  float cutoff;              /* spot half-angle, degrees [0,90]. Default 45 */
  float exponent;            /* spot exponent >= 0. Default 0 */
  int32_t eye_space;         /* default 0 */
} IllumLightDesc;

typedef struct IllumMeshDesc {
  uint32_t struct_size;
  const char* name;               /* copied */
  float world_from_object[16];    /* default identity */
  const float* positions;         /* 3 * vertex_count floats, object space; copied */
  uint32_t vertex_count;
  const uint32_t* triangles;      /* 3 * triangle_count vertex indices, CCW front; copied */
  uint32_t triangle_count;
  const float* normals;           /* NULL or 3 * vertex_count floats */
  const uint32_t* materials;      /* material_count indices from illum_add_material */
  uint32_t material_count;        /* >= 1 */
  const uint32_t* material_indices; /* NULL or triangle_count slots into `materials` */
} IllumMeshDesc;

typedef struct IllumRenderSettings {
  uint32_t struct_size;
  int32_t method;         /* IllumMethod. Default raster */
  int32_t model;          /* IllumModel. Default phong */
  int32_t shading;        /* IllumShading. Default gouraud */
  int32_t local_viewer;   /* OpenGL model. Default 0 */
  int32_t two_sided;      /* OpenGL model. Default 0 */
  uint32_t samples;       /* >= 1. Default 1 */
  uint32_t max_depth;     /* ray tracing recursion. Default 5 */
  uint32_t threads;       /* 0 = all cores (default) */
  float radiosity_max_patch_size; /* world units; 0 = derived from the scene (default) */
  float radiosity_tolerance;      /* residual bound. Default 1e-3 */
} IllumRenderSettings;

typedef struct IllumSceneInfo {
  uint32_t struct_size;
  uint32_t object_count, material_count, light_count;
  uint64_t vertex_count, triangle_count, degenerate_triangle_count;
  float bounds_min[3], bounds_max[3]; /* world space; zero for an empty scene */
} IllumSceneInfo;

ILLUM_API void illum_init_camera_desc(IllumCameraDesc* desc);
ILLUM_API void illum_init_world_desc(IllumWorldDesc* desc);
ILLUM_API void illum_init_material_desc(IllumMaterialDesc* desc);
ILLUM_API void illum_init_light_desc(IllumLightDesc* desc);
ILLUM_API void illum_init_mesh_desc(IllumMeshDesc* desc);
ILLUM_API void illum_init_render_settings(IllumRenderSettings* settings);
/* Sets struct_size (and zeroes the rest) before illum_get_scene_info. */
ILLUM_API void illum_init_scene_info(IllumSceneInfo* info);

ILLUM_API IllumStatus illum_set_camera(IllumScene scene, const IllumCameraDesc* desc);
ILLUM_API IllumStatus illum_get_camera(IllumScene scene, IllumCameraDesc* desc);
ILLUM_API IllumStatus illum_set_world(IllumScene scene, const IllumWorldDesc* desc);
ILLUM_API IllumStatus illum_set_render_settings(IllumScene scene, const IllumRenderSettings* settings);
ILLUM_API IllumStatus illum_get_render_settings(IllumScene scene, IllumRenderSettings* settings);

/* Each add returns the new item's index (0, 1, ...) through out_index (may be NULL). */
ILLUM_API IllumStatus illum_add_material(IllumScene scene, const IllumMaterialDesc* desc, uint32_t* out_index);
ILLUM_API IllumStatus illum_add_light(IllumScene scene, const IllumLightDesc* desc, uint32_t* out_index);
ILLUM_API IllumStatus illum_add_mesh(IllumScene scene, const IllumMeshDesc* desc, uint32_t* out_index);

/* ---- interactive sessions ----------------------------------------------
 * A scene handle is a session: it keeps what its renders computed (world-space
 * geometry, the rasterizer's visibility buffer and per-vertex colours, the
 * ray tracer's Embree scene and primary hits, the radiosity links and
 * solution) and each edit below drops only what depends on it:
 *
 *   edit                          raster             raytrace              radiosity
 *   illum_set_material            re-shade only      hits kept, re-shade   re-solve from the last solution
 *   illum_set_light / _set_world  re-shade only      hits kept, re-shade   lamps again, then re-solve
 *   illum_set_camera              re-rasterize       Embree scene kept     solution kept, new view
 *   illum_set_render_settings     re-rasterize       Embree scene kept     re-mesh only for a new patch size
 *   illum_set_mesh_transform,
 *   illum_set_mesh, _add_mesh     everything         everything            everything
 *   (illum_add_material and illum_add_light keep what the matching set keeps;
 *   a material edit that leaves kd and emission as they were, a ks or n
 *   slider, keeps the radiosity solution and image as they are)
 *
 * Whatever was kept, every render gives exactly (bit for bit) the image a
 * fresh scene with the same contents and options would give.
 *
 * Edits and a render in flight: an edit from another thread interrupts a
 * render of the same scene (illum_render_image, illum_get_vertex_radiosity)
 * within about the cancel latency (100 ms), the render returns
 * ILLUM_STATUS_CANCELLED with a last error saying an edit interrupted it,
 * and the edit applies once the render has stopped; the edit call returns
 * after that. The next render gives exactly what it would have given had
 * the edit come between two renders.
 * A render that returns ILLUM_STATUS_OK shows the scene wholly as it was
 * before a concurrent edit, never a mixture; after CANCELLED the buffer's
 * contents are unspecified. A render called while an edit is waiting for
 * the scene lets it go first and renders the edited scene. An edit that is
 * then refused (an invalid value) still interrupts. Queries such as
 * illum_get_camera wait for a render in flight, so an editing thread should
 * keep its own copy of what it edits rather than read it back first.
 * illum_release_scene does not interrupt: the render in flight finishes on
 * the released scene.
 *
 * A slider loop is therefore: illum_set_material, then illum_render_image,
 * repeated (plugin/examples/reshade_loop.c); with the render on a worker
 * thread, the UI thread just calls the edit, and the worker renders again
 * whenever a render returns ILLUM_STATUS_CANCELLED. For a viewport, a quick
 * first image is illum_render_image with IllumRenderOptions width and height
 * at a fraction of the camera's and samples = 1, followed by the
 * full-resolution render; the ray tracer keeps primary hits for the two most
 * recent of these views, so after a material or light edit neither traces
 * primary rays again. The cancel_flag remains the way to stop a render
 * without an edit.
 */

/* Edits: replace an existing item. The next render recomputes only what the
 * edit invalidates (a material edit re-shades, a camera move keeps geometry). */
/* illum_set_material: desc->name NULL keeps the material's name. */
ILLUM_API IllumStatus illum_set_material(IllumScene scene, uint32_t index, const IllumMaterialDesc* desc);
/* Reads material `index` back into desc (initialized by
 * illum_init_material_desc), name set to NULL: the library's strings are
 * not handed out. A slider edit is illum_get_material, change kd / ks / n,
 * illum_set_material. */
ILLUM_API IllumStatus illum_get_material(IllumScene scene, uint32_t index, IllumMaterialDesc* desc);
ILLUM_API IllumStatus illum_set_light(IllumScene scene, uint32_t index, const IllumLightDesc* desc);
ILLUM_API IllumStatus illum_set_mesh_transform(IllumScene scene, uint32_t index, const float world_from_object[16]);
/* Replaces mesh `index` (the order of illum_add_mesh calls, or of the scene
 * file's objects) with what illum_add_mesh(desc) would add: its positions,
 * triangles, normals, materials and material_indices, and world_from_object
 * (pass the current transform to keep it). desc->name may be NULL to keep
 * the mesh's name. Checked like illum_add_mesh: the arrays and indices by
 * this call (the message names the field, e.g. desc.triangles[17], and the
 * scene is left unchanged), what needs the whole scene (a singular
 * transform) by the next render. */
ILLUM_API IllumStatus illum_set_mesh(IllumScene scene, uint32_t index, const IllumMeshDesc* desc);

ILLUM_API IllumStatus illum_get_scene_info(IllumScene scene, IllumSceneInfo* info);

/* ---- rendering -------------------------------------------------------- */

/* Called on the rendering thread about every 10 ms with the fraction done in
 * [0,1]. Return 0 to continue, non-zero to cancel. */
typedef int (*IllumProgressFn)(void* user_data, float fraction);

typedef struct IllumRenderOptions {
  uint32_t struct_size;
  int32_t row_order;          /* IllumRowOrder. Default top-down */
  IllumProgressFn progress;   /* may be NULL */
  void* user_data;
  const volatile int32_t* cancel_flag; /* may be NULL; set non-zero from any thread to cancel */
  /* Overrides of the scene's settings for this render only; -1 / 0 keep the scene's. */
  int32_t method, model, shading;
  uint32_t samples;           /* 0 = scene's */
  uint32_t threads;           /* 0 = scene's */
  uint32_t width, height;     /* 0 = the camera's resolution */
  /* A crop window (Blender's Render Region, a farm tile) in pixels of the
   * image at the resolution above, from its top-left corner: only it is
   * rendered and the buffer holds region_width x region_height pixels, each
   * bit-identical to that pixel of the whole image. region_width and
   * region_height 0 (the default) render the whole image; a window reaching
   * past the image is ILLUM_STATUS_INVALID_ARGUMENT naming render.region. */
  uint32_t region_x, region_y, region_width, region_height;
} IllumRenderOptions;

ILLUM_API void illum_init_render_options(IllumRenderOptions* options);

/* Renders into a caller-allocated buffer of width*height*4 floats (linear RGBA,
 * alpha 1 where a surface was hit, 0 on background), `float_count` being its
 * length. The width and height are the camera's unless overridden. On failure
 * or cancellation the buffer's contents are unspecified. `options` may be
 * NULL: the defaults of illum_init_render_options. Too small a float_count is
 * ILLUM_STATUS_INVALID_ARGUMENT; cancelling gives ILLUM_STATUS_CANCELLED. */
ILLUM_API IllumStatus illum_render_image(IllumScene scene, const IllumRenderOptions* options,
                                         float* rgba, size_t float_count);

/* The radiosity solution at the vertices of mesh `mesh_index` (the order of
 * illum_add_mesh calls, or of the scene file's objects): 3 floats (linear RGB,
 * in the units of emission, not clamped) per vertex, in the order of the
 * mesh's positions, written to `rgb` (float_count >= 3 * vertex_count).
 * Solves first when the scene changed since the last radiosity solve, with
 * the scene's radiosity settings; the solution is kept, so a later render
 * with the radiosity method does not solve again. This is what the Blender
 * add-on bakes into a colour attribute. */
ILLUM_API IllumStatus illum_get_vertex_radiosity(IllumScene scene, uint32_t mesh_index, float* rgb,
                                                 size_t float_count);

/* Writes width*height linear RGBA floats (rows top-down) to an image file;
 * the format follows the extension (.exr linear half/float, .png 16-bit).
 * Atomic: a temporary file is renamed into place, nothing partial is left. */
ILLUM_API IllumStatus illum_write_image(const char* path, const float* rgba, uint32_t width,
                                        uint32_t height, int32_t png_encoding);

#ifdef __cplusplus
}
#endif

#endif /* ILLUM_ILLUM_H */
