#!/usr/bin/python3
"""Writes the second radiosity reference scene (issue 13, "Must show": a
second box with a high-polygon object in it): the Cornell box of
tests/scenes/cornell_box.json with its two blocks replaced by a bumpy
"blob", an icosphere subdivided 5 times (20,480 triangles, 10,242 vertices)
whose radius is modulated by a few low-frequency waves, so that it has
concave folds, self-shadowing and triangles far smaller than the automatic
patch size (the case issue 13 asks radiosity to cluster rather than split).
Positions and triangles go to a binary buffer beside the scene file.

Usage: make_cornell_blob.py OUT.json   (writes OUT.json and OUT.bin)
The committed tests/radiosity/cornell_blob.{json,bin} come from this script;
the Cycles reference from tests/radiosity/cycles_reference.py on them."""
import json
import math
import os
import struct
import sys


def icosphere(levels):
    t = (1.0 + 5.0 ** 0.5) / 2.0
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
             (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    verts = [tuple(c / math.sqrt(sum(x * x for x in v)) for c in v) for v in verts]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
             (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11),
             (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(levels):
        cache = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = [(verts[a][k] + verts[b][k]) / 2.0 for k in range(3)]
                n = math.sqrt(sum(x * x for x in m))
                verts.append(tuple(x / n for x in m))
                cache[key] = len(verts) - 1
            return cache[key]

        new_faces = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new_faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new_faces
    return verts, faces


def blob_point(d):
    x, y, z = d
    r = 1.0 + 0.22 * math.sin(3.0 * x + 1.0) * math.sin(2.0 * y) * math.cos(3.0 * z) + 0.12 * math.cos(5.0 * y + 2.0 * x)
    radius, centre = 125.0, (290.0, 150.0, 300.0)
    p = [centre[k] + radius * r * d[k] for k in range(3)]
    return p


def main():
    out = sys.argv[1]
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes", "cornell_box.json")) as f:
        doc = json.load(f)
    dirs, faces = icosphere(5)
    positions = [c for d in dirs for c in blob_point(d)]
    # The blob must stand on the floor (y = 0) and clear the walls.
    lowest = min(positions[1::3])
    lift = 1.0 - lowest
    for i in range(1, len(positions), 3):
        positions[i] += lift
    stem = os.path.splitext(os.path.basename(out))[0]
    bin_path = os.path.join(os.path.dirname(os.path.abspath(out)), stem + ".bin")
    triangles = [i for f in faces for i in f]
    with open(bin_path, "wb") as f:
        f.write(struct.pack("<%df" % len(positions), *positions))
        f.write(struct.pack("<%dI" % len(triangles), *triangles))
    doc["objects"] = [o for o in doc["objects"] if o["name"] not in ("short_block", "tall_block")]
    doc["objects"].append({"name": "blob", "material": "white", "mesh": {
        "positions": {"uri": stem + ".bin", "byte_offset": 0, "count": len(positions)},
        "triangles": {"uri": stem + ".bin", "byte_offset": 4 * len(positions), "count": len(triangles)}}})
    doc["camera"]["resolution"] = [128, 128]
    with open(out, "w") as f:
        json.dump(doc, f, indent=1)
    print("%s: %d triangles, %d vertices, lifted by %.2f" % (out, len(faces), len(dirs), lift))


main()
