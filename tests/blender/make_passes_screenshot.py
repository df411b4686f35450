# SPDX-License-Identifier: MIT
"""Takes blender_addon/docs/passes.png: a ray-traced F12 of the test scene
with every Illum pass, the compositor showing the Render Layers node's pass
sockets with the Reflection pass in the backdrop (through a Viewer node),
and an Image Editor on the Render Result (Combined; its pass menu lists
the passes). Run in a window as make_screenshot.py says, with this script
and blender_addon/docs/passes.png.
"""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

TARGET = T.screenshot_target("passes.png")
passes = T.submodule("passes")


def scene_with_passes():
    scene = T.build_scene()
    scene.render.resolution_x, scene.render.resolution_y = 640, 480
    s = scene.illum
    s.method, s.samples, s.max_depth = "RAYTRACE", 4, 4
    s.passes = {row[0] for row in passes.TABLE}
    # A polished metal floor, so the Reflection pass shows something.
    bsdf = bpy.data.materials["Grey"].node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Metallic"].default_value = 0.6
    bsdf.inputs["Roughness"].default_value = 0.0
    scene.view_settings.view_transform = "Standard"
    scene.use_nodes = True
    tree = scene.node_tree
    for node in list(tree.nodes):
        tree.nodes.remove(node)
    layers = tree.nodes.new("CompositorNodeRLayers")
    layers.location = (-300, 200)
    viewer = tree.nodes.new("CompositorNodeViewer")
    viewer.location = (200, 200)
    composite = tree.nodes.new("CompositorNodeComposite")
    composite.location = (200, -100)
    scene.view_layers[0].update_render_passes()
    tree.links.new(layers.outputs["Reflection"], viewer.inputs[0])
    tree.links.new(layers.outputs["Image"], composite.inputs[0])
    return scene


def setup():
    scene_with_passes()
    bpy.ops.render.render()
    areas = bpy.context.window.screen.areas
    for area in areas:
        if area.type == "VIEW_3D":
            area.type = "NODE_EDITOR"
            space = area.spaces.active
            space.tree_type = "CompositorNodeTree"
            space.show_backdrop = True
        elif area.type == "PROPERTIES":
            area.type = "IMAGE_EDITOR"
            space = area.spaces.active
            space.image = bpy.data.images["Render Result"]
    return 1.5


bpy.app.timers.register(setup, first_interval=1.0)
bpy.app.timers.register(lambda: T.take_screenshot(TARGET), first_interval=8.0)
