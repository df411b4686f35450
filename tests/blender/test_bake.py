# SPDX-License-Identifier: MIT
"""Radiosity bake: the operator writes the solution into a float colour
attribute on each mesh, undoably and touching nothing else; and Compare with
POV-Ray exports the Blender scene, runs illum compare and loads the images
(a scene made in Blender renders the same in POV-Ray). Run by ctest inside
Blender."""
import json
import os
import sys
import unittest

import bmesh
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
capi = T.submodule("capi")
operators = T.submodule("operators")
scene_export = T.submodule("export.scene")
OUT = T.out_dir("bake")


def cornell_like():
    """A box open to the camera with an emissive ceiling patch."""
    scene = T.build_scene()
    for name in ("Point", "Sun", "Spot"):
        bpy.data.objects.remove(bpy.data.objects[name], do_unlink=True)
    lamp = T.principled("Lamp", (0.8, 0.8, 0.8))
    lamp.illum.emission = (5.0, 5.0, 5.0)
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=(0.0, 0.0, 3.0))
    ceiling = bpy.context.active_object
    ceiling.name = "Lamp"
    ceiling.rotation_euler = (3.14159265, 0.0, 0.0)
    ceiling.data.materials.append(lamp)
    scene.illum.method = "RADIOSITY"
    return scene


def illum_material(name, kd, emission):
    """A material with these Illum values (no highlight)."""
    mat = T.principled(name, kd)
    props = mat.illum
    props.kd, props.ks, props.emission = kd, (0.0, 0.0, 0.0), emission
    props.initialized = True
    return mat


def furnace_box(kd, emission):
    """Only a closed cube seen from inside (its faces turned inwards), every
    face emitting `emission` with reflectance `kd`."""
    scene = T.build_scene()
    for obj in list(bpy.data.objects):
        if obj.type != "CAMERA":
            bpy.data.objects.remove(obj, do_unlink=True)
    bpy.ops.mesh.primitive_cube_add(size=4.0, location=(0.0, 0.0, 0.0))
    box = bpy.context.active_object
    box.name = "Box"
    mesh = box.data
    bm = bmesh.new()
    bm.from_mesh(mesh)
    bmesh.ops.reverse_faces(bm, faces=bm.faces)
    bm.to_mesh(mesh)
    bm.free()
    mesh.materials.append(illum_material("Furnace", kd, emission))
    scene.illum.method = "RADIOSITY"
    return scene, box


def baked_corners(mesh, attribute):
    attr = mesh.attributes.get(attribute)
    rgba = np.empty(len(mesh.loops) * 4, dtype=np.float32)
    attr.data.foreach_get("color", rgba)
    return attr, rgba.reshape(-1, 4)


class Bake(unittest.TestCase):
    def test_bake_writes_the_library_vertex_radiosity_at_each_corner(self):
        cornell_like()
        floor = bpy.data.objects["Floor"].data
        positions_before = np.empty(len(floor.vertices) * 3, dtype=np.float32)
        floor.vertices.foreach_get("co", positions_before)
        result = bpy.ops.illum.bake_radiosity(attribute="illum_radiosity")
        self.assertEqual(result, {"FINISHED"})
        attr, rgba = baked_corners(floor, "illum_radiosity")
        self.assertEqual((attr.domain, attr.data_type), ("CORNER", "FLOAT_COLOR"))

        # The same scene, exported again and solved through the C ABI
        # (illum_get_vertex_radiosity): each corner holds its vertex's value.
        exported = scene_export.export_depsgraph(bpy.context.evaluated_depsgraph_get())
        try:
            names = [owner for owner, _a in exported.mesh_objects]
            colors = capi.radiosity_vertex_colors(exported.scene, [a.vertex_count for _o, a in exported.mesh_objects])
            arrays = exported.mesh_objects[names.index("Floor")][1]
            expected = operators.corner_colors(floor, arrays, colors[names.index("Floor")])
        finally:
            exported.close()
        self.assertIsNotNone(expected)
        np.testing.assert_array_equal(rgba[:, :3], expected)
        self.assertTrue(np.all(rgba[:, 3] == 1.0))
        self.assertGreater(float(expected.max()), 0.0, "the floor under the lamp receives light")
        positions_after = np.empty_like(positions_before)
        floor.vertices.foreach_get("co", positions_after)
        self.assertTrue(np.array_equal(positions_before, positions_after), "geometry untouched")

    def test_furnace_box_bakes_emission_over_one_minus_reflectance(self):
        # A closed box, every face emitting E with reflectance rho: all light
        # stays in the box, so B = E + rho B everywhere, B = E / (1 - rho)
        # (closed form; the solver's own furnace test in tests/unit/radiosity
        # checks the same on its own meshes).
        kd, emission = (0.5, 0.25, 0.75), (0.5, 1.0, 0.25)
        _scene, box = furnace_box(kd, emission)
        self.assertEqual(bpy.ops.illum.bake_radiosity(attribute="illum_radiosity"), {"FINISHED"})
        _attr, rgba = baked_corners(box.data, "illum_radiosity")
        expected = np.array(emission) / (1.0 - np.array(kd))
        worst = np.abs(rgba[:, :3] / expected - 1.0).max()
        print("furnace: expected %s, baked min %s max %s, worst relative error %.2e"
              % (expected, rgba[:, :3].min(axis=0), rgba[:, :3].max(axis=0), worst))
        # Issue 13's target for radiosity: every vertex within 1 % of the closed form.
        self.assertLess(worst, 1e-2)


class Compare(unittest.TestCase):
    def test_compare_loads_both_images(self):
        T.build_scene()
        bpy.context.scene.illum.shading = "PHONG"  # POV-Ray's smooth triangles are Phong shading
        before = set(bpy.data.images.keys())
        result = bpy.ops.illum.compare_povray(directory=OUT, open_report=False)
        self.assertEqual(result, {"FINISHED"})
        self.assertTrue(os.path.isfile(os.path.join(OUT, "report", "report.json")))
        self.assertGreaterEqual(len(set(bpy.data.images.keys()) - before), 2, "both renders loaded")
        with open(os.path.join(OUT, "report", "report.json"), encoding="utf-8") as f:
            report = json.load(f)
        self.assertEqual(report["method"], "raster")
        self.assertEqual(report["objects"], 6)
        # Raster, Phong's model, Phong shading is exactly representable in
        # POV-Ray: away from silhouettes no pixel differs by more than 5/255.
        self.assertEqual(report["metrics"]["over_5_255"], 0, report["metrics"])


if __name__ == "__main__":
    T.run([Bake, Compare])
