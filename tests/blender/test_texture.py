# SPDX-License-Identifier: MIT
"""Image textures from Blender (issue 14; blender_addon/export/material.py):
an Image Texture node linked into the Principled Base Color is exported as
the material's kd_texture with the mesh's per-corner UVs; packed and
generated images are written out beside the scene file; a Mapping node
becomes the texture's uv_transform; node set-ups the exporter cannot follow
give a warning naming the material; F12 renders the
texture as `illum render` does on the export, and the image shows where its
UV coordinates put it. Run by ctest inside Blender (see CMakeLists.txt)."""
import json
import math
import os
import subprocess
import sys
import unittest

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
OUT = T.out_dir("texture")
CLI = os.environ.get("ILLUM_CLI", "")

# The quadrants of a 2 x 2 image, Blender's pixel order (bottom row first).
BOTTOM_LEFT, BOTTOM_RIGHT, TOP_LEFT, TOP_RIGHT = (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 1)


def quadrant_image(name, colorspace="sRGB"):
    """A generated 2 x 2 image (no file: the exporter must write it out)."""
    image = bpy.data.images.new(name, 2, 2, alpha=False)
    image.colorspace_settings.name = colorspace
    image.pixels[:] = [c for rgb in (BOTTOM_LEFT, BOTTOM_RIGHT, TOP_LEFT, TOP_RIGHT) for c in (*rgb, 1.0)]
    return image


def textured_material(name, image, metallic=0.0):
    mat = T.principled(name, (0.3, 0.3, 0.3), metallic=metallic, roughness=1.0, specular=0.0)
    tree = mat.node_tree
    tex = tree.nodes.new("ShaderNodeTexImage")
    tex.image = image
    tex.interpolation = "Closest"
    tree.links.new(tex.outputs["Color"], tree.nodes["Principled BSDF"].inputs["Base Color"])
    return mat, tex


def plane_scene(material):
    """A 2 x 2 plane (UVs (0,0)-(1,1) over it) filling an orthographic view,
    lit by ambient light only, so that a pixel is its texel (the test's
    setUp cleared the scene)."""
    bpy.ops.mesh.primitive_plane_add(size=2.0)
    plane = bpy.context.object
    plane.data.materials.append(material)
    bpy.ops.object.camera_add(location=(0.0, 0.0, 5.0))
    cam = bpy.context.object
    cam.data.type = "ORTHO"
    cam.data.ortho_scale = 2.0
    scene = bpy.context.scene
    scene.camera = cam
    scene.render.resolution_x = scene.render.resolution_y = 64
    scene.world = scene.world or bpy.data.worlds.new("World")
    scene.world.use_nodes = False
    scene.world.color = (1.0, 1.0, 1.0)  # ambient 1: the colour is the texel
    return plane


def export(name):
    T.submodule("export.scene")  # the add-on is loaded
    return os.path.join(OUT, name + ".json"), T.export_json(OUT, name)


def export_warnings():
    scene_module = T.submodule("export.scene")
    exported = scene_module.export_depsgraph(bpy.context.evaluated_depsgraph_get())
    try:
        return list(exported.warnings)
    finally:
        exported.close()


class TextureExport(unittest.TestCase):
    def setUp(self):
        T.clear_scene()

    def test_generated_image_is_written_beside_the_scene_with_corner_uvs(self):
        mat, _ = textured_material("Quadrants", quadrant_image("quadrants"))
        plane_scene(mat)
        path, doc = export("generated")
        (m,) = doc["materials"]
        tex = m["kd_texture"]
        self.assertEqual(tex["color_space"], "srgb")
        self.assertEqual(tex["wrap"], "repeat")
        self.assertFalse(os.path.isabs(tex["uri"]))
        self.assertTrue(os.path.isfile(os.path.join(os.path.dirname(path), tex["uri"])), tex["uri"])
        self.assertEqual(m["kd"], [1.0, 1.0, 1.0])  # the image is the colour
        mesh = doc["objects"][0]["mesh"]
        uvs = mesh["uvs"]
        count = uvs["count"] if isinstance(uvs, dict) else len(uvs)
        triangles = mesh["triangles"]
        triangle_values = triangles["count"] if isinstance(triangles, dict) else len(triangles)
        self.assertEqual(count, 2 * triangle_values)  # u, v per corner

    def test_image_file_on_disk_is_referenced_where_it_is(self):
        source = quadrant_image("on_disk")
        file = os.path.join(OUT, "images", "on_disk.png")
        os.makedirs(os.path.dirname(file), exist_ok=True)
        source.filepath_raw = file
        source.file_format = "PNG"
        source.save()
        image = bpy.data.images.load(file)
        mat, _ = textured_material("OnDisk", image)
        plane_scene(mat)
        path, doc = export("on_disk")
        self.assertEqual(doc["materials"][0]["kd_texture"]["uri"], "images/on_disk.png")

    def test_packed_image_is_written_out(self):
        source = quadrant_image("to_pack")
        file = os.path.join(OUT, "to_pack.png")
        source.filepath_raw = file
        source.file_format = "PNG"
        source.save()
        image = bpy.data.images.load(file)
        image.pack()
        os.remove(file)  # only the packed copy is left
        mat, _ = textured_material("Packed", image)
        plane_scene(mat)
        sub = os.path.join(OUT, "packed")
        os.makedirs(sub, exist_ok=True)
        path = os.path.join(sub, "packed.json")
        self.assertEqual(bpy.ops.export_scene.illum(filepath=path), {"FINISHED"})
        with open(path, encoding="utf-8") as f:
            uri = json.load(f)["materials"][0]["kd_texture"]["uri"]
        self.assertTrue(os.path.isfile(os.path.join(sub, uri)), uri)

    def test_non_color_image_is_raw_and_extend_is_clamp(self):
        mat, tex = textured_material("Data", quadrant_image("data", colorspace="Non-Color"))
        tex.extension = "EXTEND"
        plane_scene(mat)
        _, doc = export("raw")
        self.assertEqual(doc["materials"][0]["kd_texture"]["color_space"], "raw")
        self.assertEqual(doc["materials"][0]["kd_texture"]["wrap"], "clamp")

    def test_unfollowable_node_setups_warn_naming_the_material(self):
        mat, tex = textured_material("Noisy", quadrant_image("noisy"))
        tree = mat.node_tree
        noise = tree.nodes.new("ShaderNodeTexNoise")
        tree.links.new(noise.outputs["Color"], tree.nodes["Principled BSDF"].inputs["Base Color"])
        tree.links.new(tex.outputs["Color"], tree.nodes["Principled BSDF"].inputs["Roughness"])
        plane_scene(mat)
        warnings = export_warnings()
        self.assertTrue(any("Material 'Noisy'" in w and "Base Color" in w and "Noise" in w for w in warnings),
                        warnings)
        self.assertTrue(any("Material 'Noisy'" in w and "Roughness" in w for w in warnings), warnings)
        _, doc = export("noisy")
        self.assertNotIn("kd_texture", doc["materials"][0])

    def test_mapping_node_becomes_the_textures_uv_transform(self):
        # Blender's Mapping node, Point type: R(S v) + L (R the XYZ Euler
        # rotation). Closed form for a quarter turn about z, scale (2, 3)
        # and location (0.5, 0.25): u' = -3 v + 0.5, v' = 2 u + 0.25.
        mat, tex = textured_material("Mapped", quadrant_image("mapped"))
        mapping = mapped(mat, tex, location=(0.5, 0.25, 0.0), rotation=(0.0, 0.0, math.pi / 2), scale=(2.0, 3.0, 1.0))
        plane_scene(mat)
        self.assertFalse([w for w in export_warnings() if "Mapping" in w])
        _, doc = export("mapped")
        rows = doc["materials"][0]["kd_texture"]["uv_transform"]
        self.assertTrue(np.allclose(rows, [[0.0, -3.0, 0.5], [2.0, 0.0, 0.25]], atol=1e-6), rows)
        # Texture type is the Point map's inverse: the two compose to the identity.
        mapping.vector_type = "TEXTURE"
        _, doc = export("mapped_texture")
        inverse = np.array(doc["materials"][0]["kd_texture"]["uv_transform"] + [[0.0, 0.0, 1.0]])
        forward = np.array(rows + [[0.0, 0.0, 1.0]])
        self.assertTrue(np.allclose(forward @ inverse, np.eye(3), atol=1e-6), forward @ inverse)
        # An identity mapping writes nothing.
        mapping.vector_type = "POINT"
        for name in ("Location", "Rotation"):
            mapping.inputs[name].default_value = (0.0, 0.0, 0.0)
        mapping.inputs["Scale"].default_value = (1.0, 1.0, 1.0)
        _, doc = export("mapped_identity")
        self.assertNotIn("uv_transform", doc["materials"][0]["kd_texture"])

    def test_mapping_node_it_cannot_follow_warns_naming_the_material(self):
        mat, tex = textured_material("Driven", quadrant_image("driven"))
        mapping = mapped(mat, tex, scale=(2.0, 2.0, 1.0))
        value = mat.node_tree.nodes.new("ShaderNodeCombineXYZ")
        mat.node_tree.links.new(value.outputs["Vector"], mapping.inputs["Scale"])
        plane_scene(mat)
        warnings = export_warnings()
        self.assertTrue(any("Material 'Driven'" in w and "Mapping" in w for w in warnings), warnings)
        _, doc = export("driven")
        self.assertNotIn("uv_transform", doc["materials"][0]["kd_texture"])
        mat.node_tree.links.remove(mapping.inputs["Scale"].links[0])
        mapping.inputs["Scale"].default_value = (2.0, 0.0, 1.0)  # collapses the image onto a line
        warnings = export_warnings()
        self.assertTrue(any("Material 'Driven'" in w and "onto a line" in w for w in warnings), warnings)


def mapped(mat, tex, location=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0)):
    """A Mapping node on a UV Map node between `tex` and its coordinates."""
    tree = mat.node_tree
    mapping = tree.nodes.new("ShaderNodeMapping")
    mapping.inputs["Location"].default_value = location
    mapping.inputs["Rotation"].default_value = rotation
    mapping.inputs["Scale"].default_value = scale
    uv = tree.nodes.new("ShaderNodeUVMap")
    tree.links.new(uv.outputs["UV"], mapping.inputs["Vector"])
    tree.links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
    return mapping


def link_image(mat, image, socket):
    """An Image Texture node of `image` linked into the Principled `socket`."""
    tree = mat.node_tree
    tex = tree.nodes.new("ShaderNodeTexImage")
    tex.image = image
    tex.interpolation = "Closest"
    tree.links.new(tex.outputs["Color"], tree.nodes["Principled BSDF"].inputs[socket])
    return tex


def emitting_material(name, roughness=0.25, strength=3.0):
    """Black plastic whose Specular and Emission Color are images."""
    mat = T.principled(name, (0.0, 0.0, 0.0), roughness=roughness, specular=0.5)
    mat.node_tree.nodes["Principled BSDF"].inputs["Emission Strength"].default_value = strength
    link_image(mat, quadrant_image(name + "_specular", colorspace="Non-Color"), "Specular")
    link_image(mat, quadrant_image(name + "_emission"), "Emission")
    return mat


class TextureSlots(unittest.TestCase):
    """Images into Specular and Emission Color (issue 14: ks and emission
    textures; Roughness is warned about, see material.py)."""

    def setUp(self):
        T.clear_scene()

    def test_specular_and_emission_images_become_ks_and_emission_textures(self):
        plane_scene(emitting_material("Glow"))
        _, doc = export("slots")
        (m,) = doc["materials"]
        self.assertNotIn("kd_texture", m)
        self.assertEqual(m["ks_texture"]["color_space"], "raw")  # Non-Color data
        self.assertEqual(m["emission_texture"]["color_space"], "srgb")
        # The image is the Specular value: ks = 1 x (1 - roughness); the
        # emission colour is the image, times the strength.
        self.assertTrue(np.allclose(m["ks"], [0.75] * 3, atol=1e-6), m["ks"])
        self.assertTrue(np.allclose(m["emission"], [3.0] * 3, atol=1e-6), m["emission"])
        self.assertIn("uvs", doc["objects"][0]["mesh"])  # UVs without a kd texture too

    def test_specular_image_on_a_metal_warns_naming_the_material(self):
        mat = T.principled("Brushed", (0.9, 0.6, 0.3), metallic=1.0, roughness=0.3)
        link_image(mat, quadrant_image("brushed", colorspace="Non-Color"), "Specular")
        plane_scene(mat)
        warnings = export_warnings()
        self.assertTrue(any("Material 'Brushed'" in w and "Specular" in w and "metal" in w for w in warnings),
                        warnings)
        _, doc = export("brushed")
        self.assertNotIn("ks_texture", doc["materials"][0])

    def test_f12_shows_the_emission_image_times_its_strength(self):
        plane_scene(emitting_material("Lamp", strength=0.5))
        bpy.context.scene.world.color = (0.0, 0.0, 0.0)  # no ambient: black kd, no lights, only emission
        s = bpy.context.scene.illum
        s.method, s.model, s.shading = "RASTER", "OPENGL", "PHONG"
        f12 = T.render_f12(os.path.join(OUT, "emission_f12.exr"))  # rows bottom-up
        for (x, y), rgb in (((16, 16), BOTTOM_LEFT), ((47, 16), BOTTOM_RIGHT), ((16, 47), TOP_LEFT),
                            ((47, 47), TOP_RIGHT)):
            got = f12[y, x, :3]
            self.assertTrue(np.allclose(got, np.array(rgb) * 0.5, atol=0.02),
                            "pixel %d,%d: %s, expected %s x 0.5" % (x, y, got, rgb))


class TextureRender(unittest.TestCase):
    def setUp(self):
        T.clear_scene()

    def ray_trace_quadrants(self, mat, name, expected):
        """F12 (ray traced, Phong) of the plane_scene of `mat`, with the pixel
        centres a quarter in from each corner (bottom-left, bottom-right,
        top-left, top-right) of the colours `expected`: the texel's colour
        (bilinear blending reaches 0.25 of the neighbours there; the quadrant
        centres are texel centres, exact). Returns the image."""
        plane_scene(mat)
        s = bpy.context.scene.illum
        s.method, s.shading = "RAYTRACE", "PHONG"
        f12 = T.render_f12(os.path.join(OUT, name + "_f12.exr"))  # rows bottom-up
        for (x, y), rgb in zip(((16, 16), (47, 16), (16, 47), (47, 47)), expected):
            got = f12[y, x, :3]
            self.assertTrue(np.allclose(got, rgb, atol=0.05), "pixel %d,%d: %s, expected %s" % (x, y, got, rgb))
        return f12

    def test_f12_shows_each_texel_where_its_uvs_put_it_and_equals_illum_render(self):
        mat, _ = textured_material("Quadrants", quadrant_image("quadrants_render"))
        f12 = self.ray_trace_quadrants(mat, "quadrants", (BOTTOM_LEFT, BOTTOM_RIGHT, TOP_LEFT, TOP_RIGHT))
        path, _ = export("quadrants_render")
        proc = subprocess.run([CLI, "render", path, "-o", os.path.join(OUT, "quadrants_cli.exr"), "--quiet"],
                              capture_output=True, text=True)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        cli = T.load_exr(os.path.join(OUT, "quadrants_cli.exr"))
        self.assertLessEqual(float(np.abs(f12[..., :3] - cli[..., :3]).max()), 1e-6)

    def test_f12_shows_the_image_where_a_mapping_node_moves_it(self):
        # Scale -1 in x and location 1 (Point: u' = 1 - u, v' = v): the image
        # mirrored left to right, by the Mapping node's documented formula.
        mat, tex = textured_material("Mirrored", quadrant_image("mirrored_render"))
        mapped(mat, tex, location=(1.0, 0.0, 0.0), scale=(-1.0, 1.0, 1.0))
        self.ray_trace_quadrants(mat, "mirrored", (BOTTOM_RIGHT, BOTTOM_LEFT, TOP_RIGHT, TOP_LEFT))


if __name__ == "__main__":
    T.run([TextureExport, TextureSlots, TextureRender])
