# SPDX-License-Identifier: MIT
"""Add-on preferences: where the library and the CLI are, and whether final
renders run in a separate process."""
import bpy
from bpy.props import BoolProperty, StringProperty

from . import capi

ADDON = __package__


def _prefs():
    addon = bpy.context.preferences.addons.get(ADDON)
    return addon.preferences if addon is not None else None


def use_subprocess():
    p = _prefs()
    return bool(p and p.use_subprocess)


def cli_path():
    p = _prefs()
    return bpy.path.abspath(p.cli_path) if p and p.cli_path else ""


def _library_changed(self, context):
    capi.set_preference_path(self.library_path)


class IllumPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON

    use_subprocess: BoolProperty(
        name="Render in a Separate Process",
        description="Final renders run the illum command line tool on an exported scene file, so a fault in the "
        "renderer can never take Blender down (slower: the scene goes through a file)",
        default=False,
    )
    library_path: StringProperty(
        name="Library", description="libillum.so to use instead of the one shipped with the add-on "
        "(takes effect after a restart)", subtype="FILE_PATH", update=_library_changed,
    )
    cli_path: StringProperty(
        name="illum Tool", description="The illum command line tool (for Compare with POV-Ray and "
        "separate-process renders); empty: the shipped one, then PATH", subtype="FILE_PATH",
    )

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "use_subprocess")
        layout.prop(self, "library_path")
        layout.prop(self, "cli_path")
        try:
            major, minor, patch = capi.version()
            layout.label(text="libillum %d.%d.%d: %s" % (major, minor, patch, capi.library_path()), icon="CHECKMARK")
        except capi.IllumError as e:
            layout.label(text=str(e)[:200], icon="ERROR")


def register():
    bpy.utils.register_class(IllumPreferences)
    p = _prefs()
    if p is not None:
        capi.set_preference_path(p.library_path)


def unregister():
    bpy.utils.unregister_class(IllumPreferences)
