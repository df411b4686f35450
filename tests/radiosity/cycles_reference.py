# Renders an Illum scene file's geometry with Blender's Cycles as an
# independent reference for the radiosity method: the same triangles, camera
# and resolution; diffuse-only materials whose albedo is kd and whose emitted
# radiance is the material's emission E (Cycles' Emission strength 1 shows as
# pixel value 1, as Illum's brightness B does); surfaces one-sided as
# Illum's patches are (the back of every face absorbs and emits nothing);
# linear EXR output with the Standard view transform, a 1-pixel box filter,
# no denoising, no adaptive sampling, no clamping, 128 bounces.
#
# Run (Blender 3.4):
#   blender -b --factory-startup --python-exit-code 1 -P tests/radiosity/cycles_reference.py -- \
#       tests/scenes/cornell_box.json out.exr --samples 4096 --seed 0 [--resolution 128 128]
#
# The committed references, 128 x 128, each the mean of two seeds' renders:
#   cornell_box_cycles_8192spp.exr: tests/scenes/cornell_box.json, --samples 4096, seeds 0 and 1;
#   cornell_blob_cycles_4096spp.exr: cornell_blob.json (make_cornell_blob.py), --samples 2048,
#       seeds 0 and 1 (27 and 12 minutes on the shared 2-core machine), averaged with
#       oiiotool blob_seed0.exr blob_seed1.exr --add --mulc 0.5 -d float --compression zip -o ...
#   cornell_box_cycles_direct_4096spp.exr: tests/scenes/cornell_box.json, --bounces 0 (the lamp's
#       light reflected once, nothing more), --samples 2048, seeds 0 and 1 (3.5 minutes each on
#       one thread), averaged as above. It reads 1-7 % low where the lamp is seen at grazing
#       angles (check_direct_light.py).
#
# Only what the radiosity references need is read: inline or buffer meshes,
# object transforms, materials' kd and emission, a perspective camera given
# by position/look_at/up or matrix. Lamps are not translated (the references
# light their scenes by emitting patches).
import argparse
import json
import math
import os
import struct
import sys

import bpy
from mathutils import Matrix, Vector


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(description="Cycles reference render of an Illum scene")
    p.add_argument("scene")
    p.add_argument("output")
    p.add_argument("--samples", type=int, default=4096)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--resolution", type=int, nargs=2, default=None)
    p.add_argument("--threads", type=int, default=0)
    # 0: direct light only (the emitters' light reflected once), to check
    # the two-pass display's first pass on its own.
    p.add_argument("--bounces", type=int, default=128)
    return p.parse_args(argv)


def read_array(value, folder, fmt):
    if isinstance(value, list):
        return value
    with open(os.path.join(folder, value["uri"]), "rb") as f:
        f.seek(value.get("byte_offset", 0))
        count = value["count"]
        return list(struct.unpack("<%d%s" % (count, fmt), f.read(4 * count)))


def camera_matrix(cam):
    if "matrix" in cam:
        return Matrix(cam["matrix"])
    eye, target, up = (Vector(cam[k]) for k in ("position", "look_at", "up"))
    back = (eye - target).normalized()
    right = up.cross(back).normalized()
    true_up = back.cross(right)
    m = Matrix.Identity(4)
    for row in range(3):
        m[row][0], m[row][1], m[row][2], m[row][3] = right[row], true_up[row], back[row], eye[row]
    return m


def make_material(spec):
    mat = bpy.data.materials.new(spec["name"])
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    kd = spec.get("kd", [0.8, 0.8, 0.8])
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (*kd, 1.0)
    diffuse.inputs["Roughness"].default_value = 0.0  # Lambert
    front = diffuse.outputs["BSDF"]
    emission = spec.get("emission", [0, 0, 0])
    if max(emission) > 0:
        em = nodes.new("ShaderNodeEmission")
        em.inputs["Color"].default_value = (*emission, 1.0)
        em.inputs["Strength"].default_value = 1.0
        add = nodes.new("ShaderNodeAddShader")
        links.new(diffuse.outputs["BSDF"], add.inputs[0])
        links.new(em.outputs["Emission"], add.inputs[1])
        front = add.outputs["Shader"]
    # Back faces: a black diffuse (absorbs everything, emits nothing).
    back = nodes.new("ShaderNodeBsdfDiffuse")
    back.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    geometry = nodes.new("ShaderNodeNewGeometry")
    mix = nodes.new("ShaderNodeMixShader")
    links.new(geometry.outputs["Backfacing"], mix.inputs["Fac"])
    links.new(front, mix.inputs[1])
    links.new(back.outputs["BSDF"], mix.inputs[2])
    links.new(mix.outputs["Shader"], out.inputs["Surface"])
    return mat


def build_scene(doc, folder):
    scene = bpy.context.scene
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    materials = {m["name"]: make_material(m) for m in doc["materials"]}
    for spec in doc["objects"]:
        mesh_spec = spec["mesh"]
        pos = read_array(mesh_spec["positions"], folder, "f")
        tri = read_array(mesh_spec["triangles"], folder, "I")
        verts = [tuple(pos[i:i + 3]) for i in range(0, len(pos), 3)]
        faces = [tuple(tri[i:i + 3]) for i in range(0, len(tri), 3)]
        mesh = bpy.data.meshes.new(spec["name"])
        mesh.from_pydata(verts, [], faces)
        names = spec["materials"] if "materials" in spec else [spec["material"]]
        for n in names:
            mesh.materials.append(materials[n])
        if "material_indices" in mesh_spec:
            idx = read_array(mesh_spec["material_indices"], folder, "I")
            mesh.polygons.foreach_set("material_index", idx)
        mesh.update()
        obj = bpy.data.objects.new(spec["name"], mesh)
        if "transform" in spec:
            obj.matrix_world = Matrix(spec["transform"])
        scene.collection.objects.link(obj)
    cam_spec = doc["camera"]
    cam_data = bpy.data.cameras.new("camera")
    cam_data.sensor_fit = "VERTICAL"
    cam_data.angle = math.radians(cam_spec.get("fov_y", 40.0))
    cam_data.clip_start = 0.01
    cam_data.clip_end = 1.0e6
    cam = bpy.data.objects.new("camera", cam_data)
    cam.matrix_world = camera_matrix(cam_spec)
    scene.collection.objects.link(cam)
    scene.camera = cam
    world = bpy.data.worlds.new("world")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.world = world
    return cam_spec.get("resolution", [640, 480])


def configure_render(args, resolution):
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = args.samples
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.seed = args.seed
    c.max_bounces = c.diffuse_bounces = args.bounces
    c.glossy_bounces = c.transmission_bounces = c.volume_bounces = c.transparent_max_bounces = 0
    c.sample_clamp_direct = c.sample_clamp_indirect = 0.0
    c.caustics_reflective = c.caustics_refractive = False
    c.blur_glossy = 0.0
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0
    if args.threads > 0:
        scene.render.threads_mode = "FIXED"
        scene.render.threads = args.threads
    w, h = args.resolution or resolution
    scene.render.resolution_x, scene.render.resolution_y = w, h
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    settings = scene.render.image_settings
    settings.file_format = "OPEN_EXR"
    settings.color_depth = "32"
    settings.color_mode = "RGB"
    settings.exr_codec = "ZIP"


def main():
    args = parse_args()
    with open(args.scene) as f:
        doc = json.load(f)
    resolution = build_scene(doc, os.path.dirname(os.path.abspath(args.scene)))
    configure_render(args, resolution)
    scene = bpy.context.scene
    scene.render.filepath = os.path.abspath(args.output)
    bpy.ops.render.render(write_still=True)
    print("cycles_reference: wrote %s (%d samples, seed %d)" % (args.output, args.samples, args.seed))


main()
