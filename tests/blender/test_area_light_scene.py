# SPDX-License-Identifier: MIT
"""Issue 14's must-show scene, built in Blender: a Principled glass ball, a
Principled gold ball and a floor under a square area light.

- F12 with each method (raster Phong and OpenGL, ray tracing, radiosity)
  equals `illum render` on the scene file the add-on exports (same library,
  same numbers: a regression net between the two paths, not a reference).
- The ray-traced export, compared with POV-Ray 3.7 (a reference nobody here
  wrote) through the add-on's Compare with POV-Ray operator, i.e. `illum
  compare` without --thresholds: no approximation reported, and the default
  exact thresholds pass (at most 0.1 % of pixels over 1/255, none over 5/255
  away from silhouettes). Met with the balls made Principled plastic (the
  area light alone); with the glass and the gold not yet (see below).

The floor is plain: image textures (TEX, issue 14) are not in yet; once
they are, the floor gets an Image Texture on its UV map here.
Run by ctest inside Blender (see CMakeLists.txt)."""
import json
import math
import os
import subprocess
import sys
import unittest

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
OUT = T.out_dir("area_light_scene")
CLI = os.environ.get("ILLUM_CLI", "")
TOLERANCE = 1e-3  # EXR half floats round by 2^-12 in [0, 1]; see test_render.py

GOLD = (1.0, 0.766, 0.336)  # Blender's gold preset base colour


def principled(name, base, metallic=0.0, roughness=0.5, transmission=0.0, ior=1.45):
    mat = T.principled(name, base, metallic=metallic, roughness=roughness)
    node = mat.node_tree.nodes["Principled BSDF"]
    node.inputs["Transmission"].default_value = transmission
    node.inputs["IOR"].default_value = ior
    return mat


def build_scene(glass_and_gold=True):
    """The must-show scene; glass_and_gold False puts two Principled plastic
    balls in their places (what the area light alone must get exactly)."""
    scene = T.clear_scene()
    scene.render.resolution_x, scene.render.resolution_y = 240, 160
    floor_mat = principled("Floor", (0.6, 0.6, 0.55), roughness=0.9)
    if glass_and_gold:
        glass = principled("Glass", (0.95, 0.97, 1.0), roughness=0.0, transmission=1.0, ior=1.45)
        gold = principled("Gold", GOLD, metallic=1.0, roughness=0.25)
    else:
        glass = principled("Blue", (0.1, 0.2, 0.8), roughness=0.3)
        gold = principled("Red", (0.8, 0.15, 0.1), roughness=0.5)

    bpy.ops.mesh.primitive_plane_add(size=10.0)
    bpy.context.active_object.name = "Floor"
    bpy.context.active_object.data.materials.append(floor_mat)
    for name, mat, x in (("GlassBall", glass, -0.75), ("GoldBall", gold, 0.85)):
        bpy.ops.mesh.primitive_uv_sphere_add(radius=0.7, location=(x, 0.0, 0.7), segments=48, ring_count=24)
        ball = bpy.context.active_object
        ball.name = name
        ball.data.materials.append(mat)
        for poly in ball.data.polygons:
            poly.use_smooth = True

    light = T.add_light("Area", "AREA", (0.8, -1.6, 3.2), (1.0, 1.0, 1.0), 0.9,
                        rotation=(math.radians(25), 0.0, 0.0))
    light.data.shape, light.data.size = "SQUARE", 1.0

    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    cam.location = (0.0, -6.5, 2.4)
    cam.rotation_euler = (math.radians(72), 0.0, 0.0)
    cam.data.lens = 40
    scene.camera = cam
    scene.world = scene.world or bpy.data.worlds.new("World")
    scene.world.use_nodes = False
    scene.world.color = (0.08, 0.09, 0.12)
    return scene


def cli_render(scene_path, image_path):
    proc = subprocess.run([CLI, "render", scene_path, "-o", image_path, "--quiet"], capture_output=True, text=True)
    if proc.returncode != 0:
        raise AssertionError("illum render failed (%d): %s" % (proc.returncode, proc.stderr.strip()))
    return T.load_exr(image_path)


class MustShowScene(unittest.TestCase):
    def setUp(self):
        self.scene = build_scene()

    def check_f12_equals_cli(self, tag, method, model="PHONG", shading="PHONG"):
        s = self.scene.illum
        s.method, s.model, s.shading = method, model, shading
        f12 = T.render_f12(os.path.join(OUT, tag + "_f12.exr"))
        scene_path = os.path.join(OUT, tag + ".json")
        self.assertEqual(bpy.ops.export_scene.illum(filepath=scene_path), {"FINISHED"})
        cli = cli_render(scene_path, os.path.join(OUT, tag + "_cli.exr"))
        diff = np.abs(f12[..., :3] - cli[..., :3])
        self.assertLessEqual(float(diff.max()), TOLERANCE, "%s: F12 and illum render differ by up to %g at %s"
                             % (tag, diff.max(), np.unravel_index(diff.argmax(), diff.shape)))
        return scene_path, cli

    def test_exported_scene_has_the_area_light_and_the_principled_mapping(self):
        path = os.path.join(OUT, "mapping.json")
        self.assertEqual(bpy.ops.export_scene.illum(filepath=path), {"FINISHED"})
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
        (light,) = doc["lights"]
        self.assertEqual(light["area"]["shape"], "rectangle")
        self.assertEqual(doc["render"]["area_samples"], 4)  # the default a user gets
        mats = {m["name"]: m for m in doc["materials"]}
        self.assertEqual(mats["Glass"]["transmit"], 1.0)
        self.assertTrue(mats["Glass"]["fresnel"])
        self.assertTrue(np.allclose(mats["Gold"]["reflect"], np.array(GOLD) * 0.75, atol=1e-5))

    def test_raster_phong_f12_equals_cli(self):
        self.check_f12_equals_cli("raster_phong", "RASTER")

    def test_raster_opengl_f12_equals_cli(self):
        self.check_f12_equals_cli("raster_opengl", "RASTER", model="OPENGL", shading="GOURAUD")

    def test_raytrace_f12_equals_cli(self):
        _path, img = self.check_f12_equals_cli("raytrace", "RAYTRACE")
        # The area light's penumbra: the shadow of the gold ball on the floor
        # has partly lit pixels between umbra and lit floor.
        self.assertGreater(float(img[..., :3].std()), 0.05)

    def test_radiosity_f12_equals_cli(self):
        self.check_f12_equals_cli("radiosity", "RADIOSITY")

    # NOT MET yet (issue 14): POV-Ray export still approximates two things
    # that are not the area light's (povray_compare's sdl_writer says so):
    # POV-Ray's shadow rays through glass ignore Fresnel while ours pass
    # (1 - F) at each crossing (the glass ball's shadow, and what sees it:
    # 4 % of pixels over 5/255, max 54/255, 2026-12-17), and POV-Ray takes
    # one specular value where the gold's ks is coloured. Marked an expected
    # failure so that the day both are exact it reports an unexpected
    # success (which fails the run): then remove this mark.
    @unittest.expectedFailure
    def test_raytraced_export_matches_povray_exactly(self):
        self.compare_with_povray("compare")

    def test_area_light_alone_matches_povray_exactly(self):
        # The same scene and light with opaque plastic balls: what the area
        # light's export (a cos^1 spot with a 4 x 4 area_light) gets alone.
        build_scene(glass_and_gold=False)
        self.compare_with_povray("compare_plastic")

    def compare_with_povray(self, tag):
        bpy.context.scene.illum.method = "RAYTRACE"
        out = os.path.join(OUT, tag)
        result = bpy.ops.illum.compare_povray(directory=out, open_report=False)
        self.assertEqual(result, {"FINISHED"})
        with open(os.path.join(out, "report", "report.json"), encoding="utf-8") as f:
            report = json.load(f)
        self.assertEqual(report["approximations"], [], "the export approximates: %s" % report["approximations"])
        self.assertTrue(report["exact"])
        m = report["metrics"]
        summary = "%.4f %% of pixels over 1/255, %d over 5/255, max %.1f/255" % (
            100 * m["fraction_over_1_255"], m["over_5_255"], m["max_diff_255"])
        print("POV-Ray comparison (%s):" % tag, summary)
        self.assertTrue(report["verdict"]["pass"], "POV-Ray comparison: %s; %s" % (summary, report["verdict"]))
        self.assertLessEqual(m["fraction_over_1_255"], 0.001, summary)
        self.assertEqual(m["over_5_255"], 0, summary)


if __name__ == "__main__":
    T.run([MustShowScene])
