#!/usr/bin/env python3
"""Tiles and render regions through the `illum` CLI, for every method and model.

For each case: the full image in one process; four quarter tiles
(`--tile I/4`) merged with `illum merge`; a six-way split of an odd-sized
image; and a `--region` that does not line up with the renderers' 32-pixel
tiles. Every merged image and every region must equal the full render bit for
bit (idiff with a threshold of 0: one differing bit in one channel fails).
Then `illum merge` must refuse, naming the problem, a missing tile, an
overlapping (duplicate) tile, a tile of another size and one of another render.

The reference is the single-process render of the same code: this test holds
the split and merge to "no visible seams, no differing bit", not the image
to anything outside.

Usage: tile_merge_test.py ILLUM_CLI SOURCE_DIR
"""
import os
import subprocess
import sys
import tempfile

CLI, SOURCE = sys.argv[1], sys.argv[2]
SCENES = os.path.join(SOURCE, "tests", "scenes")

# (name, scene file, extra flags): every method, model and raster shading.
CASES = [
    ("raster_phong_flat", "raster_phong_flat.json", ["--method", "raster", "--model", "phong", "--shading", "flat"]),
    ("raster_phong_gouraud", "raster_phong_gouraud.json", ["--method", "raster", "--model", "phong", "--shading", "gouraud"]),
    ("raster_phong_phong", "raster_phong_phong.json", ["--method", "raster", "--model", "phong", "--shading", "phong"]),
    ("raster_opengl_flat", "raster_opengl_flat.json", ["--method", "raster", "--model", "opengl", "--shading", "flat"]),
    ("raster_opengl_gouraud", "raster_opengl_gouraud.json", ["--method", "raster", "--model", "opengl", "--shading", "gouraud"]),
    ("raster_opengl_phong", "raster_opengl_phong.json", ["--method", "raster", "--model", "opengl", "--shading", "phong"]),
    ("raster_4spp", "raster_phong_phong.json", ["--samples", "4"]),
    ("raytrace_phong", "raytrace_mirror.json", ["--method", "raytrace", "--model", "phong"]),
    ("raytrace_opengl", "raytrace_opengl_spot.json", ["--method", "raytrace", "--model", "opengl"]),
    ("raytrace_glass_4spp", "raytrace_glass.json", ["--method", "raytrace", "--samples", "4"]),
    ("radiosity", "cornell_box.json", ["--method", "radiosity"]),
]

# The cases that also get a 3 x 2 split of an odd-sized image (one per method).
SIX_WAY = {"raster_phong_gouraud", "raytrace_glass_4spp", "radiosity"}

failures = []


def run(args, expect_ok=True):
    p = subprocess.run([CLI] + args, capture_output=True, text=True)
    if expect_ok and p.returncode != 0:
        raise SystemExit("FAILED: illum %s\n%s" % (" ".join(args), p.stderr))
    return p


def same(a, b, what):
    p = subprocess.run(["idiff", "-fail", "0", "-warn", "0", a, b], capture_output=True, text=True)
    if p.returncode != 0:
        failures.append("%s: %s differs from %s\n%s" % (what, b, a, p.stdout))
    else:
        print("  ok  %s" % what)


def expect_error(args, words, what):
    p = run(args, expect_ok=False)
    out = os.path.join(os.path.dirname(args[-1]), os.path.basename(args[-1]))
    if p.returncode == 0 or any(w not in p.stderr for w in words) or os.path.exists(out):
        failures.append("%s: expected a failure naming %s (and no output file), got status %d: %s" %
                        (what, words, p.returncode, p.stderr.strip()))
    else:
        print("  ok  %s: %s" % (what, p.stderr.strip()))


def check_case(tmp, name, scene, flags):
    d = os.path.join(tmp, name)
    os.mkdir(d)
    full = os.path.join(d, "full.exr")
    run(["render", scene, "-q", "-o", full] + flags)
    tiles = []
    for i in range(1, 5):
        tiles.append(os.path.join(d, "tile_%d.exr" % i))
        run(["render", scene, "-q", "--tile", "%d/4" % i, "-o", tiles[-1]] + flags)
    merged = os.path.join(d, "merged.exr")
    run(["merge", "-q", "-o", merged] + list(reversed(tiles)))
    same(full, merged, name + ": 4 tiles merged")
    # A region across renderer tile boundaries, compared with the same crop of the full image.
    region = os.path.join(d, "region.exr")
    run(["render", scene, "-q", "--region", "37,45,71,50", "-o", region] + flags)
    crop = os.path.join(d, "crop.exr")
    subprocess.run(["oiiotool", full, "--crop", "71x50+37+45", "-o", crop], check=True)
    same(crop, region, name + ": region 37,45,71,50")
    if name not in SIX_WAY:
        return tiles
    # A 3 x 2 split of an image whose size no tile grid divides.
    odd = ["--width", "203", "--height", "157"]
    odd_full = os.path.join(d, "odd_full.exr")
    run(["render", scene, "-q", "-o", odd_full] + flags + odd)
    six = []
    for i in range(1, 7):
        six.append(os.path.join(d, "six_%d.exr" % i))
        run(["render", scene, "-q", "--tile", "%d/6" % i, "-o", six[-1]] + flags + odd)
    run(["merge", "-q", "-o", os.path.join(d, "six.exr")] + six)
    same(odd_full, os.path.join(d, "six.exr"), name + ": 6 tiles of 203 x 157 merged")
    return tiles


def check_merge_errors(tmp, tiles):
    d = os.path.join(tmp, "errors")
    os.mkdir(d)
    out = os.path.join(d, "out.exr")
    expect_error(["merge", tiles[0], tiles[1], tiles[3], "-o", out], ["tile 3/4", "missing"], "missing tile")
    expect_error(["merge", tiles[0], tiles[1], tiles[1], tiles[2], tiles[3], "-o", out], ["overlaps"], "duplicate tile")
    scene = os.path.join(SCENES, "raster_phong_flat.json")
    other_size = os.path.join(d, "other_size.exr")
    run(["render", scene, "-q", "--tile", "1/4", "--width", "300", "-o", other_size] + CASES[0][2])
    expect_error(["merge", other_size] + tiles[1:] + ["-o", out], ["300 x", "image"], "size mismatch")
    other_render = os.path.join(d, "other_render.exr")
    run(["render", scene, "-q", "--tile", "1/4", "--samples", "2", "-o", other_render] + CASES[0][2])
    expect_error(["merge", other_render] + tiles[1:] + ["-o", out], ["another render"], "different render")
    expect_error(["render", scene, "--tile", "5/4", "-o", out], ["--tile"], "tile index out of range")
    expect_error(["render", scene, "--tile", "1/4", "-o", os.path.join(d, "t.png")], [".exr"], "tile to PNG")
    expect_error(["render", scene, "--region", "300,0,100,10", "-o", out], ["render.region", "right edge"],
                 "region outside the image")


def check_scene_file_region(tmp):
    """render.region in the scene file is the same window as --region."""
    import json
    d = os.path.join(tmp, "scene_region")
    os.mkdir(d)
    with open(os.path.join(SCENES, "raytrace_mirror.json")) as f:
        scene = json.load(f)
    scene.setdefault("render", {})["region"] = {"x": 37, "y": 45, "width": 71, "height": 50}
    path = os.path.join(d, "scene.json")
    with open(path, "w") as f:
        json.dump(scene, f)
    from_file = os.path.join(d, "from_file.exr")
    run(["render", path, "-q", "-o", from_file])
    from_flag = os.path.join(d, "from_flag.exr")
    run(["render", os.path.join(SCENES, "raytrace_mirror.json"), "-q", "--region", "37,45,71,50", "-o", from_flag])
    same(from_flag, from_file, "render.region in the scene file")
    del scene["render"]["region"]["height"]
    with open(path, "w") as f:
        json.dump(scene, f)
    expect_error(["render", path, "-o", os.path.join(d, "x.exr")], ["render.region.height", "missing"],
                 "region without a height")


def main():
    with tempfile.TemporaryDirectory(prefix="illum_tiles_") as tmp:
        first_tiles = None
        for name, scene, flags in CASES:
            tiles = check_case(tmp, name, os.path.join(SCENES, scene), flags)
            first_tiles = first_tiles or tiles
        check_merge_errors(tmp, first_tiles)
        check_scene_file_region(tmp)
    if failures:
        print("\n".join(failures))
        return 1
    print("all tiles, merges and regions equal the full renders bit for bit")
    return 0


if __name__ == "__main__":
    sys.exit(main())
