# SPDX-License-Identifier: MIT
"""Takes the README's screenshot: Blender's window with the 3D viewport in
Rendered mode on Illum and the Properties editor on the Illum material panel.
Run:
  xvfb-run -s "-screen 0 1600x900x24" blender --factory-startup \
      --python tests/blender/make_screenshot.py -- blender_addon/docs/screenshot.png
"""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

TARGET = T.screenshot_target("screenshot.png")
viewport = T.submodule("viewport")


def setup():
    scene = T.build_scene()
    scene.illum.shading = "PHONG"
    scene.render.resolution_x, scene.render.resolution_y = 1280, 720
    sphere = bpy.data.objects["Sphere"]
    sphere.modifiers["Subsurf"].levels = 2
    for obj in bpy.context.view_layer.objects:
        obj.select_set(False)
    sphere.select_set(True)
    bpy.context.view_layer.objects.active = sphere
    sphere.active_material_index = 0
    red = bpy.data.materials["Red"]
    red.illum.ks = (0.6, 0.6, 0.6)
    red.illum.n = 40.0
    for area in bpy.context.window.screen.areas:
        if area.type == "VIEW_3D":
            space = area.spaces.active
            space.shading.type = "RENDERED"
            space.region_3d.view_perspective = "CAMERA"
            space.overlay.show_overlays = False
        elif area.type == "PROPERTIES":
            area.spaces.active.context = "MATERIAL"
    return 2.0


def shoot():
    if viewport.last_stats.get("draws", 0) < 1:
        return 0.5
    T.take_screenshot(TARGET)


bpy.app.timers.register(setup, first_interval=1.0)
bpy.app.timers.register(shoot, first_interval=4.0)
