# SPDX-License-Identifier: MIT
"""Derives Illum values for materials that have none yet (see
export/material.py), once, when the scene uses Illum. Runs from a timer after
a depsgraph update or a file load, never inside the depsgraph evaluation."""
import bpy
from bpy.app.handlers import persistent

from .export import material as material_export


def _initialize_pending():
    scene = bpy.context.scene
    if scene is None or scene.render.engine != "ILLUM":
        return None
    for mat in bpy.data.materials:
        if mat.library is None and not mat.illum.initialized:
            material_export.initialize_from_blender(mat)
    return None


def _needs_init():
    return any(m.library is None and not m.illum.initialized for m in bpy.data.materials)


@persistent
def _on_update(*_args):
    scene = bpy.context.scene
    if scene is None or scene.render.engine != "ILLUM" or not _needs_init():
        return
    if not bpy.app.timers.is_registered(_initialize_pending):
        bpy.app.timers.register(_initialize_pending, first_interval=0.0)


def register():
    bpy.app.handlers.depsgraph_update_post.append(_on_update)
    bpy.app.handlers.load_post.append(_on_update)


def unregister():
    for handler_list in (bpy.app.handlers.depsgraph_update_post, bpy.app.handlers.load_post):
        if _on_update in handler_list:
            handler_list.remove(_on_update)
