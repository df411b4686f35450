# SPDX-License-Identifier: MIT
"""The exporter: what reaches the scene file is what Blender shows, computed
independently here from Blender's own data; the file round-trips; bad values
get a clear report. Run by ctest inside Blender (see CMakeLists.txt)."""
import json
import math
import os
import sys
import unittest

import bpy
import numpy as np
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
capi = T.submodule("capi")
render = T.submodule("render")
OUT = T.out_dir("export")


def export_json(name, binary=False):
    return os.path.join(OUT, name + ".json"), T.export_json(OUT, name, binary_buffers=binary)


def evaluated_triangles(name):
    dg = bpy.context.evaluated_depsgraph_get()
    mesh = bpy.data.objects[name].evaluated_get(dg).data
    mesh.calc_loop_triangles()
    return len(mesh.loop_triangles), len(mesh.vertices)


def matrix_of(value):
    return [list(row) for row in value]


def mesh_of(doc, obj):
    """An object's mesh in the file: its own, or the shared one it is an instance of."""
    if "instance_of" in obj:
        return next(m for m in doc["meshes"] if m["name"] == obj["instance_of"])
    return obj["mesh"]


class Export(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        T.build_scene()
        cls.path, cls.doc = export_json("scene")
        cls.objects = {o["name"]: o for o in cls.doc["objects"]}

    def test_objects_modifiers_and_instances(self):
        names = set(self.objects)
        for n in ("Floor", "Sphere", "Cube", "Posts"):
            self.assertIn(n, names)
        instances = [n for n in names if n.startswith("PropsInstance")]
        self.assertEqual(len(instances), 2, names)
        for name in ("Sphere", "Cube", "Posts"):
            tris, _verts = evaluated_triangles(name)
            self.assertEqual(len(self.objects[name]["mesh"]["triangles"]) // 3, tris, name)
        # The array modifier: four copies of a 12-sided cylinder (12*2 side + 2*10 cap triangles).
        self.assertEqual(len(self.objects["Posts"]["mesh"]["triangles"]) // 3, 4 * (24 + 20))
        # Instances carry their empty's translation.
        offsets = sorted(round(self.objects[n]["transform"][0][3], 4) for n in instances)
        self.assertEqual(offsets, [0.2, 1.6])

    def test_several_materials_per_object(self):
        sphere = self.objects["Sphere"]
        self.assertEqual(sphere["materials"], ["Red", "Blue"])
        self.assertEqual(sorted(set(sphere["mesh"]["material_indices"])), [0, 1])

    def test_smooth_mesh_keeps_its_vertices_flat_mesh_keeps_face_normals(self):
        _tris, verts = evaluated_triangles("Sphere")
        self.assertEqual(len(self.objects["Sphere"]["mesh"]["positions"]) // 3, verts)
        # Every corner of a flat face carries that face's (polygon's) normal.
        dg = bpy.context.evaluated_depsgraph_get()
        mesh = bpy.data.objects["Cube"].evaluated_get(dg).data
        mesh.calc_loop_triangles()
        poly_normal = np.array([tuple(p.normal) for p in mesh.polygons])
        poly_smooth = np.array([p.use_smooth for p in mesh.polygons])
        tri_poly = np.array([t.polygon_index for t in mesh.loop_triangles])
        self.assertFalse(poly_smooth.any())
        cube = self.objects["Cube"]["mesh"]
        n = np.array(cube["normals"], dtype=np.float64).reshape(-1, 3)
        t = np.array(cube["triangles"]).reshape(-1, 3)
        face = poly_normal[tri_poly]
        for k in range(3):
            self.assertGreater(float((face * n[t[:, k]]).sum(axis=1).min()), 0.99999)

    def test_perspective_camera(self):
        cam = self.doc["camera"]
        self.assertEqual(cam.get("type", "perspective"), "perspective")
        self.assertEqual(cam["resolution"], [160, 120])
        # Sensor fit AUTO on a landscape frame: the 36 mm sensor spans the width.
        half_x = math.atan(36.0 / (2.0 * 35.0))
        expected = math.degrees(2.0 * math.atan(math.tan(half_x) * 120.0 / 160.0))
        self.assertAlmostEqual(cam["fov_y"], expected, places=4)
        self.assertAlmostEqual(cam["near"], 0.1, places=6)
        self.assertAlmostEqual(cam["far"], bpy.data.cameras["Camera"].clip_end, places=3)
        m = np.array(cam["matrix"])
        self.assertTrue(np.allclose(m[:3, 3], (0.0, -7.0, 4.0), atol=1e-5))
        world = np.array(matrix_of(bpy.data.objects["Camera"].matrix_world))
        self.assertTrue(np.allclose(m, world, atol=1e-5))

    def test_lights(self):
        lights = {l["type"]: l for l in self.doc["lights"]}
        self.assertEqual(sorted(lights), ["directional", "point", "spot"])
        self.assertTrue(np.allclose(lights["point"]["position"], (2.0, -2.0, 3.0), atol=1e-6))
        self.assertTrue(np.allclose(lights["point"]["color"], np.array((1.0, 0.95, 0.9)) * 0.6, atol=1e-6))
        sun = bpy.data.objects["Sun"]
        down = sun.matrix_world.to_3x3() @ Vector((0.0, 0.0, -1.0))
        self.assertTrue(np.allclose(lights["directional"]["direction"], down.normalized(), atol=1e-5))
        spot = lights["spot"]
        self.assertAlmostEqual(spot["cutoff"], 25.0, places=4)
        c = math.cos(math.radians(25.0))
        self.assertAlmostEqual(spot["exponent"], math.log(0.5) / math.log(c + (1.0 - c) * 0.3 / 2.0), places=3)

    def test_world_and_material_defaults(self):
        self.assertTrue(np.allclose(self.doc["ambient"], (0.08, 0.08, 0.1), atol=1e-6))
        self.assertTrue(np.allclose(self.doc["background"], (0.08, 0.08, 0.1), atol=1e-6))
        red = {m["name"]: m for m in self.doc["materials"]}["Red"]
        self.assertTrue(np.allclose(red["kd"], (0.8, 0.1, 0.1), atol=1e-6))
        # ks = specular * (1 - roughness), n = 2 / roughness^4 - 2 (export/material.py).
        self.assertTrue(np.allclose(red["ks"], (0.35, 0.35, 0.35), atol=1e-6))
        self.assertAlmostEqual(red["n"], 2.0 / 0.3 ** 4 - 2.0, places=2)

    def test_collection_instances_share_one_mesh(self):
        # The collection instanced twice is one shared mesh (the Ico's
        # triangles, once) and two instances of it with their own transforms
        # and materials (issue 15).
        instances = [o for o in self.doc["objects"] if o["name"].startswith("PropsInstance")]
        self.assertEqual(len(self.doc.get("meshes", [])), 1, self.doc.get("meshes"))
        shared = self.doc["meshes"][0]
        self.assertTrue(all(o.get("instance_of") == shared["name"] and "mesh" not in o for o in instances))
        self.assertEqual(len(shared["triangles"]) // 3, len(bpy.data.objects["Ico"].data.polygons))  # all triangles
        self.assertTrue(all(o["material"] == "Red" for o in instances), instances)

    def test_round_trip(self):
        scene = capi.Scene.load(self.path)
        again = os.path.join(OUT, "again.json")
        scene.save(again, binary_buffers=False)
        with open(again, encoding="utf-8") as f:
            self.assertEqual(json.load(f), self.doc)
        info = scene.info()
        self.assertEqual(info.object_count, len(self.doc["objects"]))
        self.assertEqual(info.light_count, 3)
        self.assertEqual(info.triangle_count,
                         sum(len(mesh_of(self.doc, o)["triangles"]) // 3 for o in self.doc["objects"]))
        scene.close()

    def test_binary_buffers(self):
        path, doc = export_json("binary", binary=True)
        self.assertTrue(os.path.isfile(os.path.splitext(path)[0] + ".bin"))
        self.assertIn("uri", doc["objects"][0]["mesh"]["positions"])
        a, b = capi.Scene.load(path), capi.Scene.load(self.path)
        self.assertEqual(a.info().triangle_count, b.info().triangle_count)
        a.close()
        b.close()


class OrthographicCamera(unittest.TestCase):
    def test_ortho_height_spans_the_fitted_width(self):
        T.build_scene(camera="ORTHO")
        _path, doc = export_json("ortho")
        self.assertEqual(doc["camera"]["type"], "orthographic")
        self.assertAlmostEqual(doc["camera"]["ortho_height"], 7.0 * 120.0 / 160.0, places=5)


class BadValues(unittest.TestCase):
    def setUp(self):
        T.build_scene()

    def assert_clear_failure(self, material_name, field):
        with self.assertRaises(RuntimeError) as ctx:
            bpy.ops.render.render()
        message = str(ctx.exception)
        self.assertIn("Material '%s'" % material_name, message)
        self.assertIn(field, message)
        self.assertNotIn("Traceback", message)
        self.assertEqual(render.last_stats.get("error", "")[:5], "Illum")

    def test_negative_shininess_set_from_python(self):
        mat = bpy.data.materials["Red"]
        mat.illum.kd = (0.8, 0.1, 0.1)  # the first edit stores the derived values
        mat.illum["n"] = -5.0  # an ID property write bypasses the slider's range
        self.assertLess(mat.illum.n, 0)
        self.assert_clear_failure("Red", "n")

    def test_nan_diffuse(self):
        mat = bpy.data.materials["Blue"]
        mat.illum.ks = (0.1, 0.1, 0.1)
        mat.illum["kd"] = (float("nan"), 0.5, 0.5)
        self.assert_clear_failure("Blue", "kd")

    def test_reflectance_above_one_from_export(self):
        mat = bpy.data.materials["Gold"]
        mat.illum.n = 10.0
        mat.illum["ks"] = (1.5, 0.5, 0.5)
        path = os.path.join(OUT, "bad.json")
        with self.assertRaises(RuntimeError) as ctx:
            bpy.ops.export_scene.illum(filepath=path)
        self.assertIn("Material 'Gold'", str(ctx.exception))
        self.assertFalse(os.path.exists(path), "no partial file")

    def test_slider_clamps_to_the_format_range(self):
        mat = bpy.data.materials["Red"]
        mat.illum.kd = (2.0, -1.0, 0.5)
        self.assertEqual(tuple(mat.illum.kd), (1.0, 0.0, 0.5))


if __name__ == "__main__":
    T.run([Export, OrthographicCamera, BadValues])
