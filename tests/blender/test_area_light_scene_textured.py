# SPDX-License-Identifier: MIT
"""Issue 14's must-show scene as the issue states it: test_area_light_scene.py's
tests (F12 with each method equals `illum render` on the export; the
ray-traced export against POV-Ray at the exact thresholds) with the floor's
Base Colour an Image Texture of a PNG file on its UV map. A separate ctest so
that a failure of the textured path does not hide the plain scene's results.
Run by ctest inside Blender (see CMakeLists.txt)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402
import test_area_light_scene as S  # noqa: E402

S.TEXTURED_FLOOR = True
S.OUT = T.out_dir("area_light_scene_textured")

if __name__ == "__main__":
    T.run([S.MustShowScene])
