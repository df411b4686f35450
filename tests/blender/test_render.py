# SPDX-License-Identifier: MIT
"""F12 through the add-on equals the CLI's render of the scene file the
add-on exports (same library, same numbers), for every method, model and
shading, with both camera kinds. Run by ctest:
blender -b --factory-startup --python-exit-code 1 --python test_render.py"""
import os
import subprocess
import sys
import unittest

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
OUT = T.out_dir("render")
CLI = os.environ.get("ILLUM_CLI", "")

# EXR holds half or full floats; a half has 11 significant bits, so values in
# [0,1] round by at most 2^-12 ~ 2.4e-4. Anything above 1e-3 is a real difference.
TOLERANCE = 1e-3


def cli_render(scene_path, image_path):
    proc = subprocess.run([CLI, "render", scene_path, "-o", image_path, "--quiet", "--transparent"], capture_output=True, text=True)
    if proc.returncode != 0:
        raise AssertionError("illum render failed (%d): %s" % (proc.returncode, proc.stderr.strip()))
    return T.load_exr(image_path)


class RenderMatchesCli(unittest.TestCase):
    def check(self, tag, camera="PERSP", method="RASTER", model="PHONG", shading="GOURAUD", samples=1,
              transparent=False):
        scene = T.build_scene(camera)
        scene.render.film_transparent = transparent
        s = scene.illum
        s.method, s.model, s.shading, s.samples = method, model, shading, samples
        f12_path = os.path.join(OUT, tag + "_f12.exr")
        f12 = T.render_f12(f12_path)
        self.assertEqual(f12.shape, (120, 160, 4))
        scene_path = os.path.join(OUT, tag + ".json")
        self.assertEqual(bpy.ops.export_scene.illum(filepath=scene_path), {"FINISHED"})
        cli = cli_render(scene_path, os.path.join(OUT, tag + "_cli.exr"))
        hit = cli[..., 3] > 0.5
        self.assertGreater(hit.mean(), 0.3, "the scene should cover much of the frame")
        self.assertGreater(float(cli[..., :3][hit].std()), 0.02, "shading should vary across the surfaces")
        if transparent:
            # Premultiplied: the background's share taken out (render.py).
            bg = np.array(bpy.context.scene.world.color, dtype=np.float32)
            expected = np.concatenate((np.maximum(cli[..., :3] - (1.0 - cli[..., 3:]) * bg, 0.0), cli[..., 3:]), axis=2)
        else:
            # An opaque film: the library's colour everywhere, alpha 1.
            expected = np.concatenate((cli[..., :3], np.ones_like(cli[..., 3:])), axis=2)
        diff = np.abs(f12 - expected)
        self.assertLessEqual(float(diff.max()), TOLERANCE,
                             "%s: F12 and illum render differ by up to %g at %s"
                             % (tag, diff.max(), np.unravel_index(diff.argmax(), diff.shape)))

    def test_transparent_film(self):
        self.check("raster_transparent", shading="PHONG", samples=4, transparent=True)

    def test_raster_phong_model_each_shading(self):
        for shading in ("FLAT", "GOURAUD", "PHONG"):
            with self.subTest(shading=shading):
                self.check("raster_phong_" + shading.lower(), shading=shading)

    def test_raster_opengl_model(self):
        for shading in ("GOURAUD", "PHONG"):
            with self.subTest(shading=shading):
                self.check("raster_opengl_" + shading.lower(), model="OPENGL", shading=shading)

    def test_orthographic_camera(self):
        self.check("raster_ortho", camera="ORTHO", shading="PHONG")

    def test_supersampled(self):
        self.check("raster_samples4", samples=4, shading="PHONG")

    def test_raytrace(self):
        self.check("raytrace", method="RAYTRACE")

    def test_raytrace_ortho(self):
        self.check("raytrace_ortho", camera="ORTHO", method="RAYTRACE")

    def test_radiosity(self):
        self.check("radiosity", method="RADIOSITY")


if __name__ == "__main__":
    T.run([RenderMatchesCli])
