# SPDX-License-Identifier: MIT
"""A radiosity render whose solve stops at its iteration limit (issue 13,
"honest reports"): F12 still shows the image, and the render's report
carries the library's warning with the bound it reached, in-process (the C
ABI's ILLUM_STATUS_NOT_CONVERGED) and in a separate process (the CLI's exit
status 8). A solve with room to converge warns of nothing. Run by ctest
inside Blender."""
import os
import sys
import unittest

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
render = T.submodule("render")
OUT = T.out_dir("radiosity_report")


def prefs():
    return bpy.context.preferences.addons[T.ADDON.__name__].preferences


class RadiosityReport(unittest.TestCase):
    def render_radiosity(self, tag, max_iterations, subprocess):
        prefs().use_subprocess = subprocess
        try:
            scene = T.build_scene()
            scene.illum.method = "RADIOSITY"
            scene.illum.radiosity_max_iterations = max_iterations
            render.last_stats.clear()
            pixels = T.render_f12(os.path.join(OUT, tag + ".exr"))
        finally:
            prefs().use_subprocess = False
        hit = pixels[..., 3] > 0.5
        self.assertGreater(hit.mean(), 0.3, "%s: the image was written" % tag)
        self.assertGreater(float(pixels[..., :3][hit].mean()), 0.01, "%s: and is not black" % tag)
        return render.last_stats.get("warnings", [])

    def check_stopped(self, subprocess):
        warnings = self.render_radiosity("stopped_%d" % subprocess, 2, subprocess)
        self.assertTrue(any("stopped after 2 sweeps" in w for w in warnings), warnings)
        self.assertTrue(any("reached" in w for w in warnings), warnings)

    def test_stopped_solve_warns_in_process(self):
        self.check_stopped(False)

    def test_stopped_solve_warns_in_a_separate_process(self):
        self.check_stopped(True)

    def test_converged_solve_does_not_warn(self):
        self.assertEqual(self.render_radiosity("converged", 1000, False), [])


if __name__ == "__main__":
    T.run([RadiosityReport])
