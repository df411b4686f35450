# SPDX-License-Identifier: MIT
"""The Rendered viewport in a real Blender window (run under Xvfb by ctest:
xvfb-run blender --factory-startup --python test_viewport.py).

Opens a 100,000-triangle scene, switches the 3D viewport to Rendered with the
Illum engine, changes a material's kd from a timer, and checks from
screenshots that the drawn pixels change the way kd says: with ks = 0 every
term of Phong's model (Ia kd and Ip kd cos/d) scales with kd, so once the
screenshot's sRGB encoding is undone each lit pixel's colour scales per
channel by exactly kd_after / kd_before. The time from the kd change to the
redrawn viewport is written to viewport.json (latency_ms_median): a
benchmark figure, reported by tests/bench/viewport_latency.sh, not a check."""
import json
import os
import statistics
import sys
import time
import traceback

import faulthandler
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

faulthandler.enable()
bpy.context.preferences.view.show_splash = False  # it would cover the viewport
T.enable_addon()
viewport = T.submodule("viewport")
OUT = T.out_dir("viewport")
CHANGES = 8
KD_BEFORE = (0.2, 0.6, 0.6)
KD_AFTER = (0.4, 0.3, 0.3)


def build():
    scene = T.build_scene()
    for name in ("Sphere", "Cube", "Posts", "PropsInstance0", "PropsInstance1"):
        bpy.data.objects.remove(bpy.data.objects[name], do_unlink=True)
    # About 100,000 triangles: a 256 x 196 UV sphere.
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1.6, location=(0.0, 0.0, 1.6), segments=256, ring_count=196)
    ball = bpy.context.active_object
    ball.name = "Ball"
    ball.data.polygons.foreach_set("use_smooth", np.ones(len(ball.data.polygons), dtype=bool))
    ball.data.update()
    mat = T.principled("Paint", (0.2, 0.6, 0.6), roughness=0.4)
    ball.data.materials.append(mat)
    mat.illum.kd = KD_BEFORE
    # No highlight: the image is then kd times a light factor per pixel.
    mat.illum.ks = (0.0, 0.0, 0.0)
    scene.illum.shading = "PHONG"
    return scene, ball, mat


def view3d():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                region = next(r for r in area.regions if r.type == "WINDOW")
                return window, area, region
    raise RuntimeError("no 3D viewport")


def screenshot(name):
    window, area, region = view3d()
    path = os.path.join(OUT, name + ".png")
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.screen.screenshot_area(filepath=path)
    image = bpy.data.images.load(path)
    px = np.empty(image.size[0] * image.size[1] * 4, dtype=np.float32)
    image.pixels.foreach_get(px)
    size = tuple(image.size)
    bpy.data.images.remove(image)
    return px.reshape(size[1], size[0], 4)


def srgb_to_linear(c):
    """The sRGB transfer function undone (IEC 61966-2-1): the screenshot holds
    display values; Illum's pixels were linear before Blender's view transform."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


class Steps:
    def __init__(self):
        self.state = "setup"
        self.latencies = []
        self.breakdown = []
        self.failures = []
        self.results = {}
        self.wait_until = 0.0
        self.change_at = None
        self.draws_before = 0
        self.shots = {}
        self.k = 0

    def fail(self, message):
        self.failures.append(message)
        print("FAIL:", message)

    def draws(self):
        return viewport.last_stats.get("draws", 0)

    def __call__(self):
        try:
            return self.step()
        except Exception:
            self.fail(traceback.format_exc())
            self.finish()
            return None

    def step(self):
        now = time.perf_counter()
        if os.environ.get("ILLUM_TEST_VERBOSE"):
            print("step", self.state, viewport.last_stats, flush=True)
        if self.state == "setup":
            self.scene, self.ball, self.mat = build()
            window, area, region = view3d()
            space = area.spaces.active
            space.region_3d.view_perspective = "CAMERA"
            space.overlay.show_overlays = False
            space.shading.type = "RENDERED"
            self.state = "first_draw"
            self.wait_until = now + 60.0
            return 0.1
        if self.state == "first_draw":
            if self.draws() >= 1:
                self.results["region"] = [viewport.last_stats["width"], viewport.last_stats["height"]]
                self.state = "settle"
                return 0.5
            if now > self.wait_until:
                self.fail("the viewport never drew an Illum image")
                self.finish()
                return None
            return 0.05
        if self.state == "settle":
            self.shots["before"] = screenshot("before")
            self.state = "change"
            return 0.2
        if self.state == "change":
            # Alternate kd between red and the original; the last change is red.
            red = self.k % 2 == 0
            self.draws_before = self.draws()
            self.change_at = time.perf_counter()
            self.mat.illum.kd = KD_AFTER if red else KD_BEFORE
            self.state = "wait_redraw"
            self.wait_until = now + 30.0
            return 0.0
        if self.state == "wait_redraw":
            if self.draws() > self.draws_before:
                drawn = viewport.last_stats["drawn_at"]
                self.latencies.append(drawn - self.change_at)
                st = viewport.last_stats
                phases = {k: round(1e3 * st[k], 1) for k in ("render", "upload", "draw")}
                # From the edit to view_update, and from view_update to view_draw starting.
                phases["to_update"] = round(1e3 * (st["updated_at"] - self.change_at), 1)
                phases["to_draw"] = round(1e3 * (st["draw_started_at"] - st["updated_at"]), 1)
                self.breakdown.append(phases)
                self.k += 1
                if self.k < CHANGES:
                    self.state = "change"
                    return 0.1
                self.state = "after"
                return 0.5
            if now > self.wait_until:
                self.fail("no redraw within 30 s of the kd change")
                self.finish()
                return None
            return 0.001
        if self.state == "after":
            # The last change may have been back to KD_BEFORE: end on KD_AFTER.
            self.mat.illum.kd = KD_AFTER
            self.state = "shot_after"
            return 1.0
        if self.state == "shot_after":
            if viewport.last_stats.get("quick"):
                self.fail("the viewport should have refined to full resolution once the edits paused")
            self.shots["after"] = screenshot("after")
            self.check_pixels()
            self.finish()
            return None
        return None

    def check_pixels(self):
        a, b = self.shots["before"], self.shots["after"]
        if a.shape != b.shape:
            self.fail("screenshots differ in size: %s %s" % (a.shape, b.shape))
            return
        # The ball fills the middle of the camera view.
        h, w = a.shape[:2]
        ca = srgb_to_linear(a[h * 2 // 5:h * 3 // 5, w * 2 // 5:w * 3 // 5, :3].reshape(-1, 3))
        cb = srgb_to_linear(b[h * 2 // 5:h * 3 // 5, w * 2 // 5:w * 3 // 5, :3].reshape(-1, 3))
        # Pixels bright enough that one 8-bit sRGB step (the screenshot's
        # rounding, and Blender's display dither of up to one step) is under
        # 4 % of the value, and nowhere near the clamp at 1.
        lit = ((ca.min(axis=1) > 0.05) & (cb.min(axis=1) > 0.05) & (ca.max(axis=1) < 0.95) &
               (cb.max(axis=1) < 0.95))
        ratio = np.median(cb[lit] / ca[lit], axis=0)
        expected = np.array(KD_AFTER) / np.array(KD_BEFORE)
        self.results["ratio_measured"] = [round(float(v), 4) for v in ratio]
        self.results["ratio_expected"] = [round(float(v), 4) for v in expected]
        self.results["ratio_pixels"] = int(lit.sum())
        print("on-screen colour ratio after/before %s over %d pixels, kd ratio %s" % (ratio, lit.sum(), expected))
        # The exact ratio up to the rounding above: measured within 1.0 % (R)
        # and 0.9 % (G, B) over about 28,600 pixels (tests/bench/
        # viewport_latency.sh prints it), so 2 %. A stale kd misses it by
        # 50 %, a kd applied to the diffuse term but not the ambient one by
        # the ambient share of each pixel (several %).
        if lit.sum() < 1000:
            self.fail("only %d lit pixels of the ball to compare" % lit.sum())
        elif not np.all(np.abs(ratio - expected) <= 0.02 * expected):
            self.fail("the drawn colour should scale by kd_after/kd_before = %s, scaled by %s" % (expected, ratio))

    def finish(self):
        if self.latencies:
            self.results["latency_ms_median"] = 1e3 * statistics.median(self.latencies)
            self.results["latency_ms"] = [round(1e3 * x, 1) for x in self.latencies]
            self.results["breakdown_ms"] = self.breakdown
            self.results["triangles"] = 100352
        self.results["failures"] = self.failures
        with open(os.path.join(OUT, "viewport.json"), "w") as f:
            json.dump(self.results, f, indent=2)
        sys.stdout.flush()
        os._exit(1 if self.failures else 0)


bpy.app.timers.register(Steps(), first_interval=1.0)
