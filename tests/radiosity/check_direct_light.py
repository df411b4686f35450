# The Cornell box's direct light at a few pixels by Lambert's closed form for
# the unoccluded lamp (the point-to-polygon form factor, Lambert 1760; see
# Cohen & Wallace, "Radiosity and Realistic Image Synthesis", 1993, eq. 4.19),
# evaluated here, outside Illum, on a 6 x 6 grid of points per pixel, beside a
# direct-light image's value (the Cycles --bounces 0 reference, or Illum's
# emission + direct passes). It showed that Cycles 3.4 reads 1-7 % low where
# the lamp is seen at grazing angles (see radiosity_cycles_test.cpp,
# DirectLightMatchesCyclesDirectOnly).
#
# Run: python3 tests/radiosity/check_direct_light.py IMAGE.exr [R G B channel offset, default 0]
# (needs numpy and OpenImageIO's oiiotool on PATH; the image 128 x 128).
import math
import re
import subprocess
import sys

import numpy as np

EYE = np.array([278.0, 273.0, -800.0])  # tests/scenes/cornell_box.json's camera
TAN_HALF_FOV = math.tan(math.radians(39.3 / 2))
LAMP = [np.array(p) for p in ([343.0, 548.7, 227.0], [343.0, 548.7, 332.0], [213.0, 548.7, 332.0],
                              [213.0, 548.7, 227.0])]
E = 17.0
# (name, plane axis, plane value, normal, kd) of the surfaces checked.
SURFACES = {
    "green wall": (0, 0.0, np.array([1.0, 0.0, 0.0]), np.array([0.14, 0.45, 0.09])),
    "back wall": (2, 559.2, np.array([0.0, 0.0, -1.0]), np.array([0.73, 0.73, 0.73])),
}
PIXELS = [("green wall", 120, 10), ("green wall", 124, 10), ("green wall", 115, 16), ("green wall", 120, 22),
          ("green wall", 124, 80), ("back wall", 64, 30), ("back wall", 80, 30), ("back wall", 90, 60)]


def load(path, offset):
    out = subprocess.run(["oiiotool", "--dumpdata", path], capture_output=True, text=True, check=True).stdout
    lines = out.splitlines()
    w, h = (int(v) for v in re.search(r":\s+(\d+)\s+x\s+(\d+),", lines[0]).groups())
    values = [[float(v) for v in line.split(":")[1].split()] for line in lines[1:] if "Pixel" in line]
    return np.array(values).reshape(h, w, -1)[:, :, offset:offset + 3]


def form_factor(p, n):
    total = 0.0
    for i in range(4):
        a, b = LAMP[i] - p, LAMP[(i + 1) % 4] - p
        g = np.cross(a, b)
        angle = math.acos(np.clip(np.dot(a, b) / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0))
        total += angle * np.dot(n, g / np.linalg.norm(g))
    return abs(total) / (2 * math.pi)


def pixel_value(surface, px, py, width, n=6):
    axis, value, normal, kd = SURFACES[surface]
    total = 0.0
    for i in range(n):
        for j in range(n):
            x, y = px + (i + 0.5) / n, py + (j + 0.5) / n
            d = np.array([-(2 * x / width - 1) * TAN_HALF_FOV, (1 - 2 * y / width) * TAN_HALF_FOV, 1.0])
            p = EYE + (value - EYE[axis]) / d[axis] * d
            total += form_factor(p, normal)
    return E * kd * total / (n * n)


def main():
    image = load(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 0)
    for surface, px, py in PIXELS:
        exact = pixel_value(surface, px, py, image.shape[1])
        print("%-10s pixel (%3d, %3d): closed form G %.5f, image %.5f, image / closed form %.4f"
              % (surface, px, py, exact[1], image[py, px, 1], image[py, px, 1] / exact[1]))


main()
