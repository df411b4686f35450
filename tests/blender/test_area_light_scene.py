# SPDX-License-Identifier: MIT
"""Issue 14's must-show scene, built in Blender: a Principled glass ball, a
Principled gold ball and a floor under a square area light.

- F12 with each method (raster Phong and OpenGL, ray tracing, radiosity)
  equals `illum render` on the scene file the add-on exports (same library,
  same numbers: a regression net between the two paths, not a reference).
- The ray-traced export, compared with POV-Ray 3.7 (a reference nobody here
  wrote) through the add-on's Compare with POV-Ray operator, i.e. `illum
  compare` without --thresholds: no approximation reported, and the default
  exact thresholds pass (at most 0.1 % of pixels over 1/255, none over 5/255
  away from silhouettes), with the glass and the gold, and with the balls
  made Principled plastic (the area light alone). The gold's tinted
  highlight goes to POV-Ray as a filter layer over its texture, the glass's
  Fresnel-weighted shadow as a copy of its mesh that only shadow rays see
  (povray_compare/README.md says how and why).

The floor is plain here; test_area_light_scene_textured.py runs the same
tests with the issue's textured floor (a PNG file through an Image Texture
node on the plane's UV map: a smooth colour image, and checkerboards).
Run by ctest inside Blender (see CMakeLists.txt)."""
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
OUT = T.out_dir("area_light_scene")
CLI = os.environ.get("ILLUM_CLI", "")
TOLERANCE = 1e-3  # EXR half floats round by 2^-12 in [0, 1]; see test_render.py

GOLD = (1.0, 0.766, 0.336)  # Blender's gold preset base colour
TEXTURED_FLOOR = False  # test_area_light_scene_textured.py sets it
CHECKER_TEXELS = 64  # the floor image's size in texels (8 x 8 squares); ditto
FLOOR_IMAGE = "checker"  # or "smooth" (smooth_file); ditto


def principled(name, base, metallic=0.0, roughness=0.5, transmission=0.0, ior=1.45):
    mat = T.principled(name, base, metallic=metallic, roughness=roughness)
    node = mat.node_tree.nodes["Principled BSDF"]
    node.inputs["Transmission"].default_value = transmission
    node.inputs["IOR"].default_value = ior
    return mat


def png_file(path, size, colour_at):
    """A size x size PNG file of colour_at(x, y) written to `path` (an
    image file, as an artist's would be); the values stored as they are
    (sRGB-encoded 8-bit, as a painted image's are)."""
    image = bpy.data.images.new("floor_src", size, size, alpha=False)
    px = []
    for y in range(size):
        for x in range(size):
            px.extend((*colour_at(x, y), 1.0))
    image.pixels[:] = px
    image.filepath_raw = path
    image.file_format = "PNG"
    image.save()
    bpy.data.images.remove(image)
    return path


def checker_file(path, squares=8, size=64):
    """A checkerboard PNG file."""
    light, dark = (0.85, 0.82, 0.75), (0.25, 0.3, 0.35)
    cell = size // squares
    return png_file(path, size, lambda x, y: light if (x // cell + y // cell) % 2 == 0 else dark)


def smooth_file(path, size=32):
    """A smooth colour PNG file: one period of a sine across the image in
    each channel (red along u, green along v, blue a cosine of u - v; no
    mirror symmetry, so a flipped export would show), periodic across the
    repeat wrap and band-limited: a box filter w wide (in uv) scales such a
    wave by sinc(pi w), 1 - 0.16 % at one texel (w = 1/32), 1 - 2.6 % at
    four. So our filtered lookup and POV-Ray's point sample agree, which is
    what comparing with POV-Ray's unfiltered image_map needs."""
    def colour_at(x, y):
        u, v = 2 * math.pi * (x + 0.5) / size, 2 * math.pi * (y + 0.5) / size
        return 0.6 + 0.2 * math.sin(u), 0.55 + 0.2 * math.sin(v), 0.45 + 0.15 * math.cos(u - v)
    return png_file(path, size, colour_at)


def textured_floor(material):
    """The floor's Base Colour from an Image Texture of a PNG file on the
    plane's UV map (the primitive's UVs span the texture once)."""
    tree = material.node_tree
    tex = tree.nodes.new("ShaderNodeTexImage")
    if FLOOR_IMAGE == "smooth":
        path = smooth_file(os.path.join(OUT, "smooth.png"), size=CHECKER_TEXELS)
    else:
        path = checker_file(os.path.join(OUT, "checker.png"), size=CHECKER_TEXELS)
    tex.image = bpy.data.images.load(path)
    tree.links.new(tex.outputs["Color"], tree.nodes["Principled BSDF"].inputs["Base Color"])


def build_scene(glass_and_gold=True):
    """The must-show scene; glass_and_gold False puts two Principled plastic
    balls in their places (what the area light alone must get exactly)."""
    scene = T.clear_scene()
    scene.render.resolution_x, scene.render.resolution_y = 240, 160
    floor_mat = principled("Floor", (0.6, 0.6, 0.55), roughness=0.9)
    if TEXTURED_FLOOR:
        textured_floor(floor_mat)
    if glass_and_gold:
        glass = principled("Glass", (0.95, 0.97, 1.0), roughness=0.0, transmission=1.0, ior=1.45)
        gold = principled("Gold", GOLD, metallic=1.0, roughness=0.25)
    else:
        glass = principled("Blue", (0.1, 0.2, 0.8), roughness=0.3)
        gold = principled("Red", (0.8, 0.15, 0.1), roughness=0.5)

    bpy.ops.mesh.primitive_plane_add(size=10.0)
    bpy.context.active_object.name = "Floor"
    bpy.context.active_object.data.materials.append(floor_mat)
    for name, mat, x in (("GlassBall", glass, -0.75), ("GoldBall", gold, 0.85)):
        bpy.ops.mesh.primitive_uv_sphere_add(radius=0.7, location=(x, 0.0, 0.7), segments=48, ring_count=24)
        ball = bpy.context.active_object
        ball.name = name
        ball.data.materials.append(mat)
        for poly in ball.data.polygons:
            poly.use_smooth = True

    light = T.add_light("Area", "AREA", (0.8, -1.6, 3.2), (1.0, 1.0, 1.0), 0.9,
                        rotation=(math.radians(25), 0.0, 0.0))
    light.data.shape, light.data.size = "SQUARE", 1.0

    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    cam.location = (0.0, -6.5, 2.4)
    cam.rotation_euler = (math.radians(72), 0.0, 0.0)
    cam.data.lens = 40
    scene.camera = cam
    scene.world = scene.world or bpy.data.worlds.new("World")
    scene.world.use_nodes = False
    scene.world.color = (0.08, 0.09, 0.12)
    return scene


def cli_render(scene_path, image_path):
    proc = subprocess.run([CLI, "render", scene_path, "-o", image_path, "--quiet"], capture_output=True, text=True)
    if proc.returncode != 0:
        raise AssertionError("illum render failed (%d): %s" % (proc.returncode, proc.stderr.strip()))
    return T.load_exr(image_path)


class MustShowScene(unittest.TestCase):
    def setUp(self):
        self.scene = build_scene()

    def check_f12_equals_cli(self, tag, method, model="PHONG", shading="PHONG"):
        s = self.scene.illum
        s.method, s.model, s.shading = method, model, shading
        f12 = T.render_f12(os.path.join(OUT, tag + "_f12.exr"))
        scene_path = os.path.join(OUT, tag + ".json")
        self.assertEqual(bpy.ops.export_scene.illum(filepath=scene_path), {"FINISHED"})
        cli = cli_render(scene_path, os.path.join(OUT, tag + "_cli.exr"))
        diff = np.abs(f12[..., :3] - cli[..., :3])
        self.assertLessEqual(float(diff.max()), TOLERANCE, "%s: F12 and illum render differ by up to %g at %s"
                             % (tag, diff.max(), np.unravel_index(diff.argmax(), diff.shape)))
        return scene_path, cli

    def test_exported_scene_has_the_area_light_and_the_principled_mapping(self):
        path = os.path.join(OUT, "mapping.json")
        self.assertEqual(bpy.ops.export_scene.illum(filepath=path), {"FINISHED"})
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
        (light,) = doc["lights"]
        self.assertEqual(light["area"]["shape"], "rectangle")
        self.assertEqual(doc["render"]["area_samples"], 4)  # the default a user gets
        mats = {m["name"]: m for m in doc["materials"]}
        self.assertEqual(mats["Glass"]["transmit"], 1.0)
        self.assertTrue(mats["Glass"]["fresnel"])
        self.assertTrue(np.allclose(mats["Gold"]["reflect"], np.array(GOLD) * 0.75, atol=1e-5))

    def test_raster_phong_f12_equals_cli(self):
        self.check_f12_equals_cli("raster_phong", "RASTER")

    def test_raster_opengl_f12_equals_cli(self):
        self.check_f12_equals_cli("raster_opengl", "RASTER", model="OPENGL", shading="GOURAUD")

    def test_raytrace_f12_equals_cli(self):
        _path, img = self.check_f12_equals_cli("raytrace", "RAYTRACE")
        # The area light's penumbra: the shadow of the gold ball on the floor
        # has partly lit pixels between umbra and lit floor.
        self.assertGreater(float(img[..., :3].std()), 0.05)

    def test_radiosity_f12_equals_cli(self):
        self.check_f12_equals_cli("radiosity", "RADIOSITY")

    # 2026-12-17: 0.0057 % of pixels over 1/255 (2), none over 5/255, max
    # 4.4/255 away from silhouettes; before the ks filter layer and the
    # shadow caster: 5.3 % over 1/255, max 54/255.
    def test_raytraced_export_matches_povray_exactly(self):
        self.compare_with_povray("compare")

    def test_area_light_alone_matches_povray_exactly(self):
        # The same scene and light with opaque plastic balls: what the area
        # light's export (a cos^1 spot with a 4 x 4 area_light) gets alone.
        build_scene(glass_and_gold=False)
        self.compare_with_povray("compare_plastic")

    def run_povray_compare(self, tag):
        """The Compare with POV-Ray operator on the ray-traced scene: its
        report.json, and the folder holding the report's images."""
        bpy.context.scene.illum.method = "RAYTRACE"
        out = os.path.join(OUT, tag)
        result = bpy.ops.illum.compare_povray(directory=out, open_report=False)
        self.assertEqual(result, {"FINISHED"})
        with open(os.path.join(out, "report", "report.json"), encoding="utf-8") as f:
            report = json.load(f)
        self.assertEqual(report["approximations"], [], "the export approximates: %s" % report["approximations"])
        return report, os.path.join(out, "report")

    def compare_with_povray(self, tag):
        report, _folder = self.run_povray_compare(tag)
        self.assertTrue(report["exact"])
        m = report["metrics"]
        summary = "%.4f %% of pixels over 1/255, %d over 5/255, max %.1f/255" % (
            100 * m["fraction_over_1_255"], m["over_5_255"], m["max_diff_255"])
        print("POV-Ray comparison (%s):" % tag, summary)
        self.assertTrue(report["verdict"]["pass"], "POV-Ray comparison: %s; %s" % (summary, report["verdict"]))
        self.assertLessEqual(m["fraction_over_1_255"], 0.001, summary)
        self.assertEqual(m["over_5_255"], 0, summary)


# The glass test's known background: a wall 4 m behind the ball, red for
# x < 0 and blue for x > 0, lit by the world's ambient colour alone (no
# lamps, so no highlights), the same colour as the background.
AMBIENT = 0.5
WALL_Y = 4.0
RED, BLUE = (0.8, 0.1, 0.1), (0.1, 0.1, 0.8)
IOR = 1.45
MAX_DEPTH = 5  # the render setting's default


def fresnel(cos_i, n1, n2):
    """Unpolarised Fresnel reflectance (Born & Wolf 1.5.2); 1 past the critical angle."""
    sin_t = n1 / n2 * math.sqrt(max(0.0, 1.0 - cos_i * cos_i))
    if sin_t >= 1.0:
        return 1.0
    cos_t = math.sqrt(1.0 - sin_t * sin_t)
    rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t)
    rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i)
    return 0.5 * (rs * rs + rp * rp)


def analytic_radiance(o, d, use_fresnel=True, depth=0):
    """Whitted's recursion on the ideal scene (a unit sphere of glass at the
    origin, the wall, the background): closed-form intersections and Snell's
    law, F reflected and 1 - F transmitted at each surface (use_fresnel
    False: F = 0, all transmitted). Written here from the optics, not from
    the ray tracer."""
    o, d = np.asarray(o, float), np.asarray(d, float) / np.linalg.norm(d)
    b = np.dot(o, d)
    disc = b * b - (np.dot(o, o) - 1.0)
    t = None
    if disc > 0:
        for root in (-b - math.sqrt(disc), -b + math.sqrt(disc)):
            if root > 1e-6:
                t = root
                break
    if t is None:
        if d[1] > 0:
            x = o[0] + d[0] * (WALL_Y - o[1]) / d[1]
            return np.array(RED if x < 0 else BLUE) * AMBIENT
        return np.full(3, AMBIENT)
    p = o + t * d
    n = p / np.linalg.norm(p)
    entering = np.dot(d, n) < 0
    nf = n if entering else -n
    n1, n2 = (1.0, IOR) if entering else (IOR, 1.0)
    cos_i = -np.dot(d, nf)
    k = 1.0 - (n1 / n2) ** 2 * (1.0 - cos_i * cos_i)
    f = fresnel(cos_i, n1, n2) if use_fresnel or k < 0 else 0.0
    if depth >= MAX_DEPTH:
        return np.zeros(3)
    out = np.zeros(3)
    if f > 0:
        out += f * analytic_radiance(p + 1e-6 * nf, d + 2 * cos_i * nf, use_fresnel, depth + 1)
    if k >= 0 and f < 1:
        refr = (n1 / n2) * d + ((n1 / n2) * cos_i - math.sqrt(k)) * nf
        out += (1 - f) * analytic_radiance(p - 1e-6 * nf, refr, use_fresnel, depth + 1)
    return out


def build_glass_scene():
    scene = T.clear_scene()
    scene.render.resolution_x = scene.render.resolution_y = 128
    # Each half 30 m wide: the rays the test follows (reflected at grazing
    # incidence too) all reach it, as they reach the ideal wall.
    for name, colour, x in (("Red", RED, -15.0), ("Blue", BLUE, 15.0)):
        bpy.ops.mesh.primitive_plane_add(size=1.0, location=(x, WALL_Y, 0.0), rotation=(math.pi / 2, 0.0, 0.0))
        wall = bpy.context.active_object
        wall.scale = (30.0, 30.0, 1.0)
        wall.data.materials.append(principled(name, colour, roughness=1.0))
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0, segments=128, ring_count=64)
    ball = bpy.context.active_object
    ball.data.materials.append(principled("Glass", (1.0, 1.0, 1.0), roughness=0.0, transmission=1.0, ior=IOR))
    for poly in ball.data.polygons:
        poly.use_smooth = True
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.data.type, cam.data.ortho_scale = "ORTHO", 3.0
    cam.location, cam.rotation_euler = (0.0, -10.0, 0.0), (math.pi / 2, 0.0, 0.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.world = scene.world or bpy.data.worlds.new("World")
    scene.world.use_nodes = False
    scene.world.color = (AMBIENT,) * 3
    scene.illum.method = "RAYTRACE"
    return scene


class GlassBall(unittest.TestCase):
    """A Principled glass ball (Transmission 1, Roughness 0, IOR 1.45) in
    front of the red | blue wall, ray traced by F12 at the defaults, against
    the closed-form optics of a glass sphere (analytic_radiance)."""

    @classmethod
    def setUpClass(cls):
        build_glass_scene()
        cls.img = T.render_f12(os.path.join(OUT, "glass_ball.exr"))

    def pixel(self, x):
        """The rendered colour and the ray of the pixel nearest world x on the row through the centre."""
        n, scale = 128, 3.0
        col, row = int(round((x + scale / 2) / scale * n - 0.5)), n // 2
        wx, wz = -scale / 2 + (col + 0.5) * scale / n, -scale / 2 + (row + 0.5) * scale / n
        return self.img[row, col, :3].astype(float), (wx, -10.0, wz), (0.0, 1.0, 0.0)

    def test_the_wall_beside_the_ball_is_the_known_background(self):
        for x, colour in ((-1.35, RED), (1.35, BLUE)):
            got, _o, _d = self.pixel(x)
            self.assertTrue(np.allclose(got, np.array(colour) * AMBIENT, atol=2e-3), "%s at x=%g" % (got, x))

    def test_shows_what_is_behind_it_refracted(self):
        # A ball lens of n = 1.45 focuses 1.6 m from its centre; the wall is
        # 4 m behind: the image through the ball is inverted, so left of the
        # centre the ball shows the blue right half of the wall, and right
        # of it the red left half.
        for x, side in ((-0.3, 2), (0.3, 0)):
            got, o, d = self.pixel(x)
            expected = analytic_radiance(o, d)
            self.assertEqual(int(np.argmax(got)), side, "x=%g shows %s, not the far side's colour" % (x, got))
            self.assertTrue(np.allclose(got, expected, atol=0.003), "x=%g: %s, optics give %s" % (x, got, expected))

    def test_fresnel_reflection_rises_at_grazing_angles(self):
        # At 64 degrees' incidence (x = 0.9) F is 0.105, three times its 0.034
        # at normal incidence; the reflected ray reaches the wall's blue half.
        self.assertAlmostEqual(fresnel(1.0, 1.0, IOR), ((IOR - 1) / (IOR + 1)) ** 2, places=9)
        for x in (-0.9, 0.9, 0.0, 0.6):
            got, o, d = self.pixel(x)
            with_f = analytic_radiance(o, d)
            self.assertTrue(np.allclose(got, with_f, atol=0.003), "x=%g: %s, optics give %s" % (x, got, with_f))
        got, o, d = self.pixel(0.9)
        without_f = analytic_radiance(o, d, use_fresnel=False)
        self.assertGreater(float(np.abs(analytic_radiance(o, d) - without_f).max()), 0.03)
        self.assertGreater(float(np.abs(got - without_f).max()), 0.03,
                           "at grazing incidence the render shows no more reflection than without Fresnel")


if __name__ == "__main__":
    T.run([MustShowScene, GlassBall])
