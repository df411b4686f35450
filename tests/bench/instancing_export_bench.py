# SPDX-License-Identifier: MIT
"""Benchmark (issue 15): the Blender export of 1,000 collection instances of
a ~70,000-triangle mesh (70M triangles in the picture), through the add-on's
export_depsgraph (the shared mesh once, illum_add_instances for all the
instances in one call). Prints the median wall and CPU time; target under
1 s. Not a ctest test.
Run: ILLUM_LIBRARY=<build>/plugin/libillum.so \
     blender -b --factory-startup --python tests/bench/instancing_export_bench.py
"""
import math
import os
import statistics
import sys
import time

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "blender"))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
scene_export = T.submodule("export.scene")

RUNS = int(os.environ.get("RUNS", "5"))
INSTANCES = 1000


def build():
    scene = T.clear_scene()
    coll = bpy.data.collections.new("Shared")
    # A UV sphere of 2 x 264 x 132 ~ 69,700 triangles.
    bpy.ops.mesh.primitive_uv_sphere_add(segments=264, ring_count=133, radius=0.4)
    ball = bpy.context.active_object
    for c in list(ball.users_collection):
        c.objects.unlink(ball)
    coll.objects.link(ball)
    cols = int(math.ceil(math.sqrt(INSTANCES)))
    for i in range(INSTANCES):
        empty = bpy.data.objects.new("Inst%04d" % i, None)
        empty.instance_type = "COLLECTION"
        empty.instance_collection = coll
        empty.location = ((i % cols) * 1.0, (i // cols) * 1.0, 0.0)
        empty.rotation_euler = (0.1 * i, 0.0, 0.3 * i)
        scene.collection.objects.link(empty)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    cam.location = (cols / 2, -cols / 2, cols / 2)
    cam.rotation_euler = (0.9, 0.0, 0.0)
    scene.camera = cam
    return ball


def median_export():
    dg = bpy.context.evaluated_depsgraph_get()
    times, cpu, tris = [], [], 0
    for _ in range(RUNS):
        t, c = time.perf_counter(), time.process_time()
        out = scene_export.export_depsgraph(dg)
        times.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
        tris = out.scene.info().triangle_count
        out.close()
    return statistics.median(times), statistics.median(cpu), tris


def main():
    build()
    med, cpu, total = median_export()
    tris = total // INSTANCES
    print("BENCH instancing export: %d instances of a %d-triangle mesh (%d triangles in the picture): "
          "median %.3f s wall, %.3f s CPU over %d runs; target < 1 s; load %s"
          % (INSTANCES, tris, total, med, cpu, RUNS, os.getloadavg()))


main()
