# SPDX-License-Identifier: MIT
"""Illum for Blender: Phong's and the OpenGL illumination models, flat,
Gouraud and Phong shading, Whitted ray tracing and radiosity, as a render
engine. See README.md beside this file."""

bl_info = {
    "name": "Illum",
    "author": "The Illum authors",
    "version": (0, 0, 0),  # placeholder: staging writes CMake's project version here
    "blender": (3, 4, 0),
    "location": "Render Properties > Render Engine > Illum; File > Export > Illum Scene",
    "description": "Classic illumination models (Phong, OpenGL), Whitted ray tracing and radiosity",
    "category": "Render",
    "support": "COMMUNITY",
}

if "bpy" in locals():
    import importlib

    for _m in ("capi", "properties", "preferences", "render", "viewport", "engine", "operators", "ui", "handlers"):
        if _m in locals():
            importlib.reload(locals()[_m])

import bpy  # noqa: E402

from . import engine  # noqa: E402
from . import handlers  # noqa: E402
from . import operators  # noqa: E402
from . import preferences  # noqa: E402
from . import properties  # noqa: E402
from . import ui  # noqa: E402

# Order matters: properties before the classes whose draw() reads them,
# the engine before the panels that name it in COMPAT_ENGINES.
_modules = (properties, preferences, engine, operators, ui, handlers)


def register():
    for m in _modules:
        m.register()


def unregister():
    for m in reversed(_modules):
        m.unregister()
