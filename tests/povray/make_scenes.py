#!/usr/bin/env python3
"""Writes the reference scenes tests/scenes/*.json (except cornell_box.json,
which the radiosity method owns). Each scene is small (320x240) and shows one
thing the POV-Ray comparison must get right; together they cover every
method, both models, every shading, every light kind with attenuation, a
mirror and glass. Run it again after changing a scene here:
    python3 tests/povray/make_scenes.py
"""
import json
import math
import os
import struct
import zlib

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes")


def r6(x):
    return float(f"{x:.6g}")


def uv_sphere(cx, cy, cz, radius, segments=32, rings=16, normals=True):
    pos, nrm, tris = [], [], []
    for j in range(rings + 1):
        theta = math.pi * j / rings
        for i in range(segments + 1):
            phi = 2 * math.pi * i / segments
            n = (math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta))
            pos += [r6(cx + radius * n[0]), r6(cy + radius * n[1]), r6(cz + radius * n[2])]
            nrm += [r6(c) for c in n]
    row = segments + 1
    for j in range(rings):
        for i in range(segments):
            a, b = j * row + i, j * row + i + 1
            c, d = (j + 1) * row + i, (j + 1) * row + i + 1
            if j != 0:
                tris += [a, c, b]
            if j != rings - 1:
                tris += [b, c, d]
    mesh = {"positions": pos, "triangles": tris}
    if normals:
        mesh["normals"] = nrm
    return mesh


def grid(x0, y0, x1, y1, z, nx, ny):
    """A grid in the plane z facing +Z."""
    pos, tris = [], []
    for j in range(ny + 1):
        for i in range(nx + 1):
            pos += [r6(x0 + (x1 - x0) * i / nx), r6(y0 + (y1 - y0) * j / ny), r6(z)]
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i
            tris += [a, a + 1, a + nx + 2, a, a + nx + 2, a + nx + 1]
    return {"positions": pos, "triangles": tris}


def wall(x0, x1, y, z0, z1, nx, nz):
    """A vertical grid in the plane y facing -Y (towards a camera at -Y)."""
    pos, tris = [], []
    for j in range(nz + 1):
        for i in range(nx + 1):
            pos += [r6(x0 + (x1 - x0) * i / nx), r6(y), r6(z0 + (z1 - z0) * j / nz)]
    for j in range(nz):
        for i in range(nx):
            a = j * (nx + 1) + i
            tris += [a, a + nx + 2, a + 1, a, a + nx + 1, a + nx + 2]
    return {"positions": pos, "triangles": tris}


def box(cx, cy, cz, hx, hy, hz):
    """A box with flat faces (separate vertices per face, outward)."""
    pos, nrm, tris = [], [], []
    faces = [((1, 0, 0), (0, 1, 0), (0, 0, 1)), ((-1, 0, 0), (0, -1, 0), (0, 0, 1)),
             ((0, 1, 0), (-1, 0, 0), (0, 0, 1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
             ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0))]
    h = (hx, hy, hz)
    c = (cx, cy, cz)
    for n, u, v in faces:
        base = len(pos) // 3
        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            p = [c[k] + h[k] * (n[k] + su * u[k] + sv * v[k]) for k in range(3)]
            pos += [r6(x) for x in p]
            nrm += [float(x) for x in n]
        tris += [base, base + 1, base + 2, base, base + 2, base + 3]
    return {"positions": pos, "triangles": tris, "normals": nrm}


def torus(cx, cy, cz, major, minor, segments=40, sides=20):
    pos, tris = [], []
    for i in range(segments):
        u = 2 * math.pi * i / segments
        for j in range(sides):
            v = 2 * math.pi * j / sides
            r = major + minor * math.cos(v)
            pos += [r6(cx + r * math.cos(u)), r6(cy + r * math.sin(u)), r6(cz + minor * math.sin(v))]
    for i in range(segments):
        for j in range(sides):
            a = i * sides + j
            b = ((i + 1) % segments) * sides + j
            c = ((i + 1) % segments) * sides + (j + 1) % sides
            d = i * sides + (j + 1) % sides
            tris += [a, b, c, a, c, d]
    return {"positions": pos, "triangles": tris}


CAMERA = {"position": [0, -7, 2.6], "look_at": [0, 0, 0.8], "up": [0, 0, 1], "fov_y": 38,
          "resolution": [320, 240]}


def floor_object(material="floor", n=16):
    return {"name": "floor", "material": material, "mesh": grid(-4, -3, 4, 5, 0, n, n)}


def write_png(path, width, height, rgb_rows):
    """An 8-bit RGB PNG (its values sRGB-encoded, as image files are)."""
    raw = b"".join(b"\x00" + bytes(row) for row in rgb_rows)

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def tiles_texture():
    """textures/tiles.png: 8 x 8 texels of colours that change from texel to
    texel (a checker of two hues over a gradient)."""
    rows = []
    for y in range(8):
        row = []
        for x in range(8):
            odd = (x + y) % 2
            row += [40 + 25 * x, 200 - 20 * y, 60 + 150 * odd]
        rows.append(row)
    os.makedirs(os.path.join(OUT, "textures"), exist_ok=True)
    write_png(os.path.join(OUT, "textures", "tiles.png"), 8, 8, rows)


def textured_floor(material, x0=-4, y0=-3, x1=4, y1=5, n=8):
    """floor_object's grid with per-corner uvs: the texture once over it."""
    mesh = grid(x0, y0, x1, y1, 0, n, n)
    pos, uvs = mesh["positions"], []
    for v in mesh["triangles"]:
        uvs += [r6((pos[3 * v] - x0) / (x1 - x0)), r6((pos[3 * v + 1] - y0) / (y1 - y0))]
    mesh["uvs"] = uvs
    return {"name": "textured floor", "material": material, "mesh": mesh}


def textured_scenes(point, spheres):
    """The image-texture scenes (issue 14): magnified textures, where POV-Ray's
    bilinear image_map and our filtered lookup are the same filter."""
    tiles_texture()
    tiles = {"name": "tiles", "kd": [1, 1, 1], "ks": [0.3, 0.3, 0.3], "n": 20,
             "kd_texture": {"uri": "textures/tiles.png", "color_space": "srgb", "wrap": "repeat"}}
    write("raster_phong_texture", scene(
        (0.15, 0.15, 0.15), [tiles, RED], [point],
        [textured_floor("tiles"), spheres[0]],
        {"method": "raster", "model": "phong", "shading": "phong"},
        note="An sRGB image texture on the floor's kd through per-corner UVs, Phong shading: POV-Ray's uv_mapping "
             "image_map."))
    mirror = {"name": "mirror", "kd": [0.05, 0.05, 0.05], "ks": [0.6, 0.6, 0.6], "n": 60, "reflect": 0.85}
    write("raytrace_texture", scene(
        (0.15, 0.15, 0.15), [tiles, mirror], [point],
        [textured_floor("tiles"), {**spheres[0], "material": "mirror"}],
        {"method": "raytrace", "model": "phong", "max_depth": 3},
        note="Ray tracing a textured floor with shadows, seen directly and in a mirror ball (secondary rays' "
             "footprints: ray cones)."))


def scene(ambient, materials, lights, objects, render, camera=CAMERA, background=(0.05, 0.07, 0.1), note=""):
    s = {"illum": 1, "camera": camera, "ambient": list(ambient), "background": list(background),
         "materials": materials, "lights": lights, "objects": objects, "render": render}
    if note:
        s = {"x_about": note, **s}
    return s


FLOOR = {"name": "floor", "kd": [0.55, 0.55, 0.5]}
RED = {"name": "red plastic", "kd": [0.75, 0.12, 0.1], "ks": [0.5, 0.5, 0.5], "n": 30}
BLUE = {"name": "blue matte", "kd": [0.15, 0.3, 0.8]}
GOLD = {"name": "gold", "kd": [0.8, 0.6, 0.2], "ks": [0.4, 0.4, 0.4], "n": 12}


def write(name, s):
    with open(os.path.join(OUT, name + ".json"), "w") as f:
        json.dump(s, f, separators=(",", ":"))
        f.write("\n")


def main():
    spheres = [
        {"name": "sphere", "material": "red plastic", "mesh": uv_sphere(-0.9, 0.3, 1.0, 1.0)},
        {"name": "box", "material": "blue matte", "mesh": box(1.4, 0.6, 0.6, 0.6, 0.6, 0.6)},
    ]
    point = {"type": "point", "position": [3, -4, 5], "color": [1, 1, 1]}

    write("raster_phong_flat", scene(
        (0.15, 0.15, 0.15), [FLOOR, RED, BLUE], [point],
        [floor_object(), {"name": "faceted sphere", "material": "red plastic",
                          "mesh": uv_sphere(-0.9, 0.3, 1.0, 1.0, 16, 8, normals=False)}, spheres[1]],
        {"method": "raster", "model": "phong", "shading": "flat"},
        note="Phong's model, flat shading: every triangle one colour from its face normal."))

    write("raster_phong_gouraud", scene(
        (0.1, 0.1, 0.12), [FLOOR, RED, GOLD],
        [{"type": "point", "position": [2, -3, 3], "color": [1, 0.95, 0.9], "falloff": "linear"}],
        [floor_object(), spheres[0],
         {"name": "ring", "material": "gold", "mesh": torus(1.5, 0.8, 0.45, 0.8, 0.3)}],
        {"method": "raster", "model": "phong", "shading": "gouraud"},
        note="Phong's model with the seed's 1/d falloff, Gouraud shading (baked vertex colours in POV-Ray)."))

    write("raster_phong_phong", scene(
        (0.1, 0.1, 0.1), [FLOOR, RED, BLUE],
        [point, {"type": "spot", "position": [-1, -2, 4], "direction": [0.2, 0.45, -1], "cutoff": 28,
                 "exponent": 6, "color": [0.6, 0.6, 0.5]}],
        [floor_object(), spheres[0], spheres[1]],
        {"method": "raster", "model": "phong", "shading": "phong"},
        note="Phong's model, Phong shading (interpolated normals), a point light and a spotlight."))

    write("raster_opengl_flat", scene(
        (0.1, 0.1, 0.15),
        [{**FLOOR, "ka": [0.3, 0.3, 0.3]}, {**BLUE, "ka": [0.1, 0.2, 0.5]},
         {"name": "emissive", "kd": [0.2, 0.2, 0.2], "emission": [0.3, 0.1, 0.0]}],
        [{"type": "directional", "direction": [-0.4, 0.6, -0.7], "color": [0.9, 0.9, 0.8],
          "ambient": [0.05, 0.05, 0.05]}],
        [floor_object(), {"name": "box", "material": "blue matte", "mesh": box(0.8, 0.4, 0.7, 0.7, 0.7, 0.7)},
         {"name": "glowing sphere", "material": "emissive",
          "mesh": uv_sphere(-1.2, 0.5, 0.9, 0.9, 16, 8, normals=False)}],
        {"method": "raster", "model": "opengl", "shading": "flat"},
        note="OpenGL model, flat shading: a directional light with an ambient term, emission, ka."))

    write("raster_opengl_gouraud", scene(
        (0.05, 0.05, 0.05),
        [FLOOR, {**RED, "ks": [0.6, 0.5, 0.3], "ka": [0.3, 0.05, 0.05]}, GOLD],
        [{"type": "point", "position": [1.5, -2.5, 3], "color": [1, 1, 1], "ambient": [0.1, 0.1, 0.1],
          "attenuation": [0.5, 0.1, 0.05]},
         {"type": "spot", "position": [-2, -1, 3.5], "direction": [0.5, 0.3, -1], "cutoff": 35, "exponent": 3,
          "specular": [0.2, 0.2, 1.0], "attenuation": [1, 0.2, 0]}],
        [floor_object(), spheres[0], {"name": "ring", "material": "gold", "mesh": torus(1.5, 0.8, 0.45, 0.8, 0.3)}],
        {"method": "raster", "model": "opengl", "shading": "gouraud"},
        note="OpenGL model, Gouraud: attenuation, per-channel ks, a separate specular colour: all baked exactly."))

    write("raster_opengl_phong", scene(
        (0.08, 0.08, 0.08), [FLOOR, RED, GOLD],
        [{"type": "spot", "position": [0.5, -3, 4], "direction": [-0.1, 0.6, -0.8], "cutoff": 30, "exponent": 10,
          "color": [1, 1, 0.95], "attenuation": [0.4, 0.15, 0]},
         {"type": "point", "position": [-3, -2, 2], "color": [0.4, 0.5, 0.7], "attenuation": [0.3, 0, 0.05]}],
        [floor_object(), spheres[0], {"name": "ring", "material": "gold", "mesh": torus(1.5, 0.8, 0.45, 0.8, 0.3)}],
        {"method": "raster", "model": "opengl", "shading": "phong", "local_viewer": True},
        note="OpenGL model with the local viewer, Phong shading, a spotlight with linear and a point light "
             "with quadratic attenuation."))

    write("lights_attenuation", scene(
        (0.02, 0.02, 0.02), [FLOOR, {**BLUE, "ks": [0.3, 0.3, 0.3], "n": 20}],
        [{"type": "point", "position": [-2, -1, 1.5], "color": [1, 0.6, 0.3], "attenuation": [0.2, 0.3, 0.1]},
         {"type": "spot", "position": [2, -1, 3], "direction": [-0.3, 0.3, -1], "cutoff": 25, "exponent": 2,
          "color": [0.3, 0.6, 1], "attenuation": [0.5, 0.3, 0.02]},
         {"type": "directional", "direction": [0.3, 0.5, -1], "color": [0.15, 0.15, 0.15]}],
        [{"name": "floor", "material": "floor", "mesh": grid(-4, -3, 4, 5, 0, 48, 48)},
         {"name": "sphere", "material": "blue matte", "mesh": uv_sphere(0, 0.8, 0.8, 0.8, 48, 24)}],
        {"method": "raster", "model": "opengl", "shading": "phong", "local_viewer": True},
        note="Every light kind; the point light and the spotlight attenuate by kc + kl d + kq d^2 with real "
             "roots (POV-Ray: two co-located fades of opposite sign)."))

    write("eye_space_light", scene(
        (0.05, 0.05, 0.05), [FLOOR, RED, BLUE],
        [{"type": "point", "position": [0.3, 0.3, 0], "color": [1, 1, 1], "eye_space": True}],
        [floor_object(), spheres[0], spheres[1]],
        {"method": "raster", "model": "phong", "shading": "phong"},
        note="The miner's helmet light: a point light given in camera coordinates."))

    ortho = {"type": "orthographic", "position": [4, -5, 4], "look_at": [0, 0, 0.5], "up": [0, 0, 1],
             "ortho_height": 5, "resolution": [320, 240]}
    checker = grid(-3, -3, 3, 3, 0, 12, 12)
    checker["material_indices"] = [((i // 2) % 12 + (i // 24)) % 2 for i in range(len(checker["triangles"]) // 3)]
    write("orthographic_multi_material", scene(
        (0.2, 0.2, 0.2), [{"name": "dark tile", "kd": [0.15, 0.15, 0.2]}, {"name": "light tile", "kd": [0.8, 0.8, 0.75]},
                          GOLD],
        [{"type": "directional", "direction": [-0.5, 0.3, -1], "color": [0.8, 0.8, 0.8]}],
        [{"name": "checker floor", "materials": ["dark tile", "light tile"], "mesh": checker},
         {"name": "ring", "material": "gold", "mesh": torus(0, 0, 0.6, 1.4, 0.45, 48, 24)}],
        {"method": "raster", "model": "phong", "shading": "phong"}, camera=ortho,
        note="An orthographic camera and an object with two materials (material_indices)."))

    write("raytrace_phong_shadows", scene(
        (0.1, 0.1, 0.1), [FLOOR, RED, BLUE, GOLD],
        [{"type": "point", "position": [2.5, -3, 4.5], "color": [0.8, 0.8, 0.8]},
         {"type": "directional", "direction": [-0.5, 0.4, -1], "color": [0.3, 0.3, 0.35]}],
        [floor_object(), spheres[0], spheres[1],
         {"name": "ring", "material": "gold", "mesh": torus(0.3, -1.3, 0.35, 0.5, 0.2)}],
        {"method": "raytrace", "model": "phong", "max_depth": 5},
        note="Whitted ray tracing with Phong's model: shadow feelers from a point and a directional light."))

    write("raytrace_mirror", scene(
        (0.1, 0.1, 0.1), [FLOOR, RED, BLUE, {"name": "mirror", "kd": [0.05, 0.05, 0.05], "reflect": 0.85}],
        [{"type": "point", "position": [2, -4, 4], "color": [1, 1, 1]}],
        [floor_object(), spheres[0], spheres[1],
         {"name": "mirror wall", "material": "mirror", "mesh": wall(-3.5, 3.5, 2.2, 0.0, 3.2, 1, 1)}],
        {"method": "raytrace", "model": "phong", "max_depth": 4},
        note="A mirror: I = I_local + rho_rg I_reflect."))

    write("raytrace_glass", scene(
        (0.15, 0.15, 0.15),
        [FLOOR, BLUE, {"name": "glass \"crown\" <1.5> & co", "kd": [0.02, 0.02, 0.02], "ks": [0.6, 0.6, 0.6],
                       "n": 80, "transmit": 0.85, "reflect": 0.1, "ior": 1.5}],
        [{"type": "point", "position": [1.5, -4, 4], "color": [1, 1, 1]}],
        [{"name": "checker floor", "materials": ["floor", "blue matte"], "mesh": checker},
         {"name": "glass sphere <b>", "material": "glass \"crown\" <1.5> & co",
          "mesh": uv_sphere(0, 0, 1.0, 0.9, 48, 24)},
         {"name": "box", "material": "blue matte", "mesh": box(1.2, 2.0, 0.5, 0.5, 0.5, 0.5)}],
        {"method": "raytrace", "model": "phong", "max_depth": 6},
        note="Glass: refraction by Snell's law (ior 1.5), I = I_local + rho_rg I_reflect + rho_tg I_xmit; "
             "the names are deliberately awkward for SDL and HTML."))

    write("raytrace_fresnel", scene(
        (0.15, 0.15, 0.15),
        [FLOOR, BLUE, {"name": "fresnel glass", "kd": [0, 0, 0], "ks": [0.6, 0.6, 0.6], "n": 80, "transmit": 1.0,
                       "ior": 1.5, "fresnel": True, "tint": [0.9, 1.0, 0.95]},
         {"name": "lacquer", "kd": [0.5, 0.1, 0.1], "reflect": 0.3}],
        [{"type": "point", "position": [1.5, -4, 4], "color": [1, 1, 1]}],
        [{"name": "checker floor", "materials": ["floor", "blue matte"], "mesh": checker},
         {"name": "glass sphere", "material": "fresnel glass", "mesh": uv_sphere(-0.6, 0, 1.0, 0.9, 48, 24)},
         {"name": "lacquered box", "material": "lacquer", "mesh": box(1.3, 0.8, 0.6, 0.6, 0.6, 0.6)}],
        {"method": "raytrace", "model": "phong", "max_depth": 6},
        note="Fresnel glass: it reflects F and transmits (1 - F) tint (glass reflects more at grazing angles); "
             "past the critical angle everything is reflected. Its shadow passes (1 - F) tint per crossing."))

    area = {"type": "point", "position": [1.0, -1.5, 3.5], "color": [0.9, 0.9, 0.9],
            "area": {"shape": "rectangle", "u": [1.2, 0.0, 0.0], "v": [0.0, 0.8, 0.0]}}
    area_scene = scene(
        (0.1, 0.1, 0.1), [FLOOR, RED, BLUE, GOLD], [area],
        [floor_object(), spheres[0], spheres[1],
         {"name": "ring", "material": "gold", "mesh": torus(0.3, -1.3, 0.35, 0.5, 0.2)}],
        {"method": "raytrace", "model": "phong", "max_depth": 3, "area_samples": 4},
        note="A rectangular area light (1.2 x 0.8) sampled by 4 x 4 stratified shadow feelers (the default): soft "
             "shadows; POV-Ray's area_light with the same grid (no jitter), whose recursive averaging weighs a "
             "power-of-two grid equally.")
    write("raytrace_area_light", area_scene)

    write("raytrace_opengl_spot", scene(
        (0.05, 0.05, 0.05), [FLOOR, RED, {**GOLD, "reflect": 0.3}],
        [{"type": "spot", "position": [0, -2.5, 4], "direction": [0, 0.5, -1], "cutoff": 32, "exponent": 5,
          "color": [1, 1, 1], "attenuation": [0.6, 0.2, 0.01]}],
        [floor_object(), spheres[0], {"name": "ring", "material": "gold", "mesh": torus(1.3, 0.6, 0.4, 0.7, 0.3)}],
        {"method": "raytrace", "model": "opengl", "local_viewer": True, "max_depth": 3},
        note="Ray tracing with the OpenGL model: an attenuated spotlight, shadows, a reflective ring."))

    textured_scenes(point, spheres)


if __name__ == "__main__":
    main()
