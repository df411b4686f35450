# SPDX-License-Identifier: MIT
"""Shared set-up of the headless Blender tests (run inside Blender:
blender -b --factory-startup --python-exit-code 1 --python test_x.py).

The add-on is enabled from the build's staging folder ($ILLUM_ADDON_SCRIPTS,
the layout the zip unpacks to) or, without it, from the source tree; the
library from $ILLUM_LIBRARY. Scenes are built from Blender primitives.
"""
import json
import math
import os
import sys
import tempfile
import unittest

import bpy
import numpy as np

ADDON = None


def enable_addon():
    """Enables the add-on; returns its module."""
    global ADDON
    import addon_utils

    scripts = os.environ.get("ILLUM_ADDON_SCRIPTS", "")
    if scripts and os.path.isdir(os.path.join(scripts, "addons", "illum")):
        sys.path.insert(0, os.path.join(scripts, "addons"))
        name = "illum"
    else:
        sys.path.insert(0, os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
        name = "blender_addon"
    sys.dont_write_bytecode = True
    mod = addon_utils.enable(name, default_set=True, handle_error=None)
    if mod is None:
        raise RuntimeError("the add-on %s could not be enabled" % name)
    ADDON = mod
    return mod


def submodule(name):
    return sys.modules["%s.%s" % (ADDON.__name__, name)]


def out_dir(test_name):
    base = os.environ.get("ILLUM_TEST_OUT") or tempfile.mkdtemp(prefix="illum_blender_")
    d = os.path.join(base, test_name)
    os.makedirs(d, exist_ok=True)
    return d


def export_json(directory, name, **options):
    """File > Export > Illum Scene to <directory>/<name>.json with the
    operator's options (binary_buffers=True, ...); returns the scene file's
    JSON. Fails when the operator does not finish."""
    path = os.path.join(directory, name + ".json")
    result = bpy.ops.export_scene.illum(filepath=path, **options)
    assert result == {"FINISHED"}, result
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def screenshot_target(default_name):
    """The set-up of a script that takes a screenshot (in a window, under
    Xvfb: see make_screenshot.py): no splash screen, the add-on enabled.
    Returns the file to write: the argument after `--`, else default_name."""
    bpy.context.preferences.view.show_splash = False
    enable_addon()
    return os.path.abspath(sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else default_name)


def take_screenshot(path, area=None):
    """Writes Blender's window (or only `area` of it) to `path` and exits
    Blender with status 0: the end of a screenshot script."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    window = bpy.context.window_manager.windows[0]
    if area is None:
        with bpy.context.temp_override(window=window):
            bpy.ops.screen.screenshot(filepath=path)
    else:
        with bpy.context.temp_override(window=window, area=area, region=area.regions[-1]):
            bpy.ops.screen.screenshot_area(filepath=path)
    print("screenshot written to", path)
    sys.stdout.flush()
    os._exit(0)


def clear_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for coll in (bpy.data.meshes, bpy.data.materials, bpy.data.lights, bpy.data.cameras, bpy.data.collections):
        for item in list(coll):
            coll.remove(item)
    scene = bpy.context.scene
    scene.render.engine = "ILLUM"
    for prop in scene.illum.bl_rna.properties:  # each test starts from the defaults
        if prop.identifier != "rna_type":
            scene.illum.property_unset(prop.identifier)
    scene.render.film_transparent = False
    scene.render.resolution_x, scene.render.resolution_y = 160, 120
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.display_settings.display_device = "sRGB"
    return scene


def principled(name, base, metallic=0.0, roughness=0.5, specular=0.5):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    node = mat.node_tree.nodes["Principled BSDF"]
    node.inputs["Base Color"].default_value = (*base, 1.0)
    node.inputs["Metallic"].default_value = metallic
    node.inputs["Roughness"].default_value = roughness
    node.inputs["Specular"].default_value = specular
    return mat


def build_scene(camera="PERSP"):
    """A floor, a smooth subdivided sphere with two materials, a flat bevelled
    cube, an array of cylinders, a collection instanced twice, and a point, a
    sun and a spot light."""
    scene = clear_scene()
    red = principled("Red", (0.8, 0.1, 0.1), roughness=0.3)
    blue = principled("Blue", (0.1, 0.2, 0.8), roughness=0.6)
    grey = principled("Grey", (0.6, 0.6, 0.6), roughness=0.9)
    gold = principled("Gold", (0.9, 0.7, 0.2), metallic=0.5, roughness=0.4)

    bpy.ops.mesh.primitive_plane_add(size=8.0, location=(0, 0, 0))
    floor = bpy.context.active_object
    floor.name = "Floor"
    floor.data.materials.append(grey)

    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.8, location=(-1.2, 0.0, 0.8), segments=16, ring_count=8)
    sphere = bpy.context.active_object
    sphere.name = "Sphere"
    sphere.data.materials.append(red)
    sphere.data.materials.append(blue)
    for i, poly in enumerate(sphere.data.polygons):
        poly.material_index = 1 if poly.center.z > 0 else 0
        poly.use_smooth = True
    subsurf = sphere.modifiers.new("Subsurf", "SUBSURF")
    # The scene-file export evaluates for the viewport, F12 for rendering:
    # the same level in both, so both see the same mesh.
    subsurf.levels = subsurf.render_levels = 1

    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(1.0, 0.5, 0.5))
    cube = bpy.context.active_object
    cube.name = "Cube"
    cube.data.materials.append(gold)
    bevel = cube.modifiers.new("Bevel", "BEVEL")
    bevel.width = 0.1
    bevel.segments = 2

    bpy.ops.mesh.primitive_cylinder_add(radius=0.15, depth=0.6, location=(-2.0, -1.5, 0.3), vertices=12)
    cyl = bpy.context.active_object
    cyl.name = "Posts"
    cyl.data.materials.append(blue)
    arr = cyl.modifiers.new("Array", "ARRAY")
    arr.count = 4
    arr.relative_offset_displace = (2.5, 0.0, 0.0)

    # A collection instanced twice (instances in depsgraph.object_instances).
    coll = bpy.data.collections.new("Props")
    bpy.ops.mesh.primitive_ico_sphere_add(radius=0.25, subdivisions=1, location=(0, 0, 0.25))
    ico = bpy.context.active_object
    ico.name = "Ico"
    ico.data.materials.append(red)
    for c in list(ico.users_collection):
        c.objects.unlink(ico)
    coll.objects.link(ico)
    for i, loc in enumerate(((0.2, -1.6, 0.0), (1.6, -1.2, 0.0))):
        empty = bpy.data.objects.new("PropsInstance%d" % i, None)
        empty.instance_type = "COLLECTION"
        empty.instance_collection = coll
        empty.location = loc
        scene.collection.objects.link(empty)

    add_light("Point", "POINT", (2.0, -2.0, 3.0), (1.0, 0.95, 0.9), 0.6)
    add_light("Sun", "SUN", (0.0, 0.0, 5.0), (0.9, 0.9, 1.0), 0.3, rotation=(math.radians(30), 0.0, math.radians(20)))
    spot = add_light("Spot", "SPOT", (-2.0, -2.0, 4.0), (1.0, 1.0, 1.0), 0.7,
                     rotation=(math.radians(35), 0.0, math.radians(-45)))
    spot.data.spot_size = math.radians(50)
    spot.data.spot_blend = 0.3

    cam_data = bpy.data.cameras.new("Camera")
    cam = bpy.data.objects.new("Camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = (0.0, -7.0, 4.0)
    cam.rotation_euler = (math.radians(62), 0.0, 0.0)
    cam_data.lens = 35
    if camera == "ORTHO":
        cam_data.type = "ORTHO"
        cam_data.ortho_scale = 7.0
    scene.camera = cam
    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    scene.world.use_nodes = False
    scene.world.color = (0.08, 0.08, 0.1)
    return scene


def add_light(name, kind, location, color, intensity, rotation=(0.0, 0.0, 0.0)):
    data = bpy.data.lights.new(name, kind)
    data.color = color
    data.illum.intensity = intensity
    obj = bpy.data.objects.new(name, data)
    obj.location = location
    obj.rotation_euler = rotation
    bpy.context.scene.collection.objects.link(obj)
    return obj


def render_f12(path):
    """F12 in the background: renders and saves the Render Result as a 32-bit
    float EXR; returns its pixels (bottom-up, RGBA float32). Raises
    RuntimeError with the engine's report when the render fails."""
    scene = bpy.context.scene
    bpy.ops.render.render(write_still=False)
    settings = scene.render.image_settings
    settings.file_format = "OPEN_EXR"
    settings.color_depth = "32"
    settings.exr_codec = "ZIP"
    bpy.data.images["Render Result"].save_render(path)
    return load_exr(path)


def load_exr(path):
    image = bpy.data.images.load(path)
    try:
        px = np.empty(image.size[0] * image.size[1] * 4, dtype=np.float32)
        image.pixels.foreach_get(px)
        return px.reshape(image.size[1], image.size[0], 4)
    finally:
        bpy.data.images.remove(image)


def run(test_case_classes):
    """Runs the test cases; exits with status 1 on any failure."""
    suite = unittest.TestSuite()
    loader = unittest.TestLoader()
    for cls in test_case_classes:
        suite.addTests(loader.loadTestsFromTestCase(cls))
    result = unittest.TextTestRunner(verbosity=2, stream=sys.stdout).run(suite)
    ok = result.wasSuccessful()
    if under_ci() and result.skipped:
        # Under CI a skipped test is a failed one: it would pass by not running.
        for test, reason in result.skipped:
            print("FAIL (CI=true, skipping is failing): %s: %s" % (test.id(), reason))
        ok = False
    sys.stdout.flush()
    # Exit here either way: Blender's own exit status after the script is 1
    # whenever the last render failed, which the bad-value tests do on purpose.
    sys.exit(0 if ok else 1)


def under_ci():
    """True under CI (CI=true), where a test may not skip."""
    return os.environ.get("CI", "") in ("true", "1")
