# SPDX-License-Identifier: MIT
"""Operators: export a scene file, derive material values, compare with
POV-Ray, bake radiosity into colour attributes."""
import json
import os
import tempfile
import webbrowser

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from . import capi
from . import render as final_render
from .export import material as material_export
from .export import scene as scene_export


class EXPORT_SCENE_OT_illum(bpy.types.Operator, ExportHelper):
    """Export the evaluated scene as an Illum scene file, for the illum command line tool or POV-Ray"""

    bl_idname = "export_scene.illum"
    bl_label = "Export Illum Scene"
    bl_options = {"PRESET"}
    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={"HIDDEN"})
    binary_buffers: BoolProperty(
        name="Binary Buffers", description="Arrays in a .bin file beside the .json (smaller, faster) instead of "
        "inline", default=True,
    )

    def execute(self, context):
        depsgraph = context.evaluated_depsgraph_get()
        try:
            warnings = scene_export.save_scene_file(depsgraph, self.filepath, self.binary_buffers)
        except (scene_export.ExportError, capi.IllumError) as e:
            self.report({"ERROR"}, "Illum export failed: %s" % e)
            return {"CANCELLED"}
        for w in warnings:
            self.report({"WARNING"}, w)
        self.report({"INFO"}, "Exported %s" % self.filepath)
        return {"FINISHED"}


class ILLUM_OT_material_from_blender(bpy.types.Operator):
    """Set the Illum values of this material from its Principled BSDF (or viewport display) settings"""

    bl_idname = "illum.material_from_blender"
    bl_label = "Set from Blender Material"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return getattr(context, "material", None) is not None

    def execute(self, context):
        material_export.initialize_from_blender(context.material)
        context.material.update_tag()
        return {"FINISHED"}


def _compare_dir(context):
    if bpy.data.filepath:
        return bpy.path.abspath("//illum_compare")
    return os.path.join(tempfile.gettempdir(), "illum_compare")


class ILLUM_OT_compare_povray(bpy.types.Operator):
    """Export the scene, render it with Illum and with POV-Ray (illum compare), and show both images and the report"""

    bl_idname = "illum.compare_povray"
    bl_label = "Compare with POV-Ray"
    directory: StringProperty(name="Report Folder", subtype="DIR_PATH", default="")
    open_report: BoolProperty(name="Open Report", default=True)
    # `illum compare --pass`: the passes POV-Ray can draw alone
    # (povray_compare/README.md); the CLI refuses the rest with the reason.
    render_pass: EnumProperty(
        name="Pass",
        description="Compare the whole image, or one render pass with POV-Ray's other terms switched off",
        items=[("COMBINED", "Combined", "The whole image"),
               ("emission", "Emission", "The emission pass alone"),
               ("ambient", "Ambient", "The ambient pass alone"),
               ("diffuse", "Diffuse", "The diffuse pass alone"),
               ("specular", "Specular", "The specular pass alone"),
               ("background", "Background", "The background pass alone")],
        default="COMBINED")

    def execute(self, context):
        out_dir = bpy.path.abspath(self.directory) if self.directory else _compare_dir(context)
        os.makedirs(out_dir, exist_ok=True)
        scene_path = os.path.join(out_dir, "scene.json")
        report_dir = os.path.join(out_dir, "report")
        try:
            scene_export.save_scene_file(context.evaluated_depsgraph_get(), scene_path)
            context.window_manager.progress_begin(0, 1)
            try:
                args = ["compare", scene_path, "-o", report_dir]
                if self.render_pass != "COMBINED":
                    args += ["--pass", self.render_pass]
                final_render.run_cli(args)
            except final_render.RenderFailed:
                # A comparison beyond the thresholds exits non-zero but
                # writes its report: that is a verdict, not a failure.
                if report_verdict(report_dir) is None:
                    raise
            finally:
                context.window_manager.progress_end()
        except (scene_export.ExportError, capi.IllumError, final_render.RenderFailed) as e:
            self.report({"ERROR"}, "Illum compare failed: %s" % e)
            return {"CANCELLED"}
        images = load_report_images(report_dir)
        show_in_image_editor(context, images)
        summary = report_summary(report_dir)
        html = os.path.join(report_dir, "report.html")
        if self.open_report and os.path.isfile(html) and not bpy.app.background:
            webbrowser.open("file://" + html)
        verdict = report_verdict(report_dir)
        verdict_text = {True: "PASS", False: "FAIL"}.get(verdict, "no verdict")
        self.report({"INFO"} if verdict else {"WARNING"},
                    "Illum vs POV-Ray: %s, %s (%s)" % (verdict_text, summary or "see the report", html))
        return {"FINISHED"}


def load_report_images(report_dir):
    """Every image in the report folder, loaded (or reloaded) into bpy.data.images."""
    images = []
    if not os.path.isdir(report_dir):
        return images
    for name in sorted(os.listdir(report_dir)):
        if os.path.splitext(name)[1].lower() in {".png", ".exr"}:
            path = os.path.join(report_dir, name)
            image = bpy.data.images.load(path, check_existing=True)
            image.reload()
            images.append(image)
    return images


def report_verdict(report_dir):
    """True or False: whether the comparison passed its thresholds (the
    default exact ones unless a file was given); None without a report."""
    try:
        with open(os.path.join(report_dir, "report.json"), encoding="utf-8") as f:
            verdict = json.load(f).get("verdict")
    except (OSError, ValueError, AttributeError):
        return None
    return bool(verdict.get("pass")) if isinstance(verdict, dict) else None


def report_summary(report_dir):
    try:
        with open(os.path.join(report_dir, "report.json"), encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError):
        return ""
    metrics = data.get("metrics", data) if isinstance(data, dict) else {}
    parts = ["%s %s" % (k, v) for k, v in metrics.items() if isinstance(v, (int, float))][:4]
    return ", ".join(parts)


def show_in_image_editor(context, images):
    if not images or context.screen is None:
        return
    editors = [a for a in context.screen.areas if a.type == "IMAGE_EDITOR"]
    for area, image in zip(editors, images):
        area.spaces.active.image = image


# ---- radiosity bake ---------------------------------------------------------


class ILLUM_OT_bake_radiosity(bpy.types.Operator):
    """Solve radiosity for the scene and store each mesh's vertex brightness in a float colour attribute"""

    bl_idname = "illum.bake_radiosity"
    bl_label = "Bake Radiosity to Attribute"
    bl_options = {"REGISTER", "UNDO"}
    attribute: StringProperty(name="Attribute", default="illum_radiosity")

    def execute(self, context):
        depsgraph = context.evaluated_depsgraph_get()
        try:
            baked, skipped = bake_radiosity(depsgraph, self.attribute)
        except (scene_export.ExportError, capi.IllumError) as e:
            self.report({"ERROR"}, "Illum radiosity bake failed: %s" % e)
            return {"CANCELLED"}
        if skipped:
            self.report({"WARNING"}, "Not baked (modifiers change their topology, or instances): %s"
                        % ", ".join(sorted(skipped)))
        self.report({"INFO"}, "Baked radiosity into '%s' on %d meshes" % (self.attribute, len(baked)))
        return {"FINISHED"}


def bake_radiosity(depsgraph, attribute_name):
    """Solves radiosity on the exported scene and writes each mesh's per-corner
    brightness into a FLOAT_COLOR corner attribute `attribute_name` of the
    original mesh (which is the only thing changed). Returns the names of the
    meshes written and of the objects that could not be (their evaluated
    triangles do not correspond to the original mesh's)."""
    exported = scene_export.export_depsgraph(depsgraph)
    try:
        colors = capi.radiosity_vertex_colors(exported.scene, [a.vertex_count for _o, a in exported.mesh_objects])
        written, skipped = [], set()
        done = set()
        for (owner, arrays), rgb in zip(exported.mesh_objects, colors):
            obj = bpy.data.objects.get(owner)
            if obj is None or obj.type != "MESH":
                skipped.add(owner)
                continue
            if obj.data.name in done:
                continue
            corner_rgb = corner_colors(obj.data, arrays, rgb)
            if corner_rgb is None:
                skipped.add(owner)
                continue
            mesh = obj.data
            attr = mesh.attributes.get(attribute_name)
            if attr is not None and (attr.domain != "CORNER" or attr.data_type != "FLOAT_COLOR"):
                mesh.attributes.remove(attr)
                attr = None
            if attr is None:
                attr = mesh.attributes.new(attribute_name, "FLOAT_COLOR", "CORNER")
            rgba = np.ones((len(corner_rgb), 4), dtype=np.float32)
            rgba[:, :3] = corner_rgb
            attr.data.foreach_set("color", rgba.reshape(-1))
            mesh.update()
            written.append(mesh.name)
            done.add(mesh.name)
        return written, skipped
    finally:
        exported.close()


def corner_colors(original_mesh, arrays, vertex_rgb):
    """Per-corner colours of the original mesh from the exported vertices'
    colours; None when modifiers changed the topology (then the evaluated
    corners do not correspond to the original's)."""
    loop_count = len(original_mesh.loops)
    original_mesh.calc_loop_triangles()
    tri_loops = np.empty(len(original_mesh.loop_triangles) * 3, dtype=np.uint32)
    original_mesh.loop_triangles.foreach_get("loops", tri_loops)
    if len(tri_loops) != len(arrays.triangles):
        return None
    rgb = np.asarray(vertex_rgb, dtype=np.float32).reshape(-1, 3)
    out = np.zeros((loop_count, 3), dtype=np.float32)
    out[tri_loops] = rgb[arrays.triangles]
    return out


classes = (EXPORT_SCENE_OT_illum, ILLUM_OT_material_from_blender, ILLUM_OT_compare_povray, ILLUM_OT_bake_radiosity)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
