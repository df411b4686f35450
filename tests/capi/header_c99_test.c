/* illum.h is valid C99: this file is compiled with -std=c99 -Wall -Werror
 * -pedantic and calls through the header the way a C program would. */
#include <stdio.h>
#include <stdlib.h>

#include "illum/illum.h"

static int progress(void* user_data, float fraction) {
  (void)user_data;
  return fraction < 0.0f; /* never cancels */
}

#define CHECK(call)                                                            \
  do {                                                                         \
    IllumStatus status_ = (call);                                              \
    if (status_ != ILLUM_STATUS_OK) {                                          \
      fprintf(stderr, "%s failed (%d): %s\n", #call, (int)status_,             \
              illum_get_last_error());                                         \
      return 1;                                                                \
    }                                                                          \
  } while (0)

int main(void) {
  static const float positions[] = {-1, -1, -3, 1, -1, -3, 0, 1, -3};
  static const uint32_t triangles[] = {0, 1, 2};
  uint32_t material_index = 0;
  IllumScene scene = NULL;
  IllumCameraDesc camera;
  IllumMaterialDesc material;
  IllumLightDesc light;
  IllumMeshDesc mesh;
  IllumRenderOptions options;
  IllumSceneInfo info;
  float* rgba;
  uint64_t limit = 0;

  if (illum_get_version() != ((ILLUM_VERSION_MAJOR << 16) | (ILLUM_VERSION_MINOR << 8) | ILLUM_VERSION_PATCH)) {
    fprintf(stderr, "version mismatch\n");
    return 1;
  }
  CHECK(illum_get_memory_limit(&limit));
  CHECK(illum_new_scene(&scene));

  illum_init_camera_desc(&camera);
  camera.width = 8;
  camera.height = 6;
  CHECK(illum_set_camera(scene, &camera));

  illum_init_material_desc(&material);
  material.name = "red";
  material.kd[1] = material.kd[2] = 0.1f;
  CHECK(illum_add_material(scene, &material, &material_index));

  illum_init_light_desc(&light);
  light.position[2] = 1.0f;
  CHECK(illum_add_light(scene, &light, NULL));

  illum_init_mesh_desc(&mesh);
  mesh.name = "triangle";
  mesh.positions = positions;
  mesh.vertex_count = 3;
  mesh.triangles = triangles;
  mesh.triangle_count = 1;
  mesh.materials = &material_index;
  mesh.material_count = 1;
  CHECK(illum_add_mesh(scene, &mesh, NULL));

  illum_init_scene_info(&info);
  CHECK(illum_get_scene_info(scene, &info));
  if (info.triangle_count != 1) return 1;

  illum_init_render_options(&options);
  options.row_order = ILLUM_ROWS_BOTTOM_UP;
  options.progress = progress;
  rgba = (float*)malloc(sizeof(float) * 8 * 6 * 4);
  if (!rgba) return 1;
  CHECK(illum_render_image(scene, &options, rgba, 8 * 6 * 4));
  free(rgba);

  /* An error is a status and a message, never a crash. */
  if (illum_release_scene(NULL) != ILLUM_STATUS_INVALID_HANDLE || illum_get_last_error()[0] == '\0') return 1;
  CHECK(illum_release_scene(scene));
  if (illum_release_scene(scene) != ILLUM_STATUS_INVALID_HANDLE) return 1;
  printf("C99 caller: ok\n");
  return 0;
}
