#!/usr/bin/env python3
"""Whole-process cost of a farm tile against the full image: `illum render`
of the full frame, of tile 1/4 and of tile 1/16, wall time, median of
--repeat runs, interleaved so machine noise hits each alike. Prints a table
and the ratios tile/full. Not a ctest: run it by hand on an idle machine.

Usage: tile_bench.py ILLUM_CLI SOURCE_DIR [--repeat 3] [--width 1920 --height 1080]
"""
import argparse
import os
import statistics
import subprocess
import tempfile
import time

CASES = [
    ("raster phong", "raster_phong_phong.json", ["--method", "raster"]),
    ("raytrace", "raytrace_phong_shadows.json", ["--method", "raytrace"]),
    ("radiosity", "cornell_box.json", ["--method", "radiosity"]),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cli")
    ap.add_argument("source")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    a = ap.parse_args()
    size = ["--width", str(a.width), "--height", str(a.height)]
    print("%-14s %10s %10s %10s %8s %8s" % ("case", "full s", "1/4 s", "1/16 s", "1/4:full", "1/16:full"))
    with tempfile.TemporaryDirectory() as tmp:
        for name, scene, flags in CASES:
            path = os.path.join(a.source, "tests", "scenes", scene)
            variants = {"full": [], "1/4": ["--tile", "1/4"], "1/16": ["--tile", "1/16"]}
            times = {k: [] for k in variants}
            for _ in range(a.repeat):
                for k, extra in variants.items():
                    t = time.perf_counter()
                    subprocess.run([a.cli, "render", path, "-q", "-o", os.path.join(tmp, "x.exr")] + flags + size + extra,
                                   check=True)
                    times[k].append(time.perf_counter() - t)
            m = {k: statistics.median(v) for k, v in times.items()}
            print("%-14s %10.3f %10.3f %10.3f %8.2f %8.2f" %
                  (name, m["full"], m["1/4"], m["1/16"], m["1/4"] / m["full"], m["1/16"] / m["full"]))


if __name__ == "__main__":
    main()
