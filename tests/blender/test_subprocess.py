# SPDX-License-Identifier: MIT
"""Renders in a separate process (the add-on preference): the image equals
the in-process one, and a renderer that crashes is a report, not the end of
Blender. Run by ctest inside Blender."""
import os
import stat
import subprocess
import sys
import unittest

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
OUT = T.out_dir("subprocess")


def prefs():
    return bpy.context.preferences.addons[T.ADDON.__name__].preferences


class SeparateProcess(unittest.TestCase):
    def tearDown(self):
        prefs().use_subprocess = False
        prefs().cli_path = ""

    def test_same_image_as_in_process(self):
        scene = T.build_scene()
        scene.illum.shading = "PHONG"
        inproc = T.render_f12(os.path.join(OUT, "inprocess.exr"))
        prefs().use_subprocess = True
        separate = T.render_f12(os.path.join(OUT, "separate.exr"))
        self.assertEqual(inproc.shape, separate.shape)
        self.assertLessEqual(float(np.abs(inproc - separate).max()), 1e-3)
        self.assertGreater(float(separate[..., 3].mean()), 0.3)

    def test_crashing_renderer_is_a_report(self):
        T.build_scene()
        fake = os.path.join(OUT, "crashing_illum")
        with open(fake, "w") as f:
            f.write("#!/bin/sh\nkill -SEGV $$\n")
        os.chmod(fake, os.stat(fake).st_mode | stat.S_IEXEC)
        saved = os.environ.pop("ILLUM_CLI", None)
        try:
            prefs().use_subprocess = True
            prefs().cli_path = fake
            with self.assertRaises(RuntimeError) as ctx:
                bpy.ops.render.render()
        finally:
            if saved is not None:
                os.environ["ILLUM_CLI"] = saved
        self.assertIn("signal 11", str(ctx.exception))
        # Blender is still here and renders in process again.
        prefs().use_subprocess = False
        self.assertGreater(float(T.render_f12(os.path.join(OUT, "after.exr"))[..., 3].mean()), 0.3)


class RenderFarm(unittest.TestCase):
    """`blender -b file.blend -f N` with the add-on enabled by --addons, as a
    render farm runs it, gives the image the add-on renders here."""

    def test_background_frame_render(self):
        scripts = os.environ.get("ILLUM_ADDON_SCRIPTS", "")
        if not os.path.isdir(os.path.join(scripts, "addons", "illum")):
            self.skipTest("needs the staged add-on (ILLUM_ADDON_SCRIPTS)")
        scene = T.build_scene()
        scene.illum.shading = "PHONG"
        here = T.render_f12(os.path.join(OUT, "farm_reference.exr"))
        blend = os.path.join(OUT, "farm.blend")
        bpy.ops.wm.save_as_mainfile(filepath=blend)
        env = dict(os.environ, BLENDER_USER_SCRIPTS=scripts)
        frame = os.path.join(OUT, "farm_####")
        proc = subprocess.run([bpy.app.binary_path, "-b", blend, "--addons", "illum", "-E", "ILLUM",
                               "-o", frame, "-F", "OPEN_EXR", "-f", "1"],
                              env=env, capture_output=True, text=True, timeout=300)
        self.assertEqual(proc.returncode, 0, proc.stdout[-2000:] + proc.stderr[-2000:])
        farm = T.load_exr(os.path.join(OUT, "farm_0001.exr"))
        self.assertLessEqual(float(np.abs(farm - here).max()), 1e-3)


if __name__ == "__main__":
    T.run([SeparateProcess, RenderFarm])
