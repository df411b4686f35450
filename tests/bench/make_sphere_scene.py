#!/usr/bin/python3
"""Writes a scene file with one UV sphere of about N triangles in binary
buffers (the issue 2 benchmark scene: 1920x1080, Phong shading, two lights).
Usage: make_sphere_scene.py OUT.json [TRIANGLES]"""
import json
import os
import sys

import numpy as np


def main():
    out = sys.argv[1]
    triangles = int(sys.argv[2]) if len(sys.argv) > 2 else 1_000_000
    rings = max(4, int(round((triangles / 2) ** 0.5 / 1.4142)))
    segments = max(8, triangles // (2 * rings))
    theta = np.linspace(0.0, np.pi, rings + 1)
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    n = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1).reshape(-1, 3)
    idx = np.arange((rings + 1) * segments, dtype=np.uint32).reshape(rings + 1, segments)
    a, b = idx[:-1, :], idx[1:, :]
    c, d = np.roll(b, -1, axis=1), np.roll(a, -1, axis=1)
    tris = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    positions = n.astype("<f4")
    normals = n.astype("<f4")
    tris = tris.astype("<u4")
    stem = os.path.splitext(os.path.basename(out))[0]
    bin_path = os.path.join(os.path.dirname(os.path.abspath(out)), stem + ".bin")
    with open(bin_path, "wb") as f:
        f.write(positions.tobytes())
        f.write(normals.tobytes())
        f.write(tris.tobytes())
    pb, nb = positions.nbytes, normals.nbytes
    scene = {
        "illum": 1,
        "camera": {"position": [0, -3.2, 0.4], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov_y": 40,
                   "resolution": [1920, 1080]},
        "ambient": [0.1, 0.1, 0.1],
        "materials": [{"name": "shiny", "kd": [0.7, 0.3, 0.2], "ks": [0.5, 0.5, 0.5], "n": 60}],
        "lights": [{"type": "point", "position": [-3, -4, 5], "color": [0.7, 0.7, 0.7]},
                   {"type": "point", "position": [4, -2, 1], "color": [0.4, 0.4, 0.5]}],
        "objects": [{"name": "sphere", "material": "shiny", "mesh": {
            "positions": {"uri": stem + ".bin", "byte_offset": 0, "count": positions.size},
            "normals": {"uri": stem + ".bin", "byte_offset": pb, "count": normals.size},
            "triangles": {"uri": stem + ".bin", "byte_offset": pb + nb, "count": tris.size}}}],
        "render": {"method": "raster", "shading": "phong"},
    }
    with open(out, "w") as f:
        json.dump(scene, f, indent=1)
    print("%s: %d triangles, %d vertices" % (out, len(tris), len(positions)))


main()
