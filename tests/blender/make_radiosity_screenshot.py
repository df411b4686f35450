# SPDX-License-Identifier: MIT
"""Takes a screenshot of the Properties editor on Render Properties with
the method Radiosity: the Illum panel, its Radiosity sub-panel and that
one's Advanced sub-panel opened (the solver's accuracy settings). Run in a
window as make_screenshot.py says, with this script, the PNG to write
(blender_addon/docs/radiosity_panel.png) and a 1600x1200 screen (the
default layout's Properties editor then holds the whole Illum panel).
"""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

TARGET = T.screenshot_target("radiosity_panel.png")
ui = T.submodule("ui")


def open_advanced():
    """Registers the Advanced sub-panel again without DEFAULT_CLOSED, so that
    it shows open (a panel's open state is not reachable from Python)."""
    panel = ui.ILLUM_PT_radiosity_advanced
    bpy.utils.unregister_class(panel)
    panel.bl_options = set()
    bpy.utils.register_class(panel)


def properties_area():
    """Blender's Properties editor (a new one has no tabs until it has been
    drawn, so the one of the default layout)."""
    return next(a for a in bpy.context.window.screen.areas if a.type == "PROPERTIES")


def setup():
    scene = T.build_scene()
    scene.illum.method = "RADIOSITY"
    open_advanced()
    return None


def show():
    # A step of its own after the scene is built, and a redraw asked for:
    # without them the screenshot showed the Object tab.
    area = properties_area()
    area.spaces.active.context = "RENDER"
    area.tag_redraw()
    return None


bpy.app.timers.register(setup, first_interval=1.0)
bpy.app.timers.register(show, first_interval=2.0)
bpy.app.timers.register(lambda: T.take_screenshot(TARGET, area=properties_area()), first_interval=3.5)
