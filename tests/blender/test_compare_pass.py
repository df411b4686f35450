# SPDX-License-Identifier: MIT
"""Blender's Compare with POV-Ray for one render pass (`illum compare --pass`):
the diffuse and specular passes of a ray-traced Blender scene against POV-Ray
with the other terms switched off, and a pass POV-Ray cannot draw alone
refused with the reason. Run by ctest inside Blender (see CMakeLists.txt)."""
import json
import os
import sys
import unittest

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
OUT = T.out_dir("compare_pass")


def build():
    """A floor and a smooth plastic ball under a point light, ray traced."""
    scene = T.clear_scene()
    scene.illum.method = "RAYTRACE"
    bpy.ops.object.camera_add(location=(0.0, -5.0, 3.0), rotation=(1.05, 0.0, 0.0))
    scene.camera = bpy.context.active_object
    lamp = T.add_light("Lamp", "POINT", (2.0, -3.0, 5.0), (1.0, 1.0, 1.0), 1.0)
    lamp.data.shadow_soft_size = 0.0  # a point: POV-Ray's disk area light is not ours
    bpy.ops.mesh.primitive_plane_add(size=6.0)
    bpy.context.active_object.data.materials.append(T.principled("Floor", (0.6, 0.6, 0.55), roughness=0.9))
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.8, location=(0.0, 0.0, 0.8), segments=24, ring_count=12)
    ball = bpy.context.active_object
    ball.data.materials.append(T.principled("Red", (0.8, 0.1, 0.1), roughness=0.3))
    for poly in ball.data.polygons:
        poly.use_smooth = True


class ComparePass(unittest.TestCase):
    def compare(self, name, render_pass):
        out = os.path.join(OUT, name)
        result = bpy.ops.illum.compare_povray(directory=out, open_report=False, render_pass=render_pass)
        report = None
        path = os.path.join(out, "report", "report.json")
        if os.path.isfile(path):
            with open(path, encoding="utf-8") as f:
                report = json.load(f)
        return result, report

    def test_diffuse_and_specular_passes_match_povray(self):
        build()
        for render_pass in ("diffuse", "specular"):
            with self.subTest(render_pass):
                result, report = self.compare(render_pass, render_pass)
                self.assertEqual(result, {"FINISHED"})
                self.assertEqual(report["pass"], render_pass)
                metrics = report["metrics"]
                print("%s: %.4f %% over 1/255, %d over 5/255, max %.3f/255" % (
                    render_pass, 100.0 * metrics["fraction_over_1_255"], metrics["over_5_255"],
                    metrics["max_diff_255"]))
                self.assertEqual(report["approximations"], [])
                self.assertTrue(report["verdict"]["pass"], report["verdict"])
                self.assertEqual(metrics["over_5_255"], 0, metrics)
                self.assertLessEqual(metrics["fraction_over_1_255"], 0.001, metrics)

    def test_radiosity_pass_is_refused(self):
        build()
        bpy.context.scene.illum.method = "RADIOSITY"
        # The operator reports the CLI's message as an error (an exception
        # when Blender runs in the background).
        with self.assertRaisesRegex(RuntimeError, "POV-Ray cannot draw the diffuse pass alone: POV-Ray's radiosity"):
            self.compare("refused", "diffuse")


if __name__ == "__main__":
    T.run([ComparePass])
