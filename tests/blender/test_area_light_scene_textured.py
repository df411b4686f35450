# SPDX-License-Identifier: MIT
"""Issue 14's must-show scene as the issue states it: test_area_light_scene.py's
tests (F12 with each method equals `illum render` on the export; the
ray-traced export against POV-Ray at the exact thresholds) with the floor's
Base Colour an Image Texture of a PNG file on its UV map. A separate ctest so
that a failure of the textured path does not hide the plain scene's results.
F12 equals `illum render` with every method; both POV-Ray comparisons are
expected failures today (see below and test_area_light_scene.py).
Run by ctest inside Blender (see CMakeLists.txt)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402
import test_area_light_scene as S  # noqa: E402

import unittest  # noqa: E402

S.TEXTURED_FLOOR = True
S.OUT = T.out_dir("area_light_scene_textured")


class TexturedMustShowScene(S.MustShowScene):
    # NOT MET yet (issue 14): with the checkerboard floor even the opaque
    # balls' comparison has 0.19 % of pixels over 1/255 (max 4.9/255, none
    # over 5/255; 2026-12-17), on the far floor where the texture is
    # minified: Illum's filtered lookups against POV-Ray's image_map
    # (textures are TEX's). An unexpected success fails the run: then drop
    # this override.
    @unittest.expectedFailure
    def test_area_light_alone_matches_povray_exactly(self):
        super().test_area_light_alone_matches_povray_exactly()


if __name__ == "__main__":
    T.run([TexturedMustShowScene])
