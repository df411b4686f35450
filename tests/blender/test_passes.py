# SPDX-License-Identifier: MIT
"""Render passes in Blender (issue 15, part 1): a ray-traced (and a raster)
F12 with every pass chosen gives the compositor one Render Layers socket per pass, and what
each socket carries (through the Composite node, saved as a float EXR) is exactly the C ABI's
buffer of that pass for the scene the add-on exports (illum_render_passes
on the exported file), and the colour passes add up to Combined. Run by
ctest: blender -b --factory-startup --python-exit-code 1 --python test_passes.py"""
import os
import sys
import unittest

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
capi = T.submodule("capi")
passes = T.submodule("passes")
OUT = T.out_dir("passes")
WIDTH, HEIGHT = 160, 120  # T.build_scene's resolution


def passes_scene(method="RAYTRACE"):
    scene = T.build_scene("PERSP")
    s = scene.illum
    s.method, s.samples = method, 1
    s.passes = {row[0] for row in passes.TABLE}
    scene.use_nodes = True
    scene.render.use_compositing = True
    tree = scene.node_tree
    for node in list(tree.nodes):
        tree.nodes.remove(node)
    layers = tree.nodes.new("CompositorNodeRLayers")
    composite = tree.nodes.new("CompositorNodeComposite")
    composite.use_alpha = False
    scene.view_layers[0].update_render_passes()
    return scene, layers, composite


def through_compositor(scene, layers, composite, socket):
    """F12 with the Render Layers socket `socket` into the Composite node
    (the one output a background render composites), saved as a float EXR
    (linear, no view transform) and read back: bottom-up RGBA."""
    tree = scene.node_tree
    for link in list(tree.links):
        tree.links.remove(link)
    tree.links.new(layers.outputs[socket], composite.inputs[0])
    return T.render_f12(os.path.join(OUT, socket + ".exr"))


def abi_passes(scene_path, rows):
    """The exported scene's image and passes through illum_render_passes,
    bottom-up as Blender's."""
    lib_scene = capi.Scene.load(scene_path)
    options = capi.render_options()
    options.row_order = capi.ROWS_BOTTOM_UP
    rgba = np.empty(WIDTH * HEIGHT * 4, dtype=np.float32)
    values = passes.buffers(rows, WIDTH * HEIGHT)
    lib_scene.render_passes(rgba, options, values)
    return rgba.reshape(HEIGHT, WIDTH, 4), {k: v.reshape(HEIGHT, WIDTH, -1) for k, v in values.items()}


class PassesInTheCompositor(unittest.TestCase):
    def test_every_pass_reaches_the_compositor_as_the_abi_makes_it(self):
        self.check_every_pass("RAYTRACE", 11)  # every pass but radiosity's direct and indirect

    def test_every_raster_pass_reaches_the_compositor_as_the_abi_makes_it(self):
        self.check_every_pass("RASTER", 9)  # no reflection, transmission, direct, indirect

    def check_every_pass(self, method, count):
        scene, layers, composite = passes_scene(method)
        names = [o.name for o in layers.outputs if o.enabled]
        rows = passes.chosen(scene)
        self.assertEqual(len(rows), count, "the passes %s makes" % method)
        for row in rows:
            self.assertIn(row[2], names, "Render Layers has no %s socket" % row[2])
        scene_path = os.path.join(OUT, "passes.json")
        self.assertEqual(bpy.ops.export_scene.illum(filepath=scene_path), {"FINISHED"})
        rgba, expected = abi_passes(scene_path, rows)
        summed = np.zeros((HEIGHT, WIDTH, 3), dtype=np.float32)
        for row in rows:
            got = through_compositor(scene, layers, composite, row[2])
            want = expected[row[1]]
            got = got[..., :3] if row[3] == 3 else got[..., :1]
            diff = float(np.abs(got - want).max())
            self.assertLessEqual(diff, 1e-6 * max(1.0, float(np.abs(want).max())),
                                 "%s: the compositor's pass differs from the C ABI's by %g" % (row[2], diff))
            if row[3] == 3 and row[1] <= capi.PASS_BACKGROUND:
                summed += want
        combined = through_compositor(scene, layers, composite, "Image")
        self.assertLessEqual(float(np.abs(np.clip(summed, 0, 1) - combined[..., :3]).max()), 1e-6)
        self.assertLessEqual(float(np.abs(rgba[..., :3] - combined[..., :3]).max()), 1e-6)
        diffuse = expected[capi.PASS_DIFFUSE]
        self.assertGreater(float(diffuse.max()), 0.05, "the diffuse pass is empty")
        self.assertGreater(float((expected[capi.PASS_OBJECT_INDEX] > 0).mean()), 0.3, "few pixels name an object")

    def test_methods_register_only_their_passes(self):
        scene, layers, _composite = passes_scene()
        scene.illum.method = "RASTER"
        scene.view_layers[0].update_render_passes()
        self.assertEqual(len(passes.chosen(scene)), 9)
        enabled = [o.name for o in layers.outputs if o.enabled]
        self.assertIn("Diffuse", enabled)
        self.assertNotIn("Reflection", enabled)
        scene.illum.method = "RADIOSITY"
        scene.view_layers[0].update_render_passes()
        enabled = [o.name for o in layers.outputs if o.enabled]
        self.assertIn("Indirect", enabled)
        self.assertNotIn("Diffuse", enabled)


if __name__ == "__main__":
    T.run([PassesInTheCompositor])
