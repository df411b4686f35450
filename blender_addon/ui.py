# SPDX-License-Identifier: MIT
"""Panels for Illum's settings, and which of Blender's own panels apply."""
import bpy


ENGINE = "ILLUM"

# Blender's panels written for any engine (they list BLENDER_RENDER) that do
# not apply to Illum.
EXCLUDED = {
    "RENDER_PT_freestyle", "RENDER_PT_gpencil", "RENDER_PT_simplify_greasepencil", "MATERIAL_PT_freestyle_line",
    "DATA_PT_lightprobe", "DATA_PT_lightprobe_display", "DATA_PT_lightprobe_parallax",
    "DATA_PT_lightprobe_visibility", "DATA_PT_context_lightprobe",
}
# Panels written for EEVEE that show what Illum reads (material slots, the
# world colour, previews). The node tree is not shown: Illum reads a
# Principled BSDF only to derive a material's first values (Shading workspace).
INCLUDED = {
    "EEVEE_MATERIAL_PT_context_material", "MATERIAL_PT_preview", "EEVEE_WORLD_PT_surface",
}


def compatible_panels():
    for panel in bpy.types.Panel.__subclasses__():
        engines = getattr(panel, "COMPAT_ENGINES", None)
        if engines is None:
            continue
        name = panel.__name__
        if name in INCLUDED or ("BLENDER_RENDER" in engines and name not in EXCLUDED
                                and not name.startswith("VIEWLAYER_PT_freestyle")):
            yield panel


class IllumPanel:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    COMPAT_ENGINES = {ENGINE}
    # The context member a panel edits ("material", "light", "world"): the
    # panel shows only when there is one. None: always on Illum.
    context_data = None

    @classmethod
    def poll(cls, context):
        if context.engine not in cls.COMPAT_ENGINES:
            return False
        return cls.context_data is None or getattr(context, cls.context_data, None) is not None

    def split_layout(self):
        """The panel's layout with labels left of their values, as Blender's own
        property panels (property split, no animation decorators)."""
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        return layout


class ILLUM_PT_render(IllumPanel, bpy.types.Panel):
    bl_label = "Illum"
    bl_context = "render"

    def draw(self, context):
        layout = self.split_layout()
        s = context.scene.illum
        layout.prop(s, "method")
        layout.prop(s, "model")
        row = layout.row()
        row.active = s.method == "RASTER"
        row.prop(s, "shading")
        if s.model == "OPENGL":
            col = layout.column(heading="OpenGL")
            col.prop(s, "local_viewer")
            col.prop(s, "two_sided")
        col = layout.column(align=True)
        col.prop(s, "samples", text="Samples Render")
        col.prop(s, "preview_samples", text="Viewport")
        row = layout.row()
        row.active = s.method == "RAYTRACE"
        row.prop(s, "max_depth")
        row = layout.row()
        row.active = s.method == "RAYTRACE"
        row.prop(s, "area_samples")
        layout.prop(s, "threads")


class RadiosityPanel(IllumPanel):
    """A panel of radiosity settings, greyed out unless the method is Radiosity."""
    bl_context = "render"
    settings = ()  # the properties it shows, in order

    def draw_settings(self, context):
        layout = self.split_layout()
        s = context.scene.illum
        layout.active = s.method == "RADIOSITY"
        for name in self.settings:
            layout.prop(s, name)
        return layout


class ILLUM_PT_radiosity(RadiosityPanel, bpy.types.Panel):
    bl_label = "Radiosity"
    bl_parent_id = "ILLUM_PT_render"
    settings = ("radiosity_max_patch_size", "radiosity_tolerance", "radiosity_max_iterations", "radiosity_display")

    def draw(self, context):
        self.draw_settings(context).operator("illum.bake_radiosity", icon="RENDER_STILL")


class ILLUM_PT_radiosity_advanced(RadiosityPanel, bpy.types.Panel):
    """The hierarchical solver's accuracy (render.radiosity.* of the scene
    format, tests/scenes/README.md): the solution's smoothness against its
    time."""
    bl_label = "Advanced"
    bl_parent_id = "ILLUM_PT_radiosity"
    bl_options = {"DEFAULT_CLOSED"}
    settings = ("radiosity_link_error", "radiosity_max_levels", "radiosity_cluster_distance",
                "radiosity_visibility_rays")

    def draw(self, context):
        self.draw_settings(context)


class ILLUM_PT_passes(IllumPanel, bpy.types.Panel):
    """Render passes (blender_addon/passes.py), where Blender keeps passes."""
    bl_label = "Illum Passes"
    bl_context = "view_layer"

    def draw(self, context):
        layout = self.layout
        s = context.scene.illum
        layout.column().prop(s, "passes")
        if s.method == "RASTER":
            layout.label(text="Raster: no Reflection, Transmission, Direct or Indirect", icon="INFO")
        elif s.method == "RADIOSITY":
            layout.label(text="Radiosity: Emission, Direct, Indirect and Background", icon="INFO")


class ILLUM_PT_tools(IllumPanel, bpy.types.Panel):
    bl_label = "Compare and Export"
    bl_context = "render"
    bl_parent_id = "ILLUM_PT_render"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        layout.operator("illum.compare_povray", icon="IMAGE_REFERENCE")
        layout.operator("export_scene.illum", icon="EXPORT")


class ILLUM_PT_material(IllumPanel, bpy.types.Panel):
    bl_label = "Illum Material"
    bl_context = "material"
    context_data = "material"

    def draw(self, context):
        layout = self.split_layout()
        p = context.material.illum
        if not p.initialized:
            layout.label(text="Values follow the Blender material until edited", icon="INFO")
        layout.prop(p, "kd")
        layout.prop(p, "ks")
        layout.prop(p, "n")
        layout.prop(p, "use_ka")
        row = layout.row()
        row.active = p.use_ka
        row.prop(p, "ka")
        layout.prop(p, "emission")
        col = layout.column(heading="Ray Tracing")
        col.prop(p, "reflect")
        col.prop(p, "reflect_color")
        col.prop(p, "transmit")
        col.prop(p, "ior")
        col.prop(p, "tint")
        col.prop(p, "fresnel")
        layout.operator("illum.material_from_blender", icon="FILE_REFRESH")


class ILLUM_PT_light(IllumPanel, bpy.types.Panel):
    bl_label = "Illum Light"
    bl_context = "data"
    context_data = "light"

    def draw(self, context):
        layout = self.split_layout()
        light = context.light
        p = light.illum
        layout.prop(p, "intensity")
        layout.prop(p, "falloff")
        col = layout.column(heading="OpenGL")
        col.prop(p, "ambient")
        col.prop(p, "use_separate_colors")
        sub = col.column()
        sub.active = p.use_separate_colors
        sub.prop(p, "diffuse")
        sub.prop(p, "specular")
        if light.type != "SUN":
            col.prop(p, "attenuation")
        if light.type == "SPOT":
            col = layout.column(heading="Spot")
            col.prop(p, "use_blender_spot")
            sub = col.column()
            sub.active = not p.use_blender_spot
            sub.prop(p, "cutoff")
            sub.prop(p, "exponent")
        layout.prop(p, "eye_space")
        if light.type != "SUN":
            col = layout.column(heading="Shadows")
            col.prop(p, "use_soft_shadows")
            if light.type in ("POINT", "SPOT"):
                sub = col.column()
                sub.active = p.use_soft_shadows
                sub.prop(light, "shadow_soft_size", text="Radius")


class ILLUM_PT_world(IllumPanel, bpy.types.Panel):
    bl_label = "Illum World"
    bl_context = "world"
    context_data = "world"

    def draw(self, context):
        layout = self.split_layout()
        p = context.world.illum
        layout.prop(p, "use_world_color")
        col = layout.column()
        col.active = not p.use_world_color
        col.prop(p, "ambient")
        col.prop(p, "background")


def menu_export(self, context):
    self.layout.operator("export_scene.illum", text="Illum Scene (.json)")


classes = (ILLUM_PT_render, ILLUM_PT_radiosity, ILLUM_PT_radiosity_advanced, ILLUM_PT_passes, ILLUM_PT_tools, ILLUM_PT_material, ILLUM_PT_light, ILLUM_PT_world)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    for panel in compatible_panels():
        panel.COMPAT_ENGINES.add(ENGINE)
    bpy.types.TOPBAR_MT_file_export.append(menu_export)


def unregister():
    bpy.types.TOPBAR_MT_file_export.remove(menu_export)
    for panel in compatible_panels():
        panel.COMPAT_ENGINES.discard(ENGINE)
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)


