# SPDX-License-Identifier: MIT
"""Benchmarks of the add-on (not a ctest test; prints figures):
  1. export of a 1,000,000-triangle mesh from Blender to the library
     (target: 1.5 s or less), smooth and flat shaded;
  2. an F12 render of the default scene: the share of its time spent in Python
     (target: under 10%).
Run: ILLUM_LIBRARY=<build>/plugin/libillum.so \
     blender -b --factory-startup --python tests/blender/bench_export.py
"""
import cProfile
import os
import pstats
import statistics
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
render = T.submodule("render")
scene_export = T.submodule("export.scene")
mesh_export = T.submodule("export.mesh")

RUNS = 5


def median_of(fn, runs=RUNS):
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), min(times)


def million_triangle_grid(smooth):
    scene = T.clear_scene()
    # 708 x 708 vertices: 707^2 quads = 999,698 triangles.
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=707, y_subdivisions=707, size=10.0)
    obj = bpy.context.active_object
    mesh = obj.data
    z = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", z)
    xyz = z.reshape(-1, 3)
    xyz[:, 2] = 0.3 * np.sin(xyz[:, 0] * 2.0) * np.cos(xyz[:, 1] * 2.0)
    mesh.vertices.foreach_set("co", z)
    mesh.polygons.foreach_set("use_smooth", np.full(len(mesh.polygons), smooth, dtype=bool))
    mesh.update()
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    cam.location = (0.0, -12.0, 8.0)
    cam.rotation_euler = (0.95, 0.0, 0.0)
    scene.camera = cam
    return obj


def bench_export():
    for smooth in (True, False):
        obj = million_triangle_grid(smooth)
        dg = bpy.context.evaluated_depsgraph_get()
        ev = obj.evaluated_get(dg)
        arrays = mesh_export.mesh_arrays(ev.data, 1)
        tris = arrays.triangle_count

        def full():
            scene_export.export_depsgraph(dg).close()

        def arrays_only():
            mesh_export.mesh_arrays(ev.data, 1)

        med, best = median_of(full)
        amed, _ = median_of(arrays_only)
        print("BENCH export %s mesh: %d triangles, %d vertices exported: median %.3f s (best %.3f s) "
              "[arrays from Blender %.3f s, rest (library copy, scene set-up) %.3f s]; target <= 1.5 s"
              % ("smooth" if smooth else "flat", tris, arrays.vertex_count, med, best, amed, med - amed))


def python_seconds(profile):
    """Time spent running Python code itself: the own time (tottime) of every
    profiled Python function, leaving out built-in calls (foreach_set, lock
    waits, Blender's operators), which cProfile books under the file name '~'.
    Calls of ctypes functions and of bpy struct methods are not built-ins to
    cProfile and stay in their caller's own time (an overestimate)."""
    stats = pstats.Stats(profile).stats
    return sum(tt for (filename, _line, _name), (_cc, _nc, tt, _ct, _callers) in stats.items() if filename != "~")


def bench_default_scene_f12():
    # The factory default scene (cube, light, camera) as Blender starts with it.
    scene = bpy.context.scene
    scene.render.engine = "ILLUM"
    scene.illum.shading = "PHONG"
    shares, totals, pythons = [], [], []
    for _ in range(RUNS):
        profile = cProfile.Profile()
        t = time.perf_counter()
        profile.enable()
        bpy.ops.render.render()
        profile.disable()
        wall = time.perf_counter() - t
        s = dict(render.last_stats)
        # RenderEngine methods are not built-in functions to cProfile, so the
        # native begin_result/end_result are booked to write_result: take them out.
        py = python_seconds(profile) - s["begin_result"] - s["end_result"]
        pythons.append(py)
        shares.append(py / wall)
        totals.append(wall)
    print("BENCH F12 default scene %dx%d: median wall %.3f s, of which Python code %.4f s = %.1f%% "
          "(library render %.3f s, Blender's result copy (foreach_set %.3f s, end_result %.3f s)); target < 10%%"
          % (s["width"], s["height"], statistics.median(totals), statistics.median(pythons),
             100 * statistics.median(shares), s["render"], s["foreach_set"], s["end_result"]))


if __name__ == "__main__":
    bench_default_scene_f12()
    bench_export()
