# SPDX-License-Identifier: MIT
"""The zip installs as Preferences > Add-ons > Install takes it, and the
installed add-on renders with the library and CLI shipped inside it (no
ILLUM_LIBRARY / ILLUM_CLI). Run by ctest with BLENDER_USER_SCRIPTS set to a
scratch folder and ILLUM_ADDON_ZIP to the built zip."""
import os
import sys
import unittest

import addon_utils
import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

for var in ("ILLUM_LIBRARY", "ILLUM_CLI"):
    os.environ.pop(var, None)
ZIP = os.environ.get("ILLUM_ADDON_ZIP", "")


class Install(unittest.TestCase):
    def test_install_enable_render(self):
        if not os.path.isfile(ZIP):
            self.skipTest("ILLUM_ADDON_ZIP is not set to the built zip")
        scripts = os.environ.get("BLENDER_USER_SCRIPTS", "")
        self.assertTrue(scripts, "BLENDER_USER_SCRIPTS must point at a scratch folder")
        self.assertEqual(bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True), {"FINISHED"})
        installed = os.path.join(bpy.utils.user_resource("SCRIPTS", path="addons"), "illum")
        self.assertTrue(installed.startswith(os.path.abspath(scripts)), installed)
        self.assertTrue(os.path.isfile(os.path.join(installed, "lib", "libillum.so")))
        mod = addon_utils.enable("illum", default_set=True, handle_error=None)
        self.assertIsNotNone(mod)
        T.ADDON = mod
        capi = T.submodule("capi")
        self.assertEqual(os.path.dirname(capi.library_path()), os.path.join(installed, "lib"))
        render = T.submodule("render")
        self.assertEqual(os.path.dirname(render.find_cli()), os.path.join(installed, "bin"))
        T.build_scene()
        pixels = T.render_f12(os.path.join(T.out_dir("install"), "installed.exr"))
        self.assertGreater(float(pixels[..., :3].std()), 0.02)
        addon_utils.disable("illum", default_set=True)


if __name__ == "__main__":
    T.run([Install])
