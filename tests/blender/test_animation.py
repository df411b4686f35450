# SPDX-License-Identifier: MIT
"""Animation renders through the add-on (Render Animation, `blender -a`).

A four-frame animation: the camera moves over frames 1-3, the cube moves on
frame 4. Every frame of the animation must equal a single-frame F12 render
of that frame (a fresh export, nothing kept) bit for bit, so the camera and
object animation come through; frames 2 and 3 (only the camera moved) must
reuse the library scene of the frame before (its BVH and radiosity solution
kept: render.last_stats["reused_scene"]), frame 4 (an object moved) must
export again. Once for the ray tracer and once for radiosity; then the same
animation from the command line, `blender -b file.blend -E ILLUM -a`.
Run by ctest: blender -b --factory-startup --python-exit-code 1 --python test_animation.py"""
import glob
import os
import subprocess
import sys
import unittest

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
OUT = T.out_dir("animation")
render_module = T.submodule("render")
EXPECTED_REUSE = [False, True, True, False]


def build_animation(method):
    scene = T.build_scene()
    scene.illum.method = method
    scene.render.resolution_x, scene.render.resolution_y = 96, 72
    scene.frame_start, scene.frame_end = 1, 4
    cam = scene.camera
    scene.frame_set(1)
    cam.keyframe_insert("location", frame=1)
    cam.location.x += 0.6
    cam.keyframe_insert("location", frame=3)
    cube = bpy.data.objects["Cube"]
    cube.keyframe_insert("location", frame=3)
    cube.location.z += 0.7
    cube.keyframe_insert("location", frame=4)
    settings = scene.render.image_settings
    settings.file_format = "OPEN_EXR"
    settings.color_depth = "32"
    settings.exr_codec = "ZIP"
    return scene


class AnimationRender(unittest.TestCase):
    def render_animation(self, scene, tag):
        reused = []

        def record(_scene, *_args):
            reused.append(render_module.last_stats.get("reused_scene"))

        scene.render.filepath = os.path.join(OUT, tag, "frame_####")
        bpy.app.handlers.render_post.append(record)
        try:
            bpy.ops.render.render(animation=True)
        finally:
            bpy.app.handlers.render_post.remove(record)
        return reused

    def single_frames(self, scene, tag):
        frames = []
        for f in range(1, 5):
            scene.frame_set(f)
            frames.append(T.render_f12(os.path.join(OUT, tag, "single_%04d.exr" % f)))
            self.assertFalse(render_module.last_stats.get("reused_scene"), "a still render must not reuse a scene")
        return frames

    def check_frames(self, tag, animated, single):
        for f in range(4):
            self.assertTrue(np.array_equal(animated[f], single[f]),
                            "%s frame %d differs from a single-frame render (max %g)" %
                            (tag, f + 1, float(np.abs(animated[f] - single[f]).max())))
        for f in range(3):
            self.assertFalse(np.array_equal(single[f], single[f + 1]),
                             "%s frames %d and %d are the same: the animation did not come through" % (tag, f + 1, f + 2))

    def check_method(self, method):
        tag = method.lower()
        scene = build_animation(method)
        reused = self.render_animation(scene, tag)
        self.assertEqual(reused, EXPECTED_REUSE, "%s: which frames kept the library scene" % tag)
        animated = [T.load_exr(os.path.join(OUT, tag, "frame_%04d.exr" % f)) for f in range(1, 5)]
        self.check_frames(tag, animated, self.single_frames(scene, tag))

    def test_raytrace(self):
        self.check_method("RAYTRACE")

    def test_radiosity(self):
        self.check_method("RADIOSITY")

    def test_command_line_animation(self):
        tag = "command_line"
        scene = build_animation("RAYTRACE")
        blend = os.path.join(OUT, "animation.blend")
        bpy.ops.wm.save_as_mainfile(filepath=blend, copy=True)
        out = os.path.join(OUT, tag)
        for old in glob.glob(os.path.join(out, "frame_*.exr")):
            os.remove(old)
        enable = ("import sys; sys.path.insert(0, %r); import illum_blender_test as T; T.enable_addon()" %
                  os.path.dirname(os.path.abspath(__file__)))
        proc = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", blend, "--python-expr", enable,
                               "-E", "ILLUM", "-o", os.path.join(out, "frame_####"), "-F", "OPEN_EXR", "-a"],
                              capture_output=True, text=True, timeout=600)
        self.assertEqual(proc.returncode, 0, proc.stdout[-2000:] + proc.stderr[-2000:])
        # The status line of frames 2 and 3 says the kept scene got a camera update.
        updated = sorted({line.split()[0] for line in proc.stdout.splitlines() if "camera update" in line})
        self.assertEqual(updated, ["Fra:2", "Fra:3"], "frames whose library scene was kept")
        files = sorted(glob.glob(os.path.join(out, "frame_*.exr")))
        self.assertEqual([os.path.basename(f) for f in files], ["frame_%04d.exr" % f for f in range(1, 5)])
        animated = [T.load_exr(f) for f in files]
        self.check_frames(tag, animated, self.single_frames(scene, tag))


if __name__ == "__main__":
    T.run([AnimationRender])
