/*
 * reshade_loop: the interactive loop of a material slider, through the C ABI.
 *
 *   reshade_loop SCENE.json [EDITS [raster|raytrace|radiosity]]
 *
 * Opens the scene, renders it once (the fresh render: geometry, G-buffer or
 * Embree scene built), then EDITS times (default 20) reads material 0
 * (illum_get_material), changes its kd a little and sets it again
 * (illum_set_material; a NULL name keeps the material's), and renders,
 * printing each render's wall-clock and process CPU time. The session behind
 * the scene handle keeps what the edit did not invalidate, so after the first
 * render each render is a re-shade.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "illum/illum.h"

static double wall_ms(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return 1e3 * (double)t.tv_sec + 1e-6 * (double)t.tv_nsec;
}

/* CPU time of the whole process, all threads: on a loaded machine the wall
 * time also counts the time other processes held the cores. */
static double cpu_ms(void) {
  struct rusage u;
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * (double)(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-3 * (double)(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

static int compare_doubles(const void* a, const void* b) {
  const double x = *(const double*)a, y = *(const double*)b;
  return (x > y) - (x < y);
}

static int fail(const char* what) {
  fprintf(stderr, "reshade_loop: %s: %s\n", what, illum_get_last_error());
  return 1;
}

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    fprintf(stderr, "usage: %s SCENE.json [EDITS [raster|raytrace|radiosity]]\n", argv[0]);
    return 2;
  }
  const int edits = argc > 2 ? atoi(argv[2]) : 20;
  if (edits < 1) {
    fprintf(stderr, "reshade_loop: EDITS must be at least 1, is \"%s\"\n", argv[2]);
    return 2;
  }
  IllumRenderOptions options;
  illum_init_render_options(&options);
  if (argc > 3) {
    if (strcmp(argv[3], "raster") == 0) options.method = ILLUM_METHOD_RASTER;
    else if (strcmp(argv[3], "raytrace") == 0) options.method = ILLUM_METHOD_RAYTRACE;
    else if (strcmp(argv[3], "radiosity") == 0) options.method = ILLUM_METHOD_RADIOSITY;
    else {
      fprintf(stderr, "reshade_loop: method \"%s\" is not raster, raytrace or radiosity\n", argv[3]);
      return 2;
    }
  }

  IllumScene scene = NULL;
  if (illum_load_scene(argv[1], &scene) != ILLUM_STATUS_OK) return fail(argv[1]);
  IllumSceneInfo info;
  illum_init_scene_info(&info);
  IllumCameraDesc camera;
  illum_init_camera_desc(&camera);
  if (illum_get_scene_info(scene, &info) != ILLUM_STATUS_OK || illum_get_camera(scene, &camera) != ILLUM_STATUS_OK)
    return fail("scene info");
  if (info.material_count == 0) {
    fprintf(stderr, "reshade_loop: %s has no material to edit\n", argv[1]);
    illum_release_scene(scene);
    return 1;
  }
  const size_t floats = (size_t)camera.width * camera.height * 4;
  float* rgba = malloc(floats * sizeof(float));
  double* times = malloc((size_t)edits * sizeof(double));
  if (!rgba || !times) {
    fprintf(stderr, "reshade_loop: out of memory for a %ux%u image\n", camera.width, camera.height);
    return 1;
  }
  printf("%s: %u x %u, %llu triangles\n", argv[1], camera.width, camera.height,
         (unsigned long long)info.triangle_count);

  double w0 = wall_ms(), c0 = cpu_ms();
  if (illum_render_image(scene, &options, rgba, floats) != ILLUM_STATUS_OK) return fail("first render");
  printf("fresh render:      %8.2f ms wall  %8.2f ms cpu\n", wall_ms() - w0, cpu_ms() - c0);

  IllumMaterialDesc material;
  illum_init_material_desc(&material);
  if (illum_get_material(scene, 0, &material) != ILLUM_STATUS_OK) return fail("illum_get_material");
  for (int i = 0; i < edits; ++i) {
    material.kd[0] = 0.2f + 0.6f * (float)(i % 7) / 6.0f;
    material.kd[1] = 0.5f;
    material.kd[2] = 0.8f - 0.6f * (float)(i % 5) / 4.0f;
    w0 = wall_ms();
    c0 = cpu_ms();
    if (illum_set_material(scene, 0, &material) != ILLUM_STATUS_OK) return fail("illum_set_material");
    if (illum_render_image(scene, &options, rgba, floats) != ILLUM_STATUS_OK) return fail("re-shade");
    times[i] = wall_ms() - w0;
    printf("edit %3d kd=(%.2f %.2f %.2f): %8.2f ms wall  %8.2f ms cpu\n", i + 1, material.kd[0], material.kd[1],
           material.kd[2], times[i], cpu_ms() - c0);
  }
  qsort(times, (size_t)edits, sizeof(double), compare_doubles);
  printf("median edit + render: %.2f ms wall over %d edits\n", times[edits / 2], edits);

  free(times);
  free(rgba);
  illum_release_scene(scene);
  return 0;
}
