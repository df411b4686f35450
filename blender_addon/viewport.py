# SPDX-License-Identifier: MIT
"""The Rendered viewport (RenderEngine.view_update / view_draw).

One library scene is kept per viewport engine. view_update sends only what
changed: a material's values (illum_set_material: the library re-shades
without re-exporting), a light (illum_set_light), an object's transform
(illum_set_mesh_transform), an object's geometry (illum_set_mesh: an edit in
edit mode or of a modifier), the world and the render settings. Objects added
or removed, or a change of instanced geometry, export the scene again
(illum.h has no call that adds instances or removes a mesh). view_draw
reads the view from the region (a camera move never re-exports geometry),
renders synchronously with the viewport sample count, and draws the image as a
gpu texture between bind_display_space_shader and unbind_display_space_shader,
so Blender's colour management applies. While the region is being resized
the previous image is stretched and the new size is rendered only once the
size has stayed the same for RESIZE_DEBOUNCE seconds. While a full-size
render takes longer than QUICK_ABOVE, an edit is first drawn at half the
resolution and refined once the edits pause (as the sliders are dragged).
"""
import time

import bpy
import gpu
from gpu_extras.presets import draw_texture_2d

from . import capi
from . import render as final_render
from .export import camera as camera_export
from .export import scene as scene_export

RESIZE_DEBOUNCE = 0.15
# A full render slower than this makes edits show a half-resolution image
# first, refined to full resolution REFINE_AFTER seconds after the last edit.
QUICK_ABOVE = 0.05
REFINE_AFTER = 0.25
# Half floats: what Blender's own engines draw with; the upload is cheaper than RGBA32F here.
TEXTURE_FORMAT = "RGBA16F"

# Figures of the last viewport draw, for the viewport benchmark/test.
last_stats = {}


def _camera_key(desc):
    return (desc.orthographic, tuple(desc.world_from_camera), round(desc.fov_y, 6), round(desc.ortho_height, 6),
            desc.width, desc.height, round(desc.near_clip, 7), round(desc.far_clip, 3))


class ViewportSession:
    def __init__(self):
        self.exported = None
        self.needs_export = True
        self.dirty = True
        self.camera_key = None
        self.texture = None
        self.texture_region = None  # the region size the texture was rendered for
        self.view_key = None  # the view at full size, to notice camera moves
        self.needs_full = False  # the texture is a quick half-resolution one
        self.full_seconds = 0.0  # how long the last full-resolution render took
        self.pixels = None  # reused between renders of the same size
        self.mesh_cache = {}  # arrays of unchanged objects, reused by the next export
        self.size = None
        self.size_changed_at = 0.0
        self.error = None
        self.last_update_time = 0.0

    def free(self):
        if self.exported is not None:
            self.exported.close()
            self.exported = None
        self.texture = None

    # -- view_update --

    def update(self, engine, context, depsgraph):
        self.last_update_time = time.perf_counter()
        last_stats["updated_at"] = self.last_update_time
        if context.region is None or context.region_data is None:
            return
        if self.exported is None or self.needs_export:
            self._export(engine, context, depsgraph)
            return
        try:
            rebuild = self._apply_updates(depsgraph)
        except (scene_export.ExportError, capi.IllumError) as e:
            self._set_error(engine, str(e))
            return
        if rebuild:
            self._export(engine, context, depsgraph)

    def _export(self, engine, context, depsgraph):
        if self.exported is not None:
            self.exported.close()
            self.exported = None
        region = context.region
        try:
            cam = camera_export.view_camera_desc(context.region_data, region.width, region.height)
            self.exported = scene_export.export_depsgraph(depsgraph, camera_desc=cam, for_viewport=True,
                                                          mesh_cache=self.mesh_cache)
            self.camera_key = _camera_key(cam)
            self.error = None
        except (scene_export.ExportError, capi.IllumError) as e:
            self._set_error(engine, str(e))
        self.needs_export = False
        self.dirty = True

    def _set_error(self, engine, message):
        if message != self.error:  # once per problem, not on every redraw
            engine.report({"ERROR"}, "Illum: %s" % message)
        self.error = message
        self.dirty = True

    def _apply_updates(self, depsgraph):
        """Sends each update to the kept scene; True when it must be built again
        (after every update was looked at, so each changed object is forgotten)."""
        ex = self.exported
        rebuild = False
        remeshed = set()  # objects whose geometry was sent in this pass
        for update in depsgraph.updates:
            id_ = update.id
            if isinstance(id_, bpy.types.Material):
                if not ex.update_material(id_):
                    rebuild = True
            elif isinstance(id_, bpy.types.Object):
                if id_.type == "LIGHT":
                    if not ex.update_light(id_):
                        rebuild = True
                elif id_.type in scene_export.GEOMETRY_TYPES:
                    if update.is_updated_geometry:
                        scene_export.forget_meshes(self.mesh_cache, object_name=id_.name)
                        if id_.name not in remeshed:
                            remeshed.add(id_.name)
                            if not ex.update_mesh(id_, depsgraph, self.mesh_cache):
                                rebuild = True
                    if update.is_updated_transform and not ex.update_transform(id_):
                        rebuild = True
                    if update.is_updated_shading:
                        # A material assigned that the kept scene does not have.
                        for slot in id_.material_slots:
                            if slot.material is not None and slot.material.name not in ex.material_index:
                                rebuild = True
            elif isinstance(id_, bpy.types.Light):
                for obj in depsgraph.objects:
                    if obj.type == "LIGHT" and obj.data.name == id_.name and not ex.update_light(obj):
                        rebuild = True
            elif isinstance(id_, (bpy.types.Mesh, bpy.types.Curve)):
                # New data: every object using it sends its new geometry.
                scene_export.forget_meshes(self.mesh_cache, data_name=id_.name)
                for obj in depsgraph.objects:
                    if obj.data is None or obj.data.name != id_.name or obj.name in remeshed:
                        continue
                    remeshed.add(obj.name)
                    if not ex.update_mesh(obj, depsgraph, self.mesh_cache):
                        rebuild = True
            elif isinstance(id_, bpy.types.Collection):
                rebuild = True
            elif isinstance(id_, bpy.types.World):
                ex.set_world(id_)
            elif isinstance(id_, bpy.types.Scene):
                ex.scene.set_render_settings(scene_export.render_settings(id_.illum, True))
                ex.set_world(id_.world)
        self.dirty = True
        return rebuild

    # -- view_draw --

    def draw(self, engine, context, depsgraph):
        region = context.region
        if region is None or context.region_data is None:
            return
        size = (region.width, region.height)
        now = time.perf_counter()
        if size != self.size:
            self.size = size
            self.size_changed_at = now
        if self.exported is None:
            return
        if self.texture is not None and size != self.texture_region and now - self.size_changed_at < RESIZE_DEBOUNCE:
            # Still resizing: stretch the last image, look again shortly.
            self._draw_texture(engine, depsgraph.scene, size)
            bpy.app.timers.register(_redraw_later(engine), first_interval=RESIZE_DEBOUNCE)
            return

        t0 = time.perf_counter()
        last_stats["draw_started_at"] = t0
        view_key = _camera_key(camera_export.view_camera_desc(context.region_data, size[0], size[1]))
        if view_key != self.view_key:
            self.view_key = view_key
            self.dirty = True
        refine = (not self.dirty and self.needs_full and self.texture is not None
                  and now - self.last_update_time >= REFINE_AFTER)
        if not (self.dirty or refine or self.texture is None):
            self._draw_texture(engine, depsgraph.scene, size)
            return
        # While full renders are slow, an edit first gets a quick image at half
        # the resolution; the full one follows once the edits pause.
        quick = self.dirty and self.texture is not None and self.full_seconds > QUICK_ABOVE
        width, height = (max(size[0] // 2, 1), max(size[1] // 2, 1)) if quick else size
        cam = camera_export.view_camera_desc(context.region_data, width, height)
        key = _camera_key(cam)
        if key != self.camera_key:
            try:
                self.exported.set_camera(cam)
            except capi.IllumError as e:
                self._set_error(engine, "Camera: %s" % e)
                return
            self.camera_key = key
        try:
            pixels = final_render.render_pixels(self.exported, width, height, out=self.pixels, threaded=False)
            self.pixels = pixels
        except capi.IllumError as e:
            self._set_error(engine, self.exported.name_material_paths(str(e)))
            return
        final_render.to_blender_alpha(pixels, self.exported.background, depsgraph.scene.render.film_transparent)
        t1 = time.perf_counter()
        buffer = gpu.types.Buffer("FLOAT", len(pixels), pixels)
        self.texture = gpu.types.GPUTexture((width, height), format=TEXTURE_FORMAT, data=buffer)
        self.texture_region = size
        self.dirty = False
        self.error = None
        if quick:
            self.needs_full = True
            bpy.app.timers.register(_redraw_later(engine), first_interval=REFINE_AFTER)
        else:
            self.needs_full = False
            self.full_seconds = t1 - t0
        t2 = time.perf_counter()
        last_stats.update(render=t1 - t0, upload=t2 - t1, width=width, height=height, quick=quick)
        self._draw_texture(engine, depsgraph.scene, size)
        done = time.perf_counter()
        # draws counts the images rendered and drawn; drawn_at is when the
        # last one was drawn (the viewport test measures edit -> drawn).
        last_stats.update(draw=done - t2, drawn_at=done, since_update=done - self.last_update_time,
                          draws=last_stats.get("draws", 0) + 1)

    def _draw_texture(self, engine, scene, size):
        gpu.state.blend_set("ALPHA_PREMULT")
        engine.bind_display_space_shader(scene)
        draw_texture_2d(self.texture, (0, 0), size[0], size[1])
        engine.unbind_display_space_shader()
        gpu.state.blend_set("NONE")


def _redraw_later(engine):
    def redraw():
        try:
            engine.tag_redraw()
        except ReferenceError:
            pass
        return None

    return redraw
