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
from . import passes as render_passes
from .export import camera as camera_export
from .export import light as light_export
from .export import material as material_export
from .export import mesh as mesh_export
from .export import scene as scene_export
from .export import world as world_export

# Figures of the last final render, for the statistics line and the benchmark.
last_stats = {}


class RenderFailed(Exception):
    pass


def render_pixels(exported, width, height, test_break=lambda: False, on_progress=None,
                  row_order=capi.ROWS_BOTTOM_UP, poll_seconds=0.02, out=None, threaded=True, region=None,
                  warnings=None, passes=None, **overrides):
    """Renders an exported scene into a flat float32 RGBA buffer (`out` when
    it has the right size, else a new one).

    region: None, or (x, y, w, h) in pixels of the width x height image from
    its top-left corner: only that window is rendered and the buffer holds
    w x h pixels (border render).

    threaded: runs the library on a worker thread while this thread polls
    test_break() and reports on_progress(fraction). Otherwise (the viewport's
    quick re-renders) the call is made directly, without the polling delay.
    Raises capi.IllumError (status CANCELLED when test_break stopped it).
    A radiosity solve that stopped before its tolerance (status
    NOT_CONVERGED) still gives the image: its message is appended to
    `warnings` (a list) and the pixels are returned; without a list it is
    raised like any other status.
    passes: None, or {IllumPass: float32 array} filled in the same render
    (illum_render_passes, in the same row order)."""
    size = (region[2] * region[3] if region else width * height) * 4
    if out is not None and out.size == size and out.dtype == np.float32:
        pixels = out
    else:
        pixels = np.empty(size, dtype=np.float32)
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
    if region:
        options.region_x, options.region_y, options.region_width, options.region_height = region
    for key, value in overrides.items():
        setattr(options, key, value)

    if not threaded:
        _render_keeping_warnings(exported, pixels, options, warnings, passes)
        del callback
        return pixels

    failure = []

    def work():
        try:
            _render_keeping_warnings(exported, pixels, options, warnings, passes)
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


def _render_keeping_warnings(exported, pixels, options, warnings, passes=None):
    try:
        if passes:
            exported.scene.render_passes(pixels, options, passes)
        else:
            exported.scene.render(pixels, options)
    except capi.IllumError as e:
        if e.status != capi.STATUS_NOT_CONVERGED or warnings is None:
            raise
        warnings.append(str(e))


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


def write_result(engine, pixels, width, height, pass_rows=(), pass_values=None):
    """Combined, and the render passes of `pass_rows` (passes.TABLE rows)
    from `pass_values` ({IllumPass: array}, bottom-up like the pixels)."""
    t0 = time.perf_counter()
    render_passes.add_to_result(engine, pass_rows)
    result = engine.begin_result(0, 0, width, height)
    layer = result.layers[0]
    t1 = time.perf_counter()
    if len(layer.passes) == 1:
        layer.passes.foreach_set("rect", pixels)
    else:
        layer.passes["Combined"].rect.foreach_set(pixels.reshape(-1, 4))
        render_passes.write(layer, pass_rows, pass_values)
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


def border_region(render, width, height):
    """Blender's Render Region in pixels, (x, y, w, h) from the image's
    top-left corner, or None without one. Blender's own rounding
    (render_init_from_main: each border fraction times the resolution in
    single precision, truncated), so the window is exactly the result Blender
    allocated; a border covering the whole frame is no border (RE_InitState)."""
    if not render.use_border:
        return None
    f = np.float32
    x0, x1 = (int(f(v) * f(width)) for v in (render.border_min_x, render.border_max_x))
    y0, y1 = (int(f(v) * f(height)) for v in (render.border_min_y, render.border_max_y))
    if (x0, y0, x1, y1) == (0, 0, width, height):
        return None
    if x1 - x0 < 1 or y1 - y0 < 1:
        raise RenderFailed("the Render Region is smaller than one pixel (Output Properties > Format > Render Region)")
    return (x0, height - y1, x1 - x0, y1 - y0)


# The library scene of the previous frame of an animation render (`blender -a`,
# Render Animation), with what it was made from but the camera: a next frame
# that differs only in the camera reuses it with illum_set_camera, so the
# library keeps its BVH and radiosity solution. Anything else that changed
# (an object, a deformation, a material, a light, the world, the settings)
# exports the frame again.
_kept = None  # (frame key, ExportedScene)


def _drop_kept():
    global _kept
    if _kept is not None:
        _kept[1].close()
        _kept = None


def _values(desc):
    """A ctypes desc's field values, comparable between frames (pointers left
    out, nested structs such as a material's texture descs compared by value:
    ctypes compares struct instances by identity)."""
    out = []
    for name, _type in desc._fields_:
        v = getattr(desc, name)
        if hasattr(v, "_fields_"):
            v = _values(v)
        elif hasattr(v, "_length_"):
            v = tuple(v)
        elif hasattr(v, "contents") or callable(v):
            continue
        out.append((name, v))
    return tuple(out)


def _mesh_fingerprint(obj, mesh_cache):
    """A digest of an evaluated object's mesh arrays, filling mesh_cache (the
    export reuses the arrays)."""
    import hashlib

    key = scene_export.mesh_key(obj)
    if key not in mesh_cache:
        mesh, cleanup = scene_export._mesh_of(obj)
        try:
            mesh_cache[key] = None if mesh is None else mesh_export.mesh_arrays(mesh, len(obj.material_slots))
        finally:
            if cleanup is not None:
                cleanup()
    arrays = mesh_cache[key]
    if arrays is None:
        return None
    h = hashlib.blake2b(digest_size=16)
    for a in (arrays.positions, arrays.normals, arrays.triangles, arrays.material_indices):
        h.update(b"-" if a is None else np.ascontiguousarray(a).tobytes())
    return h.digest()


def _frame_key(depsgraph, mesh_cache):
    """Everything of a frame the library scene is made of, except the camera."""
    import bpy

    bscene = depsgraph.scene
    warnings = []
    key = [bpy.data.filepath, bscene.name, _values(scene_export.render_settings(bscene.illum, False)),
           _values(world_export.world_desc(bscene.world))]
    for inst in depsgraph.object_instances:
        obj = inst.object
        name = scene_export._instance_name(inst) if inst.is_instance else obj.name
        matrix = tuple(tuple(row) for row in inst.matrix_world)
        if obj.type == "LIGHT":
            key.append(("light", name, _values(light_export.light_desc(obj.data, inst.matrix_world, name, warnings))))
        elif obj.type in scene_export.GEOMETRY_TYPES:
            materials = tuple(_values(material_export.export_material(slot.material)) for slot in obj.material_slots)
            key.append(("mesh", name, matrix, materials, _mesh_fingerprint(obj, mesh_cache)))
    return key


def _export_frame(engine, depsgraph, width, height, animation):
    """The library scene for this render: the kept one of the previous frame
    with this frame's camera when only the camera changed, else a new
    export. Returns (exported, reused)."""
    global _kept
    mesh_cache = {}
    key = None
    if animation:
        key = _frame_key(depsgraph, mesh_cache)
        if _kept is not None and _kept[0] == key:
            exported = _kept[1]
            cam = depsgraph.scene.camera
            if cam is None:
                raise scene_export.ExportError("The scene has no camera: add one, or set Scene > Camera")
            exported.set_camera(camera_export.camera_desc(cam.evaluated_get(depsgraph), width, height, []))
            return exported, True
    _drop_kept()
    exported = scene_export.export_depsgraph(depsgraph, test_break=engine.test_break, mesh_cache=mesh_cache)
    if key is not None:
        _kept = (key, exported)
    return exported, False


def render_final(engine, depsgraph, use_subprocess=False):
    last_stats.clear()
    scene = depsgraph.scene
    width, height = camera_export.resolution(scene.render)
    t0 = time.perf_counter()
    engine.update_stats("", "Illum: exporting")
    # Frames of an animation keep the library scene between them (in-process only).
    animation = bool(getattr(engine, "is_animation", False)) and not use_subprocess and not engine.is_preview
    try:
        region = border_region(scene.render, width, height)
        exported, reused = _export_frame(engine, depsgraph, width, height, animation)
    except scene_export.Cancelled:
        return
    except RenderFailed as e:
        fail(engine, "Illum: %s" % e)
        return
    except (scene_export.ExportError, capi.IllumError) as e:
        _drop_kept()
        last_stats["status"] = getattr(e.__cause__, "status", getattr(e, "status", None))
        fail(engine, "Illum export failed: %s" % e)
        return
    t1 = time.perf_counter()
    last_stats.update(reused_scene=reused, region=region)
    if not engine.is_preview and not reused:  # previews use Blender's area lights: no warnings for those
        for w in exported.warnings:
            engine.report({"WARNING"}, w)
    stats = "Illum | %d objects, %d triangles | %s %.2f s" % (
        len(exported.mesh_objects), exported.triangle_count, "camera update" if reused else "export", t1 - t0)
    try:
        pass_rows = render_passes.chosen(scene) if not engine.is_preview else []
        if use_subprocess:
            if pass_rows:
                engine.report({"WARNING"}, "Illum: render passes are made only in-process (preference "
                              "\"Render in a Separate Process\" is on): Combined only")
            _render_subprocess(engine, exported, width, height, stats, scene.render.film_transparent, region)
            return
        _render_in_process(engine, exported, (width, height), region, scene.render.film_transparent, stats, t0, t1,
                           pass_rows)
    finally:
        if _kept is None or _kept[1] is not exported:
            exported.close()


def _render_in_process(engine, exported, size, region, transparent, stats, t0, t1, pass_rows=()):
    width, height = size
    w, h = (region[2], region[3]) if region else (width, height)
    pass_values = render_passes.buffers(pass_rows, w * h)
    engine.update_stats("", stats + " | rendering")

    def on_progress(f):
        engine.update_progress(f)
        engine.update_stats("", "%s | rendering %d%%" % (stats, int(f * 100)))

    warnings = []
    try:
        pixels = render_pixels(exported, width, height, engine.test_break, on_progress, region=region,
                               warnings=warnings, passes=pass_values)
    except capi.IllumError as e:
        last_stats["status"] = e.status
        if not e.cancelled:
            fail(engine, "Illum render failed: %s" % exported.name_material_paths(str(e)))
        return
    t2 = time.perf_counter()
    report_warnings(engine, warnings)
    to_blender_alpha(pixels, exported.background, transparent)
    write_result(engine, pixels, w, h, pass_rows, pass_values)
    t3 = time.perf_counter()
    last_stats.update(export=t1 - t0, render=t2 - t1, result=t3 - t2, total=t3 - t0,
                      triangles=exported.triangle_count, width=w, height=h)
    engine.update_stats("", "%s | render %.2f s" % (stats, t2 - t1))


def report_warnings(engine, warnings):
    """A render that completed with a warning (a radiosity solve stopped at
    its iteration limit) shows it in the render's report and keeps it in
    last_stats["warnings"]."""
    if warnings:
        last_stats["warnings"] = list(warnings)
    for w in warnings:
        engine.report({"WARNING"}, "Illum: %s" % w)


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


# `illum render`'s exit status when the radiosity solve stopped at its
# iteration limit: the image is written, the warning is on stderr.
CLI_NOT_CONVERGED = 8


def run_cli(args, test_break=lambda: False, poll_seconds=0.02, warnings=None):
    """Runs `illum ARGS`; returns its stdout. Raises RenderFailed with the
    tool's own message, or capi.IllumError(CANCELLED) when test_break stopped it.
    With a `warnings` list, exit status CLI_NOT_CONVERGED is not a failure:
    the tool's warning lines are appended to it."""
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
    if proc.returncode == CLI_NOT_CONVERGED and warnings is not None:
        warnings.extend(line.strip() for line in err.splitlines() if "warning" in line.lower() or "radiosity" in line)
        return b"".join(out_chunks).decode("utf-8", "replace")
    if proc.returncode != 0:
        if proc.returncode < 0:
            raise RenderFailed("the illum process died with signal %d%s" % (-proc.returncode,
                               (": " + err) if err else ""))
        raise RenderFailed(err.splitlines()[-1] if err else "illum exited with status %d" % proc.returncode)
    return b"".join(out_chunks).decode("utf-8", "replace")


def _render_subprocess(engine, exported, width, height, stats, transparent, region=None):
    tmp = tempfile.mkdtemp(prefix="illum_render_")
    try:
        scene_path = os.path.join(tmp, "scene.json")
        image_path = os.path.join(tmp, "render.exr")
        exported.scene.save(scene_path, binary_buffers=True)
        engine.update_stats("", stats + " | rendering in a separate process")
        t1 = time.perf_counter()
        warnings = []
        try:
            run_cli(["render", scene_path, "-o", image_path, "--quiet", "--transparent",
                     "--width", str(width), "--height", str(height)] +
                    (["--region", ",".join(map(str, region))] if region else []), engine.test_break,
                    warnings=warnings)
        except capi.IllumError as e:
            if e.cancelled:
                return
            raise
        except RenderFailed as e:
            fail(engine, "Illum render failed: %s" % exported.name_material_paths(str(e)))
            return
        t2 = time.perf_counter()
        report_warnings(engine, warnings)
        w, h = (region[2], region[3]) if region else (width, height)
        pixels = to_blender_alpha(load_exr(image_path, w, h), exported.background, transparent)
        write_result(engine, pixels, w, h)
        last_stats.update(render=t2 - t1, subprocess=True)
    except (capi.IllumError, RenderFailed) as e:
        fail(engine, "Illum render failed: %s" % e)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
