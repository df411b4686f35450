# SPDX-License-Identifier: MIT
"""Render Region (border render) through the add-on: with Render Region and
Crop to Render Region set, F12 renders only the region, and its pixels equal
the same pixels of the full F12 render bit for bit, for every method, model
and raster shading; the four quarter regions put together are the full image
exactly. Without Crop, Blender puts the region into a full-size frame. The
separate-process path (`illum render --region`) gives the same pixels.
The reference is the add-on's own full render: this holds the region to
"the same image, cut", not to an outside renderer.
Run by ctest: blender -b --factory-startup --python-exit-code 1 --python test_border.py"""
import os
import sys
import unittest

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
OUT = T.out_dir("border")
render_module = T.submodule("render")

QUARTERS = [(0.0, 0.5, 0.0, 0.5), (0.5, 1.0, 0.0, 0.5), (0.0, 0.5, 0.5, 1.0), (0.5, 1.0, 0.5, 1.0)]
ODD = (0.13, 0.71, 0.27, 0.88)


def pixel_window(border, width, height):
    """Blender's pixel rectangle of a border (fractions times the size in
    single precision, truncated): x0, x1, y0, y1 with y from the bottom."""
    f = np.float32
    x0, x1, y0, y1 = (int(f(v) * f(n)) for v, n in zip(border, (width, width, height, height)))
    return x0, x1, y0, y1


class BorderRender(unittest.TestCase):
    def set_border(self, scene, border, crop=True):
        r = scene.render
        r.use_border = True
        r.use_crop_to_border = crop
        r.border_min_x, r.border_max_x, r.border_min_y, r.border_max_y = border

    def full(self, scene, tag):
        scene.render.use_border = False
        return T.render_f12(os.path.join(OUT, tag + "_full.exr"))

    def region(self, scene, tag, border, crop=True):
        self.set_border(scene, border, crop)
        try:
            return T.render_f12(os.path.join(OUT, "%s_%g_%g_%g_%g.exr" % ((tag,) + border)))
        finally:
            scene.render.use_border = False

    def check_method(self, tag, method, model="PHONG", shading="GOURAUD", samples=1):
        scene = T.build_scene()
        s = scene.illum
        s.method, s.model, s.shading, s.samples = method, model, shading, samples
        full = self.full(scene, tag)
        h, w = full.shape[:2]
        self.assertGreater(float(full[..., :3].std()), 0.02, "the full render should show the scene")
        merged = np.full_like(full, np.nan)
        for border in QUARTERS + [ODD]:
            x0, x1, y0, y1 = pixel_window(border, w, h)
            part = self.region(scene, tag, border)
            self.assertEqual(part.shape, (y1 - y0, x1 - x0, 4), "%s: region %s is not cropped to its size" % (tag, border))
            self.assertEqual(render_module.last_stats.get("region"), (x0, h - y1, x1 - x0, y1 - y0))
            self.assertTrue(np.array_equal(part, full[y0:y1, x0:x1]),
                            "%s: region %s differs from the full render (max %g)" %
                            (tag, border, float(np.abs(part - full[y0:y1, x0:x1]).max())))
            if border in QUARTERS:
                merged[y0:y1, x0:x1] = part
        self.assertTrue(np.array_equal(merged, full), "%s: the four quarters do not make the full image" % tag)

    def test_raster_phong_flat(self):
        self.check_method("raster_phong_flat", "RASTER", "PHONG", "FLAT")

    def test_raster_phong_gouraud(self):
        self.check_method("raster_phong_gouraud", "RASTER", "PHONG", "GOURAUD")

    def test_raster_phong_phong_4spp(self):
        self.check_method("raster_phong_phong", "RASTER", "PHONG", "PHONG", samples=4)

    def test_raster_opengl(self):
        for shading in ("FLAT", "GOURAUD", "PHONG"):
            self.check_method("raster_opengl_" + shading.lower(), "RASTER", "OPENGL", shading)

    def test_raytrace(self):
        self.check_method("raytrace_phong", "RAYTRACE", "PHONG")
        self.check_method("raytrace_opengl_4spp", "RAYTRACE", "OPENGL", samples=4)

    def test_radiosity(self):
        self.check_method("radiosity", "RADIOSITY")

    def test_without_crop_blender_frames_the_region(self):
        scene = T.build_scene()
        scene.illum.method = "RAYTRACE"
        full = self.full(scene, "nocrop")
        h, w = full.shape[:2]
        part = self.region(scene, "nocrop", ODD, crop=False)
        x0, x1, y0, y1 = pixel_window(ODD, w, h)
        self.assertEqual(part.shape, full.shape)
        self.assertTrue(np.array_equal(part[y0:y1, x0:x1], full[y0:y1, x0:x1]))
        outside = np.ones(part.shape[:2], dtype=bool)
        outside[y0:y1, x0:x1] = False
        self.assertEqual(float(np.abs(part[outside]).max()), 0.0, "outside the region the frame is empty")

    def test_separate_process_renders_the_region(self):
        prefs = bpy.context.preferences.addons[T.ADDON.__name__].preferences
        scene = T.build_scene()
        scene.illum.method = "RAYTRACE"
        full = self.full(scene, "subprocess")
        h, w = full.shape[:2]
        prefs.use_subprocess = True
        try:
            part = self.region(scene, "subprocess", ODD)
        finally:
            prefs.use_subprocess = False
        self.assertTrue(render_module.last_stats.get("subprocess"), "the render did not go through the CLI")
        x0, x1, y0, y1 = pixel_window(ODD, w, h)
        self.assertEqual(part.shape, (y1 - y0, x1 - x0, 4))
        self.assertTrue(np.array_equal(part, full[y0:y1, x0:x1]),
                        "max difference %g" % float(np.abs(part - full[y0:y1, x0:x1]).max()))


if __name__ == "__main__":
    T.run([BorderRender])
