# SPDX-License-Identifier: MIT
"""Render passes (illum.h "passes"): the seed's terms of the image, one
Blender render pass each, so the compositor can use them.

The summed passes (Emission .. Background) add up to Combined before its
display clamp (with one sample exactly, film opaque). Depth, Normal, IndexOB
and IndexMA carry Blender's own pass names, so nodes that expect them (Z
combine, Normal, ID Mask) take them. IndexOB / IndexMA hold the object's /
material's place in the exported scene plus 1 (0 on background), not the
Blender pass_index. Every method produces passes, each its own
(illum_get_pass_info says which): the ray tracer all but Direct and
Indirect; radiosity Emission, Direct, Indirect and Background; the raster
methods Emission, Ambient, Diffuse, Specular, Background and the utility
passes."""
import numpy as np

from . import capi

# (property id, IllumPass, Blender pass name, channels, channel ids, pass type, description)
TABLE = (
    ("EMISSION", capi.PASS_EMISSION, "Emission", 3, "RGB", "COLOR", "The OpenGL model's material emission"),
    ("AMBIENT", capi.PASS_AMBIENT, "Ambient", 3, "RGB", "COLOR", "Ambient light (Phong: Ia kd)"),
    ("DIFFUSE", capi.PASS_DIFFUSE, "Diffuse", 3, "RGB", "COLOR", "Every light's diffuse term, shadowed"),
    ("SPECULAR", capi.PASS_SPECULAR, "Specular", 3, "RGB", "COLOR", "Every light's specular term, shadowed"),
    ("REFLECTION", capi.PASS_REFLECTION, "Reflection", 3, "RGB", "COLOR", "rho_rg I_reflect: what mirrors show"),
    ("TRANSMISSION", capi.PASS_TRANSMISSION, "Transmission", 3, "RGB", "COLOR", "rho_tg I_xmit: what glass shows"),
    ("BACKGROUND", capi.PASS_BACKGROUND, "Background", 3, "RGB", "COLOR", "The world colour where no surface is"),
    ("DIRECT", capi.PASS_DIRECT, "Direct", 3, "RGB", "COLOR", "Radiosity: the lamps' and emitters' direct light"),
    ("INDIRECT", capi.PASS_INDIRECT, "Indirect", 3, "RGB", "COLOR", "Radiosity: interreflected light"),
    ("DEPTH", capi.PASS_DEPTH, "Depth", 1, "Z", "VALUE", "Distance along the view axis; 1e10 on background"),
    ("NORMAL", capi.PASS_NORMAL, "Normal", 3, "XYZ", "VECTOR", "World-space normal the lighting used"),
    ("OBJECT_INDEX", capi.PASS_OBJECT_INDEX, "IndexOB", 1, "X", "VALUE", "Object's place in the export + 1"),
    ("MATERIAL_INDEX", capi.PASS_MATERIAL_INDEX, "IndexMA", 1, "X", "VALUE", "Material's place in the export + 1"),
)

PROPERTY_ITEMS = [(row[0], row[2], row[6]) for row in TABLE]


def chosen(scene):
    """The rows of TABLE a final render of `scene` fills: those chosen in
    its Illum settings that its method produces (illum_get_pass_info)."""
    s = scene.illum
    method = capi.METHODS.get(s.method, capi.METHOD_RASTER)
    rows = []
    for row in TABLE:
        if row[0] not in s.passes:
            continue
        _name, _channels, methods = capi.pass_info(row[1])
        if methods & (1 << method):
            rows.append(row)
    return rows


def on_change(settings, context):
    """The passes property changed: the Render Layers nodes ask again."""
    for view_layer in context.scene.view_layers:
        view_layer.update_render_passes()


def register_passes(engine, scene, view_layer):
    """RenderEngine.update_render_passes: the passes the compositor's Render
    Layers node shows."""
    engine.register_pass(scene, view_layer, "Combined", 4, "RGBA", "COLOR")
    for row in chosen(scene):
        engine.register_pass(scene, view_layer, row[2], row[3], row[4], row[5])


def buffers(rows, pixel_count):
    """{IllumPass: float32 array} for the library to fill."""
    return {row[1]: np.empty(pixel_count * row[3], dtype=np.float32) for row in rows}


def add_to_result(engine, rows):
    """Before begin_result: the passes the result must hold."""
    for row in rows:
        engine.add_pass(row[2], row[3], row[4])


def write(layer, rows, values):
    """Each pass's buffer into the render result's pass of its name."""
    for row in rows:
        layer.passes[row[2]].rect.foreach_set(values[row[1]].reshape(-1, row[3]))
