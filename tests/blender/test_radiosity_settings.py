# SPDX-License-Identifier: MIT
"""The radiosity solver's accuracy settings (render.radiosity.link_error,
max_levels, cluster_distance, visibility_rays) from Blender: the add-on's
properties have the scene format's ranges (tests/scenes/README.md, written
out below: an independent reference) and the library's defaults
(illum_init_render_settings), the Advanced panel shows them, and values set
in Blender reach the C ABI's settings and the exported scene file.
Run by ctest inside Blender (see CMakeLists.txt)."""
import os
import sys
import unittest

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
capi = T.submodule("capi")
scene_export = T.submodule("export.scene")
OUT = T.out_dir("radiosity_settings")

# name in the scene file's render.radiosity -> (least, most), as the format's
# table gives them.
RANGES = {
    "link_error": (0.001, 1.0),
    "max_levels": (0, 10),
    "cluster_distance": (1.0, 100.0),
    "visibility_rays": (1, 64),
}
# Values other than the defaults, each inside its range.
VALUES = {"link_error": 0.05, "max_levels": 6, "cluster_distance": 7.5, "visibility_rays": 16}


def scene_with_camera():
    scene = T.clear_scene()
    bpy.ops.mesh.primitive_plane_add(size=4.0)
    bpy.ops.object.camera_add(location=(0.0, -6.0, 4.0), rotation=(0.95, 0.0, 0.0))
    scene.camera = bpy.context.active_object
    T.add_light("Lamp", "POINT", (1.0, -1.0, 3.0), (1.0, 1.0, 1.0), 1.0)
    scene.illum.method = "RADIOSITY"
    return scene


class RadiositySettings(unittest.TestCase):
    def setUp(self):
        self.scene = scene_with_camera()

    def test_properties_have_the_formats_ranges_and_the_librarys_defaults(self):
        defaults = capi.render_settings()
        for name, (least, most) in RANGES.items():
            prop = self.scene.illum.bl_rna.properties["radiosity_" + name]
            self.assertAlmostEqual(prop.hard_min, least, places=6, msg=name)
            self.assertAlmostEqual(prop.hard_max, most, places=6, msg=name)
            self.assertAlmostEqual(prop.default, getattr(defaults, "radiosity_" + name), places=6, msg=name)
            self.assertTrue(prop.description.startswith("Radiosity: "), name)

    def test_advanced_panel_shows_the_four_settings(self):
        panel = bpy.types.ILLUM_PT_radiosity_advanced
        self.assertEqual(panel.bl_parent_id, "ILLUM_PT_radiosity")
        self.assertEqual(set(panel.settings), {"radiosity_" + name for name in RANGES})

    def test_values_set_in_blender_reach_the_abi_and_the_scene_file(self):
        for name, value in VALUES.items():
            setattr(self.scene.illum, "radiosity_" + name, value)
        exported = scene_export.export_depsgraph(bpy.context.evaluated_depsgraph_get())
        try:
            settings = exported.scene.render_settings()  # illum_get_render_settings
        finally:
            exported.close()
        written = T.export_json(OUT, "set")["render"]["radiosity"]
        for name, value in VALUES.items():
            self.assertAlmostEqual(getattr(settings, "radiosity_" + name), value, places=6, msg=name)
            self.assertAlmostEqual(written[name], value, places=6, msg=name)

    def test_blender_clamps_a_value_outside_the_range(self):
        self.scene.illum.radiosity_visibility_rays = 1000
        self.scene.illum.radiosity_link_error = 0.0
        written = T.export_json(OUT, "clamped")["render"]["radiosity"]
        self.assertEqual(written["visibility_rays"], 64)
        self.assertAlmostEqual(written["link_error"], 0.001, places=6)


if __name__ == "__main__":
    T.run([RadiositySettings])
