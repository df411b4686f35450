# SPDX-License-Identifier: MIT
"""Area lights and soft shadows from Blender (issue 14): what the exporter
writes for each Blender light shape (README "How Blender's data is mapped",
blender_addon/export/light.py), computed here from Blender's own data; and
that the ray-traced soft shadow of a box under a square light has the
penumbra that similar triangles give (closed form: a light of size s at
height H over an edge at height h casts a penumbra s h / (H - h) wide).
Run by ctest inside Blender (see CMakeLists.txt)."""
import math
import os
import sys
import unittest

import bpy
import numpy as np
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
OUT = T.out_dir("area_light")


def scene_with_camera():
    scene = T.clear_scene()
    bpy.ops.mesh.primitive_plane_add(size=8.0)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    cam.location = (0.0, 0.0, 10.0)
    scene.camera = cam
    return scene


class AreaLightExport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        scene_with_camera()
        rot = (math.radians(20), math.radians(-10), math.radians(35))
        square = T.add_light("Square", "AREA", (1.0, 2.0, 3.0), (1.0, 1.0, 1.0), 0.8, rotation=rot)
        square.data.shape, square.data.size = "SQUARE", 0.5
        square.scale = (2.0, 1.0, 1.0)  # Blender scales an area light with its object
        rect = T.add_light("Rect", "AREA", (0.0, 0.0, 4.0), (1.0, 1.0, 1.0), 0.5)
        rect.data.shape, rect.data.size, rect.data.size_y = "RECTANGLE", 1.2, 0.4
        disk = T.add_light("Disk", "AREA", (0.0, 1.0, 4.0), (1.0, 1.0, 1.0), 0.5)
        disk.data.shape, disk.data.size = "DISK", 0.6
        ellipse = T.add_light("Ellipse", "AREA", (0.0, 2.0, 4.0), (1.0, 1.0, 1.0), 0.5)
        ellipse.data.shape, ellipse.data.size, ellipse.data.size_y = "ELLIPSE", 0.6, 0.2
        point = T.add_light("Point", "POINT", (2.0, 0.0, 3.0), (1.0, 1.0, 1.0), 0.5)
        point.data.shadow_soft_size = 0.3
        hard = T.add_light("Hard", "POINT", (2.0, 1.0, 3.0), (1.0, 1.0, 1.0), 0.5)
        hard.data.shadow_soft_size = 0.0
        off = T.add_light("Off", "POINT", (2.0, 2.0, 3.0), (1.0, 1.0, 1.0), 0.5)
        off.data.shadow_soft_size = 0.3
        off.data.illum.use_soft_shadows = False
        spot = T.add_light("Spot", "SPOT", (-2.0, 0.0, 3.0), (1.0, 1.0, 1.0), 0.5, rotation=rot)
        spot.data.shadow_soft_size = 0.1
        bpy.context.scene.illum.area_samples = 6
        bpy.context.view_layer.update()
        cls.doc = T.export_json(OUT, "shapes")

    def light(self, name):
        """The exported light at the Blender light's position."""
        obj = bpy.data.objects[name]
        for light in self.doc["lights"]:
            if np.allclose(light["position"], tuple(obj.matrix_world.translation), atol=1e-6):
                return light, obj
        raise AssertionError("no exported light at %s's position" % name)

    def assertVec(self, actual, expected, tol=1e-5):
        self.assertTrue(np.allclose(actual, tuple(expected), atol=tol), "%s != %s" % (actual, tuple(expected)))

    def test_square_spans_size_along_the_scaled_local_axes(self):
        light, obj = self.light("Square")
        m = obj.matrix_world
        self.assertEqual(light["area"]["shape"], "rectangle")
        self.assertVec(light["area"]["u"], m.col[0].xyz * 0.5)  # scale 2 on X: a 1.0 x 0.5 rectangle
        self.assertVec(light["area"]["v"], m.col[1].xyz * 0.5)
        self.assertAlmostEqual(Vector(light["area"]["u"]).length, 1.0, places=5)
        # A Lambertian emitter shining down its local -Z: a spot with cos^1 over the hemisphere.
        self.assertEqual(light["type"], "spot")
        self.assertAlmostEqual(light["cutoff"], 90.0, places=5)
        self.assertAlmostEqual(light["exponent"], 1.0, places=5)
        self.assertVec(light["direction"], (-m.col[2].xyz).normalized())

    def test_rectangle_disk_and_ellipse(self):
        rect, _ = self.light("Rect")
        self.assertEqual(rect["area"]["shape"], "rectangle")
        self.assertVec(rect["area"]["u"], (1.2, 0.0, 0.0))
        self.assertVec(rect["area"]["v"], (0.0, 0.4, 0.0))
        disk, _ = self.light("Disk")
        self.assertEqual(disk["area"]["shape"], "disk")
        self.assertVec(disk["area"]["u"], (0.6, 0.0, 0.0))
        self.assertVec(disk["area"]["v"], (0.0, 0.6, 0.0))
        ellipse, _ = self.light("Ellipse")
        self.assertEqual(ellipse["area"]["shape"], "disk")
        self.assertVec(ellipse["area"]["u"], (0.6, 0.0, 0.0))
        self.assertVec(ellipse["area"]["v"], (0.0, 0.2, 0.0))

    def test_point_and_spot_radius_is_a_disk_of_that_radius(self):
        point, _ = self.light("Point")
        self.assertEqual(point["type"], "point")
        self.assertEqual(point["area"]["shape"], "disk")
        self.assertVec(point["area"]["u"], (0.6, 0.0, 0.0))
        self.assertVec(point["area"]["v"], (0.0, 0.6, 0.0))
        spot, obj = self.light("Spot")
        self.assertEqual(spot["type"], "spot")
        m = obj.matrix_world
        self.assertVec(spot["area"]["u"], m.col[0].xyz.normalized() * 0.2)
        self.assertVec(spot["area"]["v"], m.col[1].xyz.normalized() * 0.2)
        # Across the beam.
        self.assertAlmostEqual(Vector(spot["area"]["u"]).dot(Vector(spot["direction"])), 0.0, places=5)

    def test_zero_radius_or_soft_shadows_off_is_a_point(self):
        self.assertNotIn("area", self.light("Hard")[0])
        self.assertNotIn("area", self.light("Off")[0])

    def test_a_light_moving_with_the_camera_keeps_no_area_and_says_so(self):
        scene_export = T.submodule("export.scene")
        light = bpy.data.lights["Point"]
        light.illum.eye_space = True
        try:
            dg = bpy.context.evaluated_depsgraph_get()
            exported = scene_export.export_depsgraph(dg)
            try:
                warnings = [w for w in exported.warnings if w.startswith("Point:")]
            finally:
                exported.close()
        finally:
            light.illum.eye_space = False
        self.assertEqual(len(warnings), 1, exported.warnings)
        self.assertIn("moves with the camera", warnings[0])

    def test_area_samples_are_exported(self):
        self.assertEqual(self.doc["render"]["area_samples"], 6)


class SoftShadow(unittest.TestCase):
    """A 1 x 1 x 0.5 box on the floor under a 1 m square light 3 m up, seen
    straight down by an orthographic camera: the shadow's edge has the
    closed-form penumbra width."""

    H, h, s = 3.0, 0.5, 1.0

    def render_row(self, tag, soft):
        scene = T.clear_scene()
        scene.render.resolution_x, scene.render.resolution_y = 200, 200
        bpy.ops.mesh.primitive_plane_add(size=10.0)
        bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.0, 0.0, self.h / 2), scale=(1.0, 1.0, self.h))
        cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
        cam.data.type, cam.data.ortho_scale = "ORTHO", 4.0
        cam.location = (0.0, 0.0, 8.0)
        scene.collection.objects.link(cam)
        scene.camera = cam
        # Off to +x so the shadow falls on -x beside the box.
        light = T.add_light("Area", "AREA", (2.0, 0.0, self.H), (1.0, 1.0, 1.0), 1.0)
        light.data.shape, light.data.size = "SQUARE", self.s
        light.data.illum.use_soft_shadows = soft
        scene.illum.method = "RAYTRACE"
        scene.illum.area_samples = 16
        img = T.render_f12(os.path.join(OUT, tag + ".exr"))
        return img[100, :, 0]  # the row through the box's centre, x from -2 to 2

    def test_penumbra_width_matches_similar_triangles(self):
        soft, hard = self.render_row("soft", True), self.render_row("hard", False)
        pixel = 4.0 / 200
        # Left of the box: the lit floor, the penumbra, the umbra, then the
        # box at x = -0.5. Its top edge (height h) hides the light's far side
        # (x = 2 + s/2) from floor points right of lit_edge and its near side
        # (x = 2 - s/2) from those right of umbra_edge.
        def graze_x(light_x):
            return light_x + (-0.5 - light_x) * self.H / (self.H - self.h)
        lit_edge, umbra_edge = graze_x(2.0 + self.s / 2), graze_x(2.0 - self.s / 2)
        width = umbra_edge - lit_edge
        self.assertAlmostEqual(width, self.s * self.h / (self.H - self.h), places=6)
        xs = -2.0 + (np.arange(200) + 0.5) * pixel
        # Lit just outside the penumbra, umbra just inside (the light's
        # cosines change little over those few centimetres).
        lit = float(soft[np.argmin(np.abs(xs - (lit_edge - 0.1)))])
        umbra = float(soft[np.argmin(np.abs(xs - (umbra_edge + 0.05)))])
        self.assertGreater(lit - umbra, 0.2, "no shadow beside the box")
        # The penumbra: between 10 % and 90 % of the way from umbra to lit.
        frac = (soft - umbra) / (lit - umbra)
        window = (xs > lit_edge - 0.1) & (xs < umbra_edge + 0.05)
        partial = window & (frac > 0.1) & (frac < 0.9)
        measured = partial.sum() * pixel
        self.assertAlmostEqual(measured, 0.8 * width, delta=3 * pixel,
                               msg="penumbra %.3f m wide (10-90 %%), similar triangles give %.3f x 0.8"
                               % (measured, width))
        # The point light's shadow has a hard edge: at most one partial pixel (a pixel centre is one sample).
        hfrac = (hard - umbra) / (lit - umbra)
        self.assertLessEqual(int((window & (hfrac > 0.1) & (hfrac < 0.9)).sum()), 1)


if __name__ == "__main__":
    T.run([AreaLightExport, SoftShadow])
