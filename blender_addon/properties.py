# SPDX-License-Identifier: MIT
"""Illum's properties on scenes, materials, lights and worlds.

Ranges are exactly the scene format's (../shared/scene-format.md, version 1):
reflectances in [0,1], n >= 0, emission >= 0, ior >= 1, spot cutoff in
[0,90]. Every update callback tags the owning datablock, so the viewport's
view_update hears of the change.
"""
import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    IntProperty,
    PointerProperty,
)

from . import passes


def tag_update(self, context):
    """Tags the datablock that owns the property, so the depsgraph (and the
    viewport engine's view_update) sees the edit."""
    owner = self.id_data
    if owner is not None:
        owner.update_tag()
    if context is not None and getattr(context, "screen", None):
        for area in context.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


_initializing = False


def material_update(field):
    """The update callback of a material field. The first edit of a material
    whose values were never derived from its Blender settings derives the
    other fields first (export/material.py), so setting one slider from the UI
    or a script keeps the rest as the artist's material had them."""

    def update(self, context):
        global _initializing
        if not self.initialized and not _initializing:
            from .export import material as material_export

            _initializing = True
            try:
                material_export.initialize_from_blender(self.id_data, keep=(field,))
            finally:
                _initializing = False
        tag_update(self, context)

    return update


def _rgb(name, default, description, soft_max=1.0, hard_max=1.0, update=tag_update):
    return FloatVectorProperty(
        name=name,
        description=description,
        subtype="COLOR",
        size=3,
        min=0.0,
        max=hard_max,
        soft_max=soft_max,
        default=default,
        update=update,
    )


METHOD_ITEMS = [
    ("RASTER", "Raster", "Z-buffer rasterizing with flat, Gouraud or Phong shading"),
    ("RAYTRACE", "Ray Trace", "Whitted ray tracing: shadows, reflection, transmission"),
    ("RADIOSITY", "Radiosity", "Diffuse interreflection, view independent"),
]
MODEL_ITEMS = [
    ("PHONG", "Phong", "Phong's illumination model, as the seed writes it"),
    ("OPENGL", "OpenGL", "The OpenGL fixed-pipeline lighting model"),
]
SHADING_ITEMS = [
    ("FLAT", "Flat", "The model once per triangle"),
    ("GOURAUD", "Gouraud", "The model at the vertices, colours interpolated"),
    ("PHONG", "Phong", "Normals interpolated, the model at every pixel"),
]


class IllumSceneSettings(bpy.types.PropertyGroup):
    method: EnumProperty(name="Method", items=METHOD_ITEMS, default="RASTER", update=tag_update)
    model: EnumProperty(name="Model", items=MODEL_ITEMS, default="PHONG", update=tag_update)
    shading: EnumProperty(name="Shading", items=SHADING_ITEMS, default="GOURAUD", update=tag_update)
    local_viewer: BoolProperty(
        name="Local Viewer", description="OpenGL model: GL_LIGHT_MODEL_LOCAL_VIEWER", update=tag_update
    )
    two_sided: BoolProperty(
        name="Two Sided", description="OpenGL model: GL_LIGHT_MODEL_TWO_SIDE", update=tag_update
    )
    samples: IntProperty(
        name="Samples", description="Samples per pixel (a regular grid)", min=1, soft_max=64, max=4096,
        default=1, update=tag_update,
    )
    preview_samples: IntProperty(
        name="Viewport Samples", description="Samples per pixel in the viewport", min=1, soft_max=16,
        max=4096, default=1, update=tag_update,
    )
    max_depth: IntProperty(
        name="Max Depth", description="Ray tracing recursion depth", min=0, soft_max=16, max=64,
        default=5, update=tag_update,
    )
    area_samples: IntProperty(
        name="Area Samples", description="Ray tracing: shadow feelers per axis of an area light (its square "
        "per light and shaded point), a regular grid without jitter", min=1, soft_max=16, max=64, default=4,
        update=tag_update,
    )
    threads: IntProperty(
        name="Threads", description="Render threads; 0 uses every core", min=0, max=1024, default=0,
        update=tag_update,
    )
    radiosity_max_patch_size: FloatProperty(
        name="Max Patch Size", description="Radiosity: largest patch edge in world units; 0 derives it from "
        "the scene's size", min=0.0, soft_max=10.0, default=0.0, unit="LENGTH", update=tag_update,
    )
    radiosity_tolerance: FloatProperty(
        name="Tolerance", description="Radiosity: the residual at which the solver stops", min=1e-7,
        max=1.0, default=1e-3, precision=5, update=tag_update,
    )
    radiosity_max_iterations: IntProperty(
        name="Max Iterations", description="Radiosity: the solver stops here at the latest (the render then "
        "reports a warning with the bound it reached)", min=1, soft_max=10000, default=1000, update=tag_update,
    )
    # The hierarchical solver's accuracy (scene file render.radiosity.*,
    # tests/scenes/README.md): the format's ranges and defaults.
    radiosity_link_error: FloatProperty(
        name="Link Error", description="Radiosity: a link between two elements is accepted once the light it "
        "carries is below this share of the scene's mean brightness times a reference area; smaller is finer and "
        "slower", min=0.001, max=1.0, default=0.02, precision=3, step=0.1, update=tag_update,
    )
    radiosity_max_levels: IntProperty(
        name="Max Levels", description="Radiosity: how many times an element may be split below its patch (each "
        "level halves its sides); 0 keeps every patch whole", min=0, max=10, default=4, update=tag_update,
    )
    radiosity_cluster_distance: FloatProperty(
        name="Cluster Distance", description="Radiosity: a group of patches is linked whole only when farther "
        "than this many of its radii; larger is more accurate and costs about quadratically more links",
        min=1.0, max=100.0, soft_max=20.0, default=3.0, update=tag_update,
    )
    radiosity_visibility_rays: IntProperty(
        name="Visibility Rays", description="Radiosity: rays per link for the share of two elements that see "
        "each other (1, 4, 16 or 64 in effect: the next power of 4); more gives smoother shadow boundaries",
        min=1, max=64, default=4, update=tag_update,
    )
    radiosity_display: EnumProperty(
        name="Display", description="Radiosity: how the image shows the solution",
        items=[("TWO_PASS", "Two-Pass", "The lamps' direct light per pixel with shadow feelers (as the ray "
                "tracer), plus the indirect light gathered from the solution (a final gather): sharp shadows and spot "
                "edges"),
               ("GOURAUD", "Gouraud", "The seed's display: the whole solution averaged at the vertices and "
                "interpolated")],
        default="TWO_PASS", update=tag_update,
    )
    # passes (issue 15; blender_addon/passes.py): the final render's render passes
    passes: EnumProperty(
        name="Passes", options={"ENUM_FLAG"}, items=passes.PROPERTY_ITEMS, default=set(), update=passes.on_change,
        description="Render passes of a final render, for the compositor (the ray tracer's terms of the image; "
        "radiosity's emission, direct, indirect and background; raster's emission, ambient, diffuse, specular, "
        "background and the utility passes)",
    )


class IllumMaterialSettings(bpy.types.PropertyGroup):
    # False until the values have been derived from the Blender material once
    # (see export/material.py for the mapping); until then the exporter
    # derives them on the fly, so a material never set up still renders sensibly.
    initialized: BoolProperty(default=False, options={"HIDDEN"})
    kd: _rgb("Diffuse (kd)", (0.8, 0.8, 0.8), "Diffuse reflectivity per primary", update=material_update("kd"))
    ks: _rgb("Specular (ks)", (0.0, 0.0, 0.0), "Specular reflectivity per primary", update=material_update("ks"))
    n: FloatProperty(
        name="Shininess (n)", description="Phong exponent: larger is a smaller, sharper highlight",
        min=0.0, soft_max=200.0, max=1e6, default=1.0, update=material_update("n"),
    )
    use_ka: BoolProperty(
        name="Separate Ambient", description="OpenGL model: an ambient reflectivity other than kd",
        update=material_update("use_ka"),
    )
    ka: _rgb("Ambient (ka)", (0.8, 0.8, 0.8), "Ambient reflectivity (OpenGL model)", update=material_update("ka"))
    emission: _rgb(
        "Emission", (0.0, 0.0, 0.0),
        "OpenGL emission; the emissiveness E of a radiosity patch (may exceed 1)",
        soft_max=20.0, hard_max=1e6, update=material_update("emission"),
    )
    reflect: FloatProperty(
        name="Reflect", description="Fraction of light reflected (ray tracing)", min=0.0, max=1.0,
        default=0.0, subtype="FACTOR", update=material_update("reflect"),
    )
    reflect_color: _rgb("Reflect Colour", (1.0, 1.0, 1.0),
                        "Colour of the reflection: the reflectance per primary is Reflect times this "
                        "(a metal reflects its own colour)", update=material_update("reflect_color"))
    transmit: FloatProperty(
        name="Transmit", description="Fraction of light transmitted (ray tracing)", min=0.0, max=1.0,
        default=0.0, subtype="FACTOR", update=material_update("transmit"),
    )
    ior: FloatProperty(
        name="IOR", description="Index of refraction (ray tracing)", min=1.0, soft_max=3.0, max=100.0,
        default=1.0, update=material_update("ior"),
    )
    tint: _rgb("Tint", (1.0, 1.0, 1.0), "Colour that light passing through the surface takes on",
               update=material_update("tint"))
    fresnel: BoolProperty(
        name="Fresnel", description="A dielectric: reflect F times transmit as well and transmit (1 - F) times "
        "transmit, F the Fresnel reflectance at the angle of incidence",
        update=material_update("fresnel"),
    )


class IllumLightSettings(bpy.types.PropertyGroup):
    intensity: FloatProperty(
        name="Intensity", description="Phong's Ip is the light's colour times this", min=0.0, max=1.0,
        default=1.0, subtype="FACTOR", update=tag_update,
    )
    ambient: _rgb("Ambient", (0.0, 0.0, 0.0), "OpenGL per-light ambient colour")
    use_separate_colors: BoolProperty(
        name="Separate Diffuse/Specular", description="OpenGL per-light diffuse and specular colours "
        "other than the light's colour", update=tag_update,
    )
    diffuse: _rgb("Diffuse", (1.0, 1.0, 1.0), "OpenGL per-light diffuse colour")
    specular: _rgb("Specular", (1.0, 1.0, 1.0), "OpenGL per-light specular colour")
    attenuation: FloatVectorProperty(
        name="Attenuation", description="OpenGL 1/(kc + kl d + kq d^2); not all zero", size=3, min=0.0,
        soft_max=2.0, default=(1.0, 0.0, 0.0), update=tag_update,
    )
    falloff: EnumProperty(
        name="Falloff", description="Phong's model: divide the diffuse term by the distance d",
        items=[("NONE", "None", "d = 1"), ("LINEAR", "Linear", "Divide the diffuse term by d")],
        default="NONE", update=tag_update,
    )
    use_blender_spot: BoolProperty(
        name="From Spot Shape", description="Cutoff = Spot Size / 2 and the exponent from Spot Blend",
        default=True, update=tag_update,
    )
    cutoff: FloatProperty(
        name="Cutoff", description="Spotlight cone half-angle in degrees", min=0.0, max=90.0,
        default=45.0, update=tag_update,
    )
    exponent: FloatProperty(
        name="Exponent", description="Spotlight exponent", min=0.0, soft_max=128.0, max=1e4,
        default=0.0, update=tag_update,
    )
    eye_space: BoolProperty(
        name="Moves with Camera", description="Position and direction are in camera space", update=tag_update,
    )
    use_soft_shadows: BoolProperty(
        name="Soft Shadows", description="Ray tracing: shadows from the light's surface (an area light's shape, "
        "a point or spot light's Radius), sampled by Area Samples squared shadow feelers; off: from its centre",
        default=True, update=tag_update,
    )


class IllumWorldSettings(bpy.types.PropertyGroup):
    use_world_color: BoolProperty(
        name="From World Colour", description="Ambient and background from the world's colour",
        default=True, update=tag_update,
    )
    ambient: _rgb("Ambient", (0.05, 0.05, 0.05), "Ia of Phong's model; the OpenGL global ambient")
    background: _rgb("Background", (0.05, 0.05, 0.05), "Colour where no surface is hit")


classes = (IllumSceneSettings, IllumMaterialSettings, IllumLightSettings, IllumWorldSettings)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.illum = PointerProperty(type=IllumSceneSettings)
    bpy.types.Material.illum = PointerProperty(type=IllumMaterialSettings)
    bpy.types.Light.illum = PointerProperty(type=IllumLightSettings)
    bpy.types.World.illum = PointerProperty(type=IllumWorldSettings)


def unregister():
    del bpy.types.World.illum
    del bpy.types.Light.illum
    del bpy.types.Material.illum
    del bpy.types.Scene.illum
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
