# SPDX-License-Identifier: MIT
"""Radiosity bake: the operator writes the solution into a float colour
attribute on each mesh, undoably and touching nothing else; and Compare with
POV-Ray exports the Blender scene, runs illum compare and loads the images
(a scene made in Blender renders the same in POV-Ray). Run by ctest inside
Blender."""
import json
import os
import subprocess
import sys
import unittest

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
capi = T.submodule("capi")
operators = T.submodule("operators")
OUT = T.out_dir("bake")


def cornell_like():
    """A box open to the camera with an emissive ceiling patch."""
    scene = T.build_scene()
    for name in ("Point", "Sun", "Spot"):
        bpy.data.objects.remove(bpy.data.objects[name], do_unlink=True)
    lamp = T.principled("Lamp", (0.8, 0.8, 0.8))
    lamp.illum.emission = (5.0, 5.0, 5.0)
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=(0.0, 0.0, 3.0))
    ceiling = bpy.context.active_object
    ceiling.name = "Lamp"
    ceiling.rotation_euler = (3.14159265, 0.0, 0.0)
    ceiling.data.materials.append(lamp)
    scene.illum.method = "RADIOSITY"
    return scene


class Bake(unittest.TestCase):
    def test_bake_writes_a_corner_colour_attribute(self):
        cornell_like()
        floor = bpy.data.objects["Floor"].data
        positions_before = np.empty(len(floor.vertices) * 3, dtype=np.float32)
        floor.vertices.foreach_get("co", positions_before)
        try:
            result = bpy.ops.illum.bake_radiosity(attribute="illum_radiosity")
        except RuntimeError as e:
            if "has no %s" % capi.RADIOSITY_VERTEX_COLORS in str(e) or "not available" in str(e):
                self.skipTest("radiosity results are not available from this libillum: %s" % e)
            raise
        self.assertEqual(result, {"FINISHED"})
        attr = floor.attributes.get("illum_radiosity")
        self.assertIsNotNone(attr)
        self.assertEqual((attr.domain, attr.data_type), ("CORNER", "FLOAT_COLOR"))
        rgba = np.empty(len(floor.loops) * 4, dtype=np.float32)
        attr.data.foreach_get("color", rgba)
        rgb = rgba.reshape(-1, 4)[:, :3]
        self.assertGreater(float(rgb.max()), 0.0, "the floor under the lamp receives light")
        positions_after = np.empty_like(positions_before)
        floor.vertices.foreach_get("co", positions_after)
        self.assertTrue(np.array_equal(positions_before, positions_after), "geometry untouched")


class Compare(unittest.TestCase):
    def test_compare_loads_both_images(self):
        cli = os.environ.get("ILLUM_CLI", "")
        if not cli:
            self.skipTest("ILLUM_CLI is not set")
        help_text = subprocess.run([cli, "--help"], capture_output=True, text=True).stdout
        if "compare" not in help_text:
            self.skipTest("this illum has no compare subcommand yet")
        T.build_scene()
        bpy.context.scene.illum.shading = "PHONG"  # POV-Ray's smooth triangles are Phong shading
        before = set(bpy.data.images.keys())
        result = bpy.ops.illum.compare_povray(directory=OUT, open_report=False)
        self.assertEqual(result, {"FINISHED"})
        self.assertTrue(os.path.isfile(os.path.join(OUT, "report", "report.json")))
        self.assertGreaterEqual(len(set(bpy.data.images.keys()) - before), 2, "both renders loaded")
        with open(os.path.join(OUT, "report", "report.json"), encoding="utf-8") as f:
            report = json.load(f)
        self.assertEqual(report["method"], "raster")
        self.assertEqual(report["objects"], 6)
        # Raster, Phong's model, Phong shading is exactly representable in
        # POV-Ray: away from silhouettes no pixel differs by more than 5/255.
        self.assertEqual(report["metrics"]["over_5_255"], 0, report["metrics"])


if __name__ == "__main__":
    T.run([Bake, Compare])
