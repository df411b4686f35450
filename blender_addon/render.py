# SPDX-License-Identifier: MIT
"""Final renders (F12, animation, previews, `blender -b file.blend -f N`).

In-process (the default): the library renders on a worker thread straight
into a numpy buffer with rows bottom-up, Blender's order, while this thread
polls RenderEngine.test_break every 20 ms and sets the library's cancel flag
(an int32 the library polls; the progress callback returns it too), so Esc
takes effect as fast as the library checks its flag. The buffer goes into the
render result with one foreach_set.

Subprocess (the add-on preference "Render in a Separate Process"): the scene
is exported to a temporary scene file, the `illum` command line tool renders
it to EXR, and the EXR is loaded into the result; a fault in the renderer
then ends that process, never Blender. Esc terminates the process.
"""
import os
import shutil
import subprocess
import tempfile
import threading
import time

import numpy as np

from . import capi
from .export import camera as camera_export
from .export import scene as scene_export

# Figures of the last final render, for the statistics line and the benchmark.
last_stats = {}


class RenderFailed(Exception):
    pass


def render_pixels(exported, width, height, test_break=lambda: False, on_progress=None,
                  row_order=capi.ROWS_BOTTOM_UP, poll_seconds=0.02, out=None, threaded=True, **overrides):
    """Renders an exported scene into a flat float32 RGBA buffer (`out` when
    it has the right size, else a new one).

    threaded: runs the library on a worker thread while this thread polls
    test_break() and reports on_progress(fraction). Otherwise (the viewport's
    quick re-renders) the call is made directly, without the polling delay.
    Raises capi.IllumError (status CANCELLED when test_break stopped it)."""
    if out is not None and out.size == width * height * 4 and out.dtype == np.float32:
        pixels = out
    else:
        pixels = np.empty(width * height * 4, dtype=np.float32)
    cancel = capi.CancelFlag()
    fraction = [0.0]

    def progress(_user_data, f):
        fraction[0] = f
        return cancel.value

    callback = capi.ProgressFn(progress)  # kept alive until the render returns
    options = capi.render_options()
    options.row_order = row_order
    options.progress = callback
    cancel.attach(options)
    options.width, options.height = width, height
    for key, value in overrides.items():
        setattr(options, key, value)

    if not threaded:
        exported.scene.render(pixels, options)
        del callback
        return pixels

    failure = []

    def work():
        try:
            exported.scene.render(pixels, options)
        except BaseException as e:  # handed to the polling thread
            failure.append(e)

    worker = threading.Thread(target=work, name="illum-render", daemon=True)
    worker.start()
    last = -1.0
    while worker.is_alive():
        worker.join(poll_seconds)
        if not cancel.is_set() and test_break():
            cancel.set()
        if on_progress is not None and fraction[0] != last:
            last = fraction[0]
            on_progress(last)
    del callback
    if failure:
        raise failure[0]
    return pixels


def to_blender_alpha(pixels, background, transparent):
    """The library's pixels are straight colour over the background (rgb is
    the background where nothing was hit, alpha the hit fraction). Blender's
    render results are premultiplied: with an opaque film the background is
    part of the image (alpha 1); with Film > Transparent the background's
    share is taken out again (rgb - (1 - alpha) background), leaving the
    surfaces premultiplied by their coverage. In place, vectorized."""
    px = pixels.reshape(-1, 4)
    if transparent:
        px[:, :3] -= (1.0 - px[:, 3:4]) * np.asarray(background, dtype=np.float32)
        np.maximum(px[:, :3], 0.0, out=px[:, :3])
    else:
        px[:, 3] = 1.0
    return pixels


def write_result(engine, pixels, width, height):
    t0 = time.perf_counter()
    result = engine.begin_result(0, 0, width, height)
    layer = result.layers[0]
    t1 = time.perf_counter()
    if len(layer.passes) == 1:
        layer.passes.foreach_set("rect", pixels)
    else:
        layer.passes["Combined"].rect.foreach_set(pixels.reshape(-1, 4))
    t2 = time.perf_counter()
    engine.end_result(result)
    t3 = time.perf_counter()
    last_stats.update(begin_result=t1 - t0, foreach_set=t2 - t1, end_result=t3 - t2)


def load_exr(path, width, height):
    """The pixels of a linear EXR written by the library, unchanged (rows
    bottom-up, as Blender stores images)."""
    import bpy

    image = bpy.data.images.load(path, check_existing=False)
    try:
        image.alpha_mode = "PREMUL"  # take the values as they are, no conversion
        for name in ("Linear", "Linear Rec.709"):  # Blender 3.x / 4.x names
            try:
                image.colorspace_settings.name = name
                break
            except TypeError:
                continue
        if tuple(image.size) != (width, height):
            raise RenderFailed("the rendered image is %dx%d, expected %dx%d" % (*image.size, width, height))
        pixels = np.empty(width * height * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        return pixels
    finally:
        bpy.data.images.remove(image)


def fail(engine, message):
    """The one way a render reports a problem: the render's report and error
    line, never a traceback."""
    last_stats["error"] = message
    engine.report({"ERROR"}, message)
    if hasattr(engine, "error_set"):
        engine.error_set(message)


def render_final(engine, depsgraph, use_subprocess=False):
    last_stats.clear()
    scene = depsgraph.scene
    width, height = camera_export.resolution(scene.render)
    t0 = time.perf_counter()
    engine.update_stats("", "Illum: exporting")
    try:
        exported = scene_export.export_depsgraph(depsgraph, test_break=engine.test_break)
    except scene_export.Cancelled:
        return
    except (scene_export.ExportError, capi.IllumError) as e:
        last_stats["status"] = getattr(e.__cause__, "status", getattr(e, "status", None))
        fail(engine, "Illum export failed: %s" % e)
        return
    t1 = time.perf_counter()
    if not engine.is_preview:  # previews use Blender's area lights: no warnings for those
        for w in exported.warnings:
            engine.report({"WARNING"}, w)
    stats = "Illum | %d objects, %d triangles | export %.2f s" % (
        len(exported.mesh_objects), exported.triangle_count, t1 - t0)
    try:
        if use_subprocess:
            _render_subprocess(engine, exported, width, height, stats, scene.render.film_transparent)
            return
        engine.update_stats("", stats + " | rendering")

        def on_progress(f):
            engine.update_progress(f)
            engine.update_stats("", "%s | rendering %d%%" % (stats, int(f * 100)))

        try:
            pixels = render_pixels(exported, width, height, engine.test_break, on_progress)
        except capi.IllumError as e:
            last_stats["status"] = e.status
            if e.cancelled:
                return
            fail(engine, "Illum render failed: %s" % exported.name_material_paths(str(e)))
            return
        t2 = time.perf_counter()
        to_blender_alpha(pixels, exported.background, scene.render.film_transparent)
        write_result(engine, pixels, width, height)
        t3 = time.perf_counter()
        last_stats.update(export=t1 - t0, render=t2 - t1, result=t3 - t2, total=t3 - t0,
                          triangles=exported.triangle_count, width=width, height=height)
        engine.update_stats("", "%s | render %.2f s" % (stats, t2 - t1))
    finally:
        exported.close()


def find_cli():
    """The `illum` tool: $ILLUM_CLI, the preference, the copy shipped beside
    the library (bin/illum in the add-on), then PATH."""
    from . import preferences

    here = os.path.dirname(os.path.abspath(__file__))
    shipped = os.path.join(here, "bin", "illum")
    if os.path.isfile(shipped) and not os.access(shipped, os.X_OK):
        # Preferences > Install unpacks the zip with Python's zipfile, which
        # drops the executable bit.
        try:
            os.chmod(shipped, os.stat(shipped).st_mode | 0o755)
        except OSError:
            pass
    for path in (os.environ.get("ILLUM_CLI", ""), preferences.cli_path(), shipped):
        if path and os.path.isfile(path) and os.access(path, os.X_OK):
            return path
    found = shutil.which("illum")
    if found:
        return found
    raise RenderFailed("the illum command line tool was not found (set ILLUM_CLI or the add-on preference)")


def run_cli(args, test_break=lambda: False, poll_seconds=0.02):
    """Runs `illum ARGS`; returns its stdout. Raises RenderFailed with the
    tool's own message, or capi.IllumError(CANCELLED) when test_break stopped it."""
    cli = find_cli()
    proc = subprocess.Popen([cli] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out_chunks, err_chunks = [], []

    def drain(stream, chunks):
        for line in iter(stream.readline, b""):
            chunks.append(line)

    readers = [threading.Thread(target=drain, args=(proc.stdout, out_chunks), daemon=True),
               threading.Thread(target=drain, args=(proc.stderr, err_chunks), daemon=True)]
    for r in readers:
        r.start()
    while proc.poll() is None:
        time.sleep(poll_seconds)
        if test_break():
            proc.terminate()
            try:
                proc.wait(2.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            raise capi.IllumError(capi.STATUS_CANCELLED, "cancelled", "illum")
    for r in readers:
        r.join(1.0)
    err = b"".join(err_chunks).decode("utf-8", "replace").strip()
    if proc.returncode != 0:
        if proc.returncode < 0:
            raise RenderFailed("the illum process died with signal %d%s" % (-proc.returncode,
                               (": " + err) if err else ""))
        raise RenderFailed(err.splitlines()[-1] if err else "illum exited with status %d" % proc.returncode)
    return b"".join(out_chunks).decode("utf-8", "replace")


def _render_subprocess(engine, exported, width, height, stats, transparent):
    tmp = tempfile.mkdtemp(prefix="illum_render_")
    try:
        scene_path = os.path.join(tmp, "scene.json")
        image_path = os.path.join(tmp, "render.exr")
        exported.scene.save(scene_path, binary_buffers=True)
        engine.update_stats("", stats + " | rendering in a separate process")
        t1 = time.perf_counter()
        try:
            run_cli(["render", scene_path, "-o", image_path, "--quiet", "--transparent",
                     "--width", str(width), "--height", str(height)], engine.test_break)
        except capi.IllumError as e:
            if e.cancelled:
                return
            raise
        except RenderFailed as e:
            fail(engine, "Illum render failed: %s" % exported.name_material_paths(str(e)))
            return
        t2 = time.perf_counter()
        pixels = to_blender_alpha(load_exr(image_path, width, height), exported.background, transparent)
        write_result(engine, pixels, width, height)
        last_stats.update(render=t2 - t1, subprocess=True)
    except (capi.IllumError, RenderFailed) as e:
        fail(engine, "Illum render failed: %s" % e)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
