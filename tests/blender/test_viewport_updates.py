# SPDX-License-Identifier: MIT
"""The viewport's incremental updates, headless: each kind of edit is sent to
the kept library scene (or rebuilds it), and the image then equals the image
of a fresh export of the edited scene, so the kept scene is never stale.
Updates come from a depsgraph_update_post handler, as view_update gets them.
Run by ctest inside Blender."""
import os
import sys
import unittest

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
capi = T.submodule("capi")
render = T.submodule("render")
viewport = T.submodule("viewport")
scene_export = T.submodule("export.scene")
camera_export = T.submodule("export.camera")

W, H = 160, 120


def camera_desc():
    scene = bpy.context.scene
    dg = bpy.context.evaluated_depsgraph_get()
    return camera_export.camera_desc(scene.camera.evaluated_get(dg), W, H, [])


def fresh_image():
    dg = bpy.context.evaluated_depsgraph_get()
    ex = scene_export.export_depsgraph(dg, camera_desc=camera_desc(), for_viewport=True)
    try:
        return render.render_pixels(ex, W, H)
    finally:
        ex.close()


class Updates(unittest.TestCase):
    def setUp(self):
        T.build_scene()
        self.session = viewport.ViewportSession()
        dg = bpy.context.evaluated_depsgraph_get()
        self.session.exported = scene_export.export_depsgraph(dg, camera_desc=camera_desc(), for_viewport=True,
                                                              mesh_cache=self.session.mesh_cache)
        self.rebuilds = []
        bpy.app.handlers.depsgraph_update_post.append(self.on_update)

    def tearDown(self):
        bpy.app.handlers.depsgraph_update_post.remove(self.on_update)
        self.session.free()

    def on_update(self, _scene, depsgraph):
        self.rebuilds.append(self.session._apply_updates(depsgraph))

    def edit(self, fn):
        self.rebuilds.clear()
        fn()
        bpy.context.view_layer.update()
        self.assertTrue(self.rebuilds, "the edit should reach the depsgraph handler")
        return any(self.rebuilds)

    def kept_image(self):
        return render.render_pixels(self.session.exported, W, H)

    def test_material_edit_is_sent_not_rebuilt(self):
        rebuilt = self.edit(lambda: setattr(bpy.data.materials["Red"].illum, "kd", (0.1, 0.9, 0.1)))
        self.assertFalse(rebuilt)
        self.assertTrue(np.array_equal(self.kept_image(), fresh_image()))

    def test_light_edit_is_sent_not_rebuilt(self):
        def change():
            bpy.data.lights["Point"].color = (0.2, 0.4, 1.0)
            bpy.data.objects["Spot"].location.x += 0.5
        self.assertFalse(self.edit(change))
        self.assertTrue(np.array_equal(self.kept_image(), fresh_image()))

    def test_object_move_is_sent_not_rebuilt(self):
        self.assertFalse(self.edit(lambda: setattr(bpy.data.objects["Cube"], "location", (0.5, -0.5, 0.6))))
        self.assertTrue(np.array_equal(self.kept_image(), fresh_image()))

    def test_camera_move_sets_the_camera_only(self):
        self.assertFalse(self.edit(lambda: setattr(bpy.data.objects["Camera"], "location", (1.0, -6.0, 4.5))))
        # view_draw reads the view and sends it when it changed.
        self.session.exported.set_camera(camera_desc())
        self.assertTrue(np.array_equal(self.kept_image(), fresh_image()))

    def test_world_edit_is_sent(self):
        self.assertFalse(self.edit(lambda: setattr(bpy.context.scene.world, "color", (0.3, 0.1, 0.1))))
        self.assertTrue(np.array_equal(self.kept_image(), fresh_image()))

    def test_geometry_edit_is_sent_for_that_object_only(self):
        arrays_before = {k: id(v) for k, v in self.session.mesh_cache.items()}
        self.assertFalse(self.edit(lambda: setattr(bpy.data.objects["Sphere"].modifiers["Subsurf"], "levels", 2)),
                         "a modifier edit of a plain object is sent with illum_set_mesh, not exported again")
        # The other objects' arrays are the same objects; the sphere's are new.
        for k, v in self.session.mesh_cache.items():
            if k in arrays_before:
                self.assertEqual(id(v) == arrays_before[k], k[0] != "Sphere", k)
        self.assertTrue(np.array_equal(self.kept_image(), fresh_image()))
        info = self.session.exported.scene.info()
        self.assertEqual(info.triangle_count, self.session.exported.triangle_count)

    def test_mesh_data_edit_is_sent(self):
        def move_vertices():
            mesh = bpy.data.objects["Cube"].data
            for v in mesh.vertices:
                v.co.z += 0.25 * v.co.x
            mesh.update()
        self.assertFalse(self.edit(move_vertices))
        self.assertTrue(np.array_equal(self.kept_image(), fresh_image()))

    def test_geometry_edit_of_an_instanced_object_exports_again(self):
        def move_vertex():
            mesh = bpy.data.objects["Ico"].data  # in the collection instanced twice
            mesh.vertices[0].co.x += 0.1
            mesh.update()
        self.assertTrue(self.edit(move_vertex))

if __name__ == "__main__":
    T.run([Updates])
