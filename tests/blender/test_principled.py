# SPDX-License-Identifier: MIT
"""The Principled BSDF mapping (README "How Blender's data is mapped",
blender_addon/export/material.py), one test per row of the table: each
builds the material in Blender, exports the scene through the add-on (the C
ABI and the scene writer) and checks the exported material against the
formula, computed here from the Principled inputs. Run by ctest inside
Blender (see CMakeLists.txt)."""
import math
import os
import sys
import unittest

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
OUT = T.out_dir("principled")

GOLD = (1.0, 0.766, 0.336)
GLASS = (0.95, 0.97, 1.0)


def principled(name, base, metallic=0.0, roughness=0.5, specular=0.5, transmission=0.0, ior=1.45,
               emission=(0.0, 0.0, 0.0), strength=1.0):
    mat = T.principled(name, base, metallic=metallic, roughness=roughness, specular=specular)
    node = mat.node_tree.nodes["Principled BSDF"]
    node.inputs["Transmission"].default_value = transmission
    node.inputs["IOR"].default_value = ior
    node.inputs["Emission"].default_value = (*emission, 1.0)
    node.inputs["Emission Strength"].default_value = strength
    return mat


def export_materials(specs):
    """Each material (name, base colour, principled() options) on a cube of
    its own in an empty scene; the exported scene's materials by name."""
    T.clear_scene()
    materials = [principled(name, base, **options) for name, base, options in specs]
    for i, mat in enumerate(materials):
        bpy.ops.mesh.primitive_cube_add(location=(3.0 * i, 0.0, 0.0))
        bpy.context.object.data.materials.append(mat)
    bpy.ops.object.camera_add(location=(0.0, -10.0, 0.0), rotation=(math.pi / 2, 0.0, 0.0))
    bpy.context.scene.camera = bpy.context.object
    return {m["name"]: m for m in T.export_json(OUT, "principled_%d" % len(materials))["materials"]}


def rgb_of(value):
    """A scene-file colour: a number is grey."""
    return [value] * 3 if isinstance(value, (int, float)) else list(value)


class PrincipledMapping(unittest.TestCase):
    def assertRgb(self, actual, expected, places=5):
        for a, e in zip(rgb_of(actual), expected):
            self.assertAlmostEqual(a, e, places=places, msg="%s != %s" % (actual, expected))

    def test_base_colour_metallic_and_transmission_give_the_diffuse_weight(self):
        # kd = base (1 - metallic) (1 - transmission): a half metal, a half
        # glass and a full glass, whose diffuse lobe vanishes.
        base = (0.8, 0.4, 0.2)
        mats = export_materials([("HalfMetal", base, dict(metallic=0.5)),
                                 ("HalfGlass", base, dict(transmission=0.5)),
                                 ("Glass", base, dict(transmission=1.0))])
        self.assertRgb(mats["HalfMetal"]["kd"], [c * 0.5 for c in base])
        self.assertRgb(mats["HalfGlass"]["kd"], [c * 0.5 for c in base])
        self.assertRgb(mats["Glass"]["kd"], [0.0, 0.0, 0.0])

    def test_specular_and_roughness_give_ks_and_n(self):
        # ks = mix(specular, base, metallic) (1 - r); n = 2/r^4 - 2 in [1, 1000].
        base = (0.2, 0.6, 0.9)
        mats = export_materials([("Plastic", base, dict(specular=0.4, roughness=0.5)),
                                 ("Metal", base, dict(metallic=1.0, roughness=0.3)),
                                 ("Mirror", base, dict(roughness=0.0))])
        self.assertRgb(mats["Plastic"]["ks"], [0.4 * 0.5] * 3)
        self.assertAlmostEqual(mats["Plastic"]["n"], 2.0 / 0.5 ** 4 - 2.0, places=3)
        self.assertRgb(mats["Metal"]["ks"], [c * 0.7 for c in base])
        self.assertAlmostEqual(mats["Metal"]["n"], 2.0 / 0.3 ** 4 - 2.0, places=2)
        self.assertEqual(mats["Mirror"]["n"], 1000.0)

    def test_emission_times_strength_gives_emission(self):
        mats = export_materials([("Lamp", (0.8, 0.8, 0.8), dict(emission=(1.0, 0.5, 0.25), strength=4.0))])
        self.assertRgb(mats["Lamp"]["emission"], [4.0, 2.0, 1.0])

    def test_metal_reflects_its_base_colour(self):
        # reflect = metallic (1 - roughness) in the base colour: gold
        # reflects gold, not white; a dielectric reflects nothing of its own.
        mats = export_materials([("Gold", GOLD, dict(metallic=1.0, roughness=0.0)),
                                 ("RoughGold", GOLD, dict(metallic=1.0, roughness=0.4)),
                                 ("Plastic", (0.8, 0.1, 0.1), dict())])
        self.assertRgb(mats["Gold"]["reflect"], GOLD)
        self.assertRgb(mats["RoughGold"]["reflect"], [0.6 * c for c in GOLD])
        self.assertIsInstance(mats["Gold"]["reflect"], list)  # a colour, not a grey number
        self.assertRgb(mats["Plastic"]["reflect"], [0.0] * 3)
        self.assertRgb(mats["Gold"]["kd"], [0.0] * 3)
        self.assertEqual(mats["Gold"]["transmit"], 0.0)

    def test_glass_transmits_with_fresnel_and_its_tint(self):
        # transmit = transmission (1 - metallic), ior, tint = base, Fresnel on:
        # the ray tracer then reflects F and transmits 1 - F, so the glass
        # reflects at grazing angles with reflect 0.
        mats = export_materials([("Glass", GLASS, dict(roughness=0.0, transmission=1.0, ior=1.5)),
                                 ("Opaque", (0.5, 0.5, 0.5), dict())])
        g = mats["Glass"]
        self.assertEqual(g["transmit"], 1.0)
        self.assertAlmostEqual(g["ior"], 1.5, places=6)
        self.assertRgb(g["tint"], GLASS)
        self.assertTrue(g["fresnel"])
        self.assertRgb(g["kd"], [0.0] * 3)
        self.assertRgb(g["reflect"], [0.0] * 3)
        self.assertFalse(mats["Opaque"]["fresnel"])
        self.assertEqual(mats["Opaque"]["transmit"], 0.0)
        self.assertRgb(mats["Opaque"]["tint"], [1.0] * 3)


if __name__ == "__main__":
    T.run([PrincipledMapping])
