# SPDX-License-Identifier: MIT
"""The Illum render engine: a thin RenderEngine that hands final renders to
render.py and the Rendered viewport to viewport.py."""
import bpy

from . import passes
from . import preferences
from . import render
from . import viewport


class IllumRenderEngine(bpy.types.RenderEngine):
    bl_idname = "ILLUM"
    bl_label = "Illum"
    bl_use_preview = True
    bl_use_shading_nodes_custom = False
    bl_use_postprocess = True

    def __init__(self, *args, **kwargs):
        # Blender 4.4+ passes arguments that must reach RenderEngine.__init__.
        super().__init__(*args, **kwargs)
        self.viewport = None

    def __del__(self):
        try:
            if self.viewport is not None:
                self.viewport.free()
        except (AttributeError, ReferenceError):
            pass

    def render(self, depsgraph):
        try:
            render.render_final(self, depsgraph, use_subprocess=preferences.use_subprocess() and not self.is_preview)
        except Exception as e:  # the last line of defence: a report, never a traceback
            render.fail(self, "Illum: unexpected error: %s: %s" % (type(e).__name__, e))

    def update_render_passes(self, scene=None, renderlayer=None):
        try:
            passes.register_passes(self, scene, renderlayer)
        except Exception as e:
            self.report({"ERROR"}, "Illum passes: %s: %s" % (type(e).__name__, e))

    def view_update(self, context, depsgraph):
        try:
            if self.viewport is None:
                self.viewport = viewport.ViewportSession()
            self.viewport.update(self, context, depsgraph)
        except Exception as e:
            self.report({"ERROR"}, "Illum viewport: %s: %s" % (type(e).__name__, e))

    def view_draw(self, context, depsgraph):
        try:
            if self.viewport is None:
                self.viewport = viewport.ViewportSession()
                self.viewport.update(self, context, depsgraph)
            self.viewport.draw(self, context, depsgraph)
        except Exception as e:
            self.report({"ERROR"}, "Illum viewport: %s: %s" % (type(e).__name__, e))


def register():
    bpy.utils.register_class(IllumRenderEngine)


def unregister():
    bpy.utils.unregister_class(IllumRenderEngine)
