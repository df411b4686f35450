# SPDX-License-Identifier: MIT
"""The whole export: an evaluated depsgraph into an Illum scene handle.

Objects come from depsgraph.object_instances, so modifiers are applied and
instances (collection instances, particles, geometry-node instances) are
included, each with its own world matrix; an instanced mesh's arrays are
computed once and handed to the library again for every instance. Arrays go
to the library by pointer (illum_add_mesh copies them).

The result keeps the maps from Blender's datablocks to the library's indices,
so the viewport can send edits (a material, a light, a transform) without
exporting again.
"""
import ctypes
import os
import re
import time

import numpy as np

from .. import capi
from . import camera as camera_export
from . import light as light_export
from . import material as material_export
from . import mesh as mesh_export
from . import world as world_export

GEOMETRY_TYPES = {"MESH", "CURVE", "SURFACE", "META", "FONT", "CURVES", "POINTCLOUD"}


class ExportError(Exception):
    """A problem found while exporting, named for the artist (the Blender
    datablock and the field)."""


class Cancelled(Exception):
    pass


# The settings whose property (properties.IllumSceneSettings) and
# IllumRenderSettings field have the same name and value.
SAME_NAMED_SETTINGS = (
    "max_depth", "threads", "area_samples", "radiosity_max_patch_size", "radiosity_tolerance",
    "radiosity_max_iterations", "radiosity_link_error", "radiosity_max_levels", "radiosity_cluster_distance",
    "radiosity_visibility_rays",
)


def render_settings(scene_props, for_viewport):
    s = capi.render_settings()
    s.method = capi.METHODS[scene_props.method]
    s.model = capi.MODELS[scene_props.model]
    s.shading = capi.SHADINGS[scene_props.shading]
    s.local_viewer = 1 if scene_props.local_viewer else 0
    s.two_sided = 1 if scene_props.two_sided else 0
    s.samples = scene_props.preview_samples if for_viewport else scene_props.samples
    s.radiosity_display = capi.RADIOSITY_DISPLAYS[scene_props.radiosity_display]
    for name in SAME_NAMED_SETTINGS:
        setattr(s, name, getattr(scene_props, name))
    return s


_MATERIAL_PATH = re.compile(r"materials\[(\d+)\]")


class ExportedScene:
    """An Illum scene built from a depsgraph, and what maps back to Blender."""

    def __init__(self):
        self.scene = capi.Scene.new()
        self.warnings = []
        self.material_index = {}  # Blender material name (or the default's) -> library index
        self.material_names = []  # library index -> Blender material name
        self.object_meshes = {}  # Blender object name -> [(library mesh index, is_instance)]
        self.mesh_objects = []  # library mesh index -> (Blender object name, mesh arrays)
        self.light_index = {}  # Blender object name -> library light index
        self.light_names = []
        self.camera_desc = None
        self.background = (0.0, 0.0, 0.0)
        self.triangle_count = 0
        self.vertex_count = 0
        self.seconds = 0.0

    def close(self):
        self.scene.close()

    # -- errors named for the artist --

    def name_material_paths(self, message):
        """Replaces 'materials[3]' in a library message by the Blender name."""

        def repl(m):
            i = int(m.group(1))
            if i < len(self.material_names):
                return "material '%s' (%s)" % (self.material_names[i], m.group(0))
            return m.group(0)

        return _MATERIAL_PATH.sub(repl, message)

    # -- materials --

    def material(self, material):
        name = material.name if material is not None else material_export.DEFAULT_NAME
        index = self.material_index.get(name)
        if index is None:
            desc = material_export.export_material(material, self.warnings)
            try:
                index = self.scene.add_material(desc)
            except capi.IllumError as e:
                raise ExportError("Material '%s': %s" % (name, e)) from e
            self.material_index[name] = index
            self.material_names.append(name)
        return index

    def update_material(self, material):
        """Sends a changed material's values; False if it is not in the scene."""
        index = self.material_index.get(material.name)
        if index is None:
            return False
        try:
            self.scene.set_material(index, material_export.export_material(material, self.warnings))
        except capi.IllumError as e:
            raise ExportError("Material '%s': %s" % (material.name, e)) from e
        return True

    # -- lights --

    def add_light(self, obj, matrix, name):
        desc = light_export.light_desc(obj.data, matrix, name, self.warnings)
        try:
            index = self.scene.add_light(desc)
        except capi.IllumError as e:
            raise ExportError("Light '%s': %s" % (name, e)) from e
        self.light_index[name] = index
        self.light_names.append(name)

    def update_light(self, obj):
        index = self.light_index.get(obj.name)
        if index is None:
            return False
        desc = light_export.light_desc(obj.data, obj.matrix_world, obj.name, self.warnings)
        try:
            self.scene.set_light(index, desc)
        except capi.IllumError as e:
            raise ExportError("Light '%s': %s" % (obj.name, e)) from e
        return True

    # -- meshes --

    def _slot_indices(self, slot_materials):
        """The library indices of an object's slot materials (the default
        material for an object without slots)."""
        return np.array([self.material(m) for m in slot_materials] or [self.material(None)], dtype=np.uint32)

    def _mesh_desc(self, name, arrays, slot_materials, matrix):
        """The IllumMeshDesc of one mesh; the returned materials array must
        live until the library call that copies it."""
        materials = self._slot_indices(slot_materials)
        d = capi.mesh_desc()
        d.name = name.encode("utf-8")
        d.world_from_object[:] = camera_export.matrix16(matrix)
        d.positions = capi.float_ptr(arrays.positions)
        d.vertex_count = arrays.vertex_count
        d.triangles = capi.uint32_ptr(arrays.triangles)
        d.triangle_count = arrays.triangle_count
        d.normals = capi.float_ptr(arrays.normals)
        d.materials = capi.uint32_ptr(materials)
        d.material_count = len(materials)
        if arrays.material_indices is not None and len(materials) > 1:
            d.material_indices = capi.uint32_ptr(arrays.material_indices)
        # Per-corner UVs where a material is textured (issue 14; TEX).
        if any(material_export.has_texture(m) for m in slot_materials):
            if arrays.uvs is None:
                self.warnings.append("Object '%s' has no UV map: its textured materials show the image's corner" % name)
                arrays.uvs = np.zeros(arrays.triangle_count * 6, dtype=np.float32)
            d.uvs = capi.float_ptr(arrays.uvs)
        return d, materials

    def add_instances(self, mesh_name, arrays, uses):
        """One shared mesh for `arrays` (illum_add_shared_mesh) and one
        instance of it per use, (name, owner, slot_materials, matrix,
        is_instance), added in one call (illum_add_instances): the library
        keeps the mesh once, however many objects show it (issue 15)."""
        textured = [m for use in uses for m in use[2] if material_export.has_texture(m)]
        d, _materials = self._mesh_desc(mesh_name, arrays, textured[:1] or uses[0][2], uses[0][3])
        try:
            shared = self.scene.add_shared_mesh(d)
        except capi.IllumError as e:
            raise ExportError("Object '%s': %s" % (uses[0][0], self.name_material_paths(str(e)))) from e
        descs = (capi.InstanceDesc * len(uses))()
        keep = []  # the arrays the descs point into, alive until the call
        for desc, (name, _owner, slot_materials, matrix, _is_instance) in zip(descs, uses):
            materials = self._slot_indices(slot_materials)
            keep.append(materials)
            desc.struct_size = ctypes.sizeof(capi.InstanceDesc)
            desc.name = name.encode("utf-8")
            desc.shared_mesh = shared
            desc.world_from_object[:] = camera_export.matrix16(matrix)
            desc.materials = capi.uint32_ptr(materials)
            desc.material_count = len(materials)
        try:
            first = self.scene.add_instances(descs)
        except capi.IllumError as e:
            raise ExportError("Object '%s': %s" % (mesh_name, self.name_material_paths(str(e)))) from e
        for i, (_name, owner, _slots, _matrix, is_instance) in enumerate(uses):
            self.object_meshes.setdefault(owner, []).append((first + i, is_instance))
            self.mesh_objects.append((owner, arrays))
        self.triangle_count += arrays.triangle_count * len(uses)
        self.vertex_count += arrays.vertex_count * len(uses)

    def add_mesh(self, name, owner, arrays, slot_materials, matrix, is_instance):
        d, _materials = self._mesh_desc(name, arrays, slot_materials, matrix)
        try:
            index = self.scene.add_mesh(d)
        except capi.IllumError as e:
            raise ExportError("Object '%s': %s" % (name, self.name_material_paths(str(e)))) from e
        self.object_meshes.setdefault(owner, []).append((index, is_instance))
        self.mesh_objects.append((owner, arrays))
        self.triangle_count += arrays.triangle_count
        self.vertex_count += arrays.vertex_count
        return index

    def update_mesh(self, obj, depsgraph, mesh_cache=None):
        """Sends a (non-instanced) object's new geometry in place of its mesh
        (illum_set_mesh): an edit in edit mode or of a modifier does not
        export the scene again. False if the object is not that simple (not
        in the scene, instanced, or without geometry now), or the library has
        no illum_set_mesh: then the caller exports again."""
        entries = self.object_meshes.get(obj.name)
        if not entries or len(entries) != 1 or entries[0][1]:
            return False
        index = entries[0][0]
        ev = obj.original.evaluated_get(depsgraph)
        mesh, cleanup = _mesh_of(ev)
        if mesh is None:
            return False
        try:
            arrays = mesh_export.mesh_arrays(mesh, len(ev.material_slots))
        finally:
            if cleanup is not None:
                cleanup()
        if arrays is None or arrays.triangle_count == 0:
            return False
        d, _materials = self._mesh_desc(ev.name, arrays, _slot_materials(ev), ev.matrix_world.copy())
        try:
            self.scene.set_mesh(index, d)
        except capi.IllumError as e:
            raise ExportError("Object '%s': %s" % (ev.name, self.name_material_paths(str(e)))) from e
        _owner, old = self.mesh_objects[index]
        self.mesh_objects[index] = (obj.name, arrays)
        self.triangle_count += arrays.triangle_count - old.triangle_count
        self.vertex_count += arrays.vertex_count - old.vertex_count
        if mesh_cache is not None:
            mesh_cache[mesh_key(ev)] = arrays
        return True

    def update_transform(self, obj):
        """Moves a (non-instanced) object's meshes; False if it is not simple."""
        entries = self.object_meshes.get(obj.name)
        if not entries or any(inst for _i, inst in entries):
            return False
        m = camera_export.matrix16(obj.matrix_world)
        for index, _inst in entries:
            self.scene.set_mesh_transform(index, m)
        return True

    # -- camera and world --

    def set_camera(self, desc):
        self.scene.set_camera(desc)
        self.camera_desc = desc

    def set_world(self, world):
        """Sends a Blender world's ambient and background."""
        desc = world_export.world_desc(world)
        try:
            self.scene.set_world(desc)
        except capi.IllumError as e:
            raise ExportError("World: %s" % e) from e
        self.background = tuple(desc.background)


def _slot_materials(obj):
    return [slot.material for slot in obj.material_slots]


def _mesh_of(obj):
    """(mesh, cleanup) for an evaluated object with geometry, or (None, None)."""
    if obj.type == "MESH":
        return obj.data, None
    try:
        mesh = obj.to_mesh()
    except RuntimeError:
        return None, None
    return mesh, obj.to_mesh_clear


def mesh_key(obj):
    """What a mesh's arrays depend on: the evaluated object and its data (the
    data's address too: geometry-node instances are temporary objects that
    share their owner's name) and the number of material slots (material
    indices are clamped to them)."""
    data = obj.data
    return (obj.name, data.name if data is not None else "", obj.type, len(obj.material_slots),
            data.as_pointer() if data is not None else 0)


def _instance_name(inst):
    """A name for an instance: its parent, the instanced object and its persistent id."""
    return "%s/%s#%d" % (inst.parent.name, inst.object.name, inst.persistent_id[0])


def forget_meshes(mesh_cache, object_name=None, data_name=None):
    """Drops the cached arrays of an object (or of a mesh datablock) that changed."""
    for key in [k for k in mesh_cache if k[0] == object_name or k[1] == data_name]:
        del mesh_cache[key]


def export_depsgraph(depsgraph, camera_desc=None, for_viewport=False, test_break=None, mesh_cache=None):
    """Exports the evaluated scene. camera_desc None: the scene camera at the
    render resolution. mesh_cache: a dict kept between exports (the
    viewport's) whose arrays are reused for objects that did not change; the
    caller drops changed objects with forget_meshes. Raises ExportError (with
    the datablock's name), capi.IllumError, or Cancelled when test_break()
    returns True."""
    start = time.perf_counter()
    bscene = depsgraph.scene
    out = ExportedScene()
    try:
        out.scene.set_render_settings(render_settings(bscene.illum, for_viewport))
        if camera_desc is None:
            cam = bscene.camera
            if cam is None:
                raise ExportError("The scene has no camera: add one, or set Scene > Camera")
            cam_eval = cam.evaluated_get(depsgraph)
            width, height = camera_export.resolution(bscene.render)
            camera_desc = camera_export.camera_desc(cam_eval, width, height, out.warnings)
        try:
            out.set_camera(camera_desc)
        except capi.IllumError as e:
            raise ExportError("Camera: %s" % e) from e
        out.set_world(bscene.world)

        cache = {} if mesh_cache is None else mesh_cache
        uses = {}  # mesh key -> the objects that show it, in depsgraph order
        used = set()
        count = 0
        for inst in depsgraph.object_instances:
            count += 1
            if test_break is not None and count % 64 == 1 and test_break():
                raise Cancelled()
            obj = inst.object
            if obj.type == "LIGHT":
                name = _instance_name(inst) if inst.is_instance else obj.name
                out.add_light(obj, inst.matrix_world.copy(), name)
                continue
            if obj.type not in GEOMETRY_TYPES:
                continue
            key = mesh_key(obj)
            used.add(key)
            if key not in cache:
                mesh, cleanup = _mesh_of(obj)
                if mesh is None:
                    cache[key] = None
                else:
                    try:
                        cache[key] = mesh_export.mesh_arrays(mesh, len(obj.material_slots))
                    finally:
                        if cleanup is not None:
                            cleanup()
            arrays = cache[key]
            if arrays is None:
                continue
            if inst.is_instance:
                name = _instance_name(inst)
                owner = inst.parent.original.name
            else:
                name, owner = obj.name, obj.name
            uses.setdefault(key, []).append((name, owner, _slot_materials(obj), inst.matrix_world.copy(),
                                             inst.is_instance))
        _add_meshes(out, cache, uses)
        for key in [k for k in cache if k not in used]:
            del cache[key]  # objects no longer in the scene
    except BaseException:
        out.close()
        raise
    out.seconds = time.perf_counter() - start
    return out


def _add_meshes(out, cache, uses):
    """Each mesh once: a mesh shown by one object is that object's own; one
    shown by several (collection instances, particles, Geometry Nodes
    instances) is a shared mesh with an instance per object."""
    for k, (key, objects) in enumerate(uses.items()):
        arrays = cache[key]
        if len(objects) == 1:
            out.add_mesh(objects[0][0], objects[0][1], arrays, objects[0][2], objects[0][3], objects[0][4])
        else:
            out.add_instances("%s/%s#%d" % (key[0], key[1], k), arrays, objects)


def save_scene_file(depsgraph, path, binary_buffers=True):
    """Writes the evaluated scene as an Illum scene file (illum_save_scene)."""
    # Packed and generated images are written beside the scene file (TEX).
    with material_export.image_folder(os.path.dirname(os.path.abspath(path))):
        exported = export_depsgraph(depsgraph)
    try:
        exported.scene.save(path, binary_buffers)
        return exported.warnings
    finally:
        exported.close()
