#!/usr/bin/python3
"""Writes the instancing benchmark scene (issue 15): one shared mesh of about
TRIANGLES triangles (a bumpy torus, generated, in a binary buffer) shown by
INSTANCES objects on a grid over a floor, each with its own rotation, scale
and one of three materials; 1920x1080, ray traced, a point light with
shadows. With --copies every instance is written as its own copy of the mesh
instead (the flattened scene, for comparison at small counts).
Usage: make_instanced_scene.py OUT.json INSTANCES [TRIANGLES] [--copies]
       make_instanced_scene.py --reference   (writes tests/scenes/raytrace_instances.json,
       the small instanced scene of the POV-Ray comparison suite)"""
import json
import math
import os
import sys

import numpy as np


def bumpy_torus(triangles):
    """A torus with a ripple on its surface: not a primitive any renderer
    special-cases. segments x sides quads, two triangles each."""
    sides = max(8, int(round(math.sqrt(triangles / 2 / 2.5))))
    segments = max(8, triangles // (2 * sides))
    u = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    v = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    r = 0.25 * (1.0 + 0.15 * np.sin(7.0 * uu) * np.cos(3.0 * vv))
    x = (1.0 + r * np.cos(vv)) * np.cos(uu)
    y = (1.0 + r * np.cos(vv)) * np.sin(uu)
    z = r * np.sin(vv)
    positions = np.stack([x, y, z], -1).reshape(-1, 3) * 0.4
    idx = np.arange(segments * sides, dtype=np.uint32).reshape(segments, sides)
    a = idx
    b = np.roll(idx, -1, axis=0)
    c = np.roll(b, -1, axis=1)
    d = np.roll(idx, -1, axis=1)
    tris = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return positions.astype("<f4"), tris.astype("<u4")


def rotation(ax, ay, az):
    cx, sx, cy, sy, cz, sz = math.cos(ax), math.sin(ax), math.cos(ay), math.sin(ay), math.cos(az), math.sin(az)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def transforms(count):
    rng = np.random.default_rng(15)
    cols = int(math.ceil(math.sqrt(count * 1.8)))
    out = []
    for i in range(count):
        gx, gy = i % cols, i // cols
        m = np.eye(4)
        m[:3, :3] = rotation(*rng.uniform(0, 2 * math.pi, 3)) * rng.uniform(0.8, 1.1)
        m[:3, 3] = [(gx - (cols - 1) / 2) * 0.9, gy * 0.9, 0.45]
        out.append([[float(v) for v in row] for row in m])
    return out, cols


def reference_scene():
    """12 instances of a 884-triangle bumpy torus (one mirrored, one scaled
    non-uniformly) in three materials over a floor, 320x240, ray traced."""
    pos, tris = bumpy_torus(900)
    rng = np.random.default_rng(7)
    objects = [{"name": "floor", "material": "floor",
                "mesh": {"positions": [-4, -3, 0, 4, -3, 0, 4, 4, 0, -4, 4, 0], "triangles": [0, 1, 2, 0, 2, 3]}}]
    mats = ["red", "blue", "gold"]
    for i in range(12):
        m = np.eye(4)
        s = [1.0, 1.0, 1.0]
        if i == 5:
            s = [1.0, -1.0, 1.0]  # a mirrored instance
        if i == 7:
            s = [1.4, 0.8, 1.0]   # non-uniform scale
        m[:3, :3] = rotation(*rng.uniform(0, 2 * math.pi, 3)) @ np.diag(s) * 1.6
        m[:3, 3] = [-2.4 + 1.6 * (i % 4), -1.2 + 1.6 * (i // 4), 0.5]
        objects.append({"name": "torus.%02d" % i, "material": mats[i % 3], "instance_of": "torus",
                        "transform": [[round(float(v), 6) for v in row] for row in m]})
    scene = {
        "illum": 1,
        "camera": {"position": [0, -6.5, 5.5], "look_at": [0, 0.3, 0.3], "up": [0, 0, 1], "fov_y": 45, "resolution": [320, 240]},
        "ambient": [0.1, 0.1, 0.1],
        "materials": [{"name": "floor", "kd": [0.6, 0.6, 0.55]},
                      {"name": "red", "kd": [0.7, 0.1, 0.1], "ks": [0.4, 0.4, 0.4], "n": 40},
                      {"name": "blue", "kd": [0.1, 0.2, 0.7], "ks": [0.3, 0.3, 0.3], "n": 20, "reflect": 0.3},
                      {"name": "gold", "kd": [0.6, 0.45, 0.1], "ks": [0.5, 0.4, 0.2], "n": 80}],
        "lights": [{"type": "point", "position": [-3, -4, 8], "color": [1, 1, 1]}],
        "meshes": [{"name": "torus", "positions": [round(float(v), 6) for v in pos.reshape(-1)],
                    "triangles": [int(v) for v in tris.reshape(-1)]}],
        "objects": objects,
        "render": {"method": "raytrace"},
    }
    scene["x_about"] = ("Instances (issue 15): one shared mesh (a bumpy torus) shown by 12 objects with their own "
                        "transforms (one mirrored, one scaled non-uniformly) and materials; the ray tracer traces "
                        "them as Embree instances, the POV-Ray export writes them as copies.")
    return scene


def main():
    if "--reference" in sys.argv:
        out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes", "raytrace_instances.json")
        with open(out, "w") as f:
            json.dump(reference_scene(), f, separators=(",", ":"))
        return
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    copies = "--copies" in sys.argv
    out, instances = args[0], int(args[1])
    triangles = int(args[2]) if len(args) > 2 else 70000
    positions, tris = bumpy_torus(triangles)
    stem = os.path.splitext(os.path.basename(out))[0]
    folder = os.path.dirname(os.path.abspath(out))
    with open(os.path.join(folder, stem + ".bin"), "wb") as f:
        f.write(positions.tobytes())
        f.write(tris.tobytes())
    arrays = {"positions": {"uri": stem + ".bin", "byte_offset": 0, "count": int(positions.size)},
              "triangles": {"uri": stem + ".bin", "byte_offset": int(positions.nbytes), "count": int(tris.size)}}
    matrices, cols = transforms(instances)
    materials = ["red", "gold", "blue"]
    objects = [{"name": "floor", "material": "floor",
                "mesh": {"positions": [-500, -20, 0, 500, -20, 0, 500, 500, 0, -500, 500, 0],
                         "triangles": [0, 1, 2, 0, 2, 3]}}]
    for i, m in enumerate(matrices):
        o = {"name": "torus.%04d" % i, "material": materials[i % 3], "transform": m}
        if copies:
            o["mesh"] = arrays
        else:
            o["instance_of"] = "torus"
        objects.append(o)
    rows = (instances + cols - 1) // cols
    depth = rows * 0.9
    scene = {
        "illum": 1,
        "camera": {"position": [0, -0.35 * depth - 3, 0.45 * depth + 2.5], "look_at": [0, 0.45 * depth, 0],
                   "up": [0, 0, 1], "fov_y": 50, "resolution": [1920, 1080]},
        "ambient": [0.1, 0.1, 0.1],
        "materials": [{"name": "floor", "kd": [0.5, 0.5, 0.45]},
                      {"name": "red", "kd": [0.7, 0.1, 0.1], "ks": [0.4, 0.4, 0.4], "n": 40},
                      {"name": "gold", "kd": [0.6, 0.45, 0.1], "ks": [0.5, 0.4, 0.2], "n": 80},
                      {"name": "blue", "kd": [0.1, 0.2, 0.7], "ks": [0.3, 0.3, 0.3], "n": 20}],
        "lights": [{"type": "point", "position": [-0.3 * depth, -0.2 * depth, depth + 5], "color": [1, 1, 1]}],
        "objects": objects,
        "render": {"method": "raytrace", "max_depth": 2},
    }
    if not copies:
        scene["meshes"] = [dict(name="torus", **arrays)]
    with open(out, "w") as f:
        json.dump(scene, f)
    print("%d instances x %d triangles = %d in the picture" % (instances, len(tris), instances * len(tris)))


if __name__ == "__main__":
    main()
