# SPDX-License-Identifier: MIT
"""Meshes: an evaluated Blender mesh (modifiers applied) as flat numpy
arrays for illum_add_mesh, without a per-vertex Python loop.

Blender's normals live per corner (loop): a smooth face's corners take the
vertex normal, a flat face's corners its face normal, and sharp edges, auto
smooth and custom normals give corners normals of their own. Illum takes one
normal per vertex, so every corner whose normal is not its vertex's becomes a
vertex of its own. Three cases, from cheapest to dearest:

  * every face smooth, no corner normals (Blender's "POINT" normals domain):
    the mesh's vertices and vertex normals as they are;
  * faces smooth or flat, no auto smooth or custom normals: each corner of a
    flat face becomes a vertex with the face's normal;
  * otherwise (auto smooth, sharp edges, custom normals): Blender's split
    normals; a corner whose normal equals its vertex's (to 1e-5, which absorbs
    the summation-order differences between the two) keeps the vertex, the
    others become vertices of their own.

UV coordinates are Illum's per corner, as Blender's are per loop: each
triangle's three loops' coordinates from the mesh's active render UV map,
so seams need no split vertices.

Index arrays are read as uint32: that is the storage type of Blender's
loop and triangle indices, and foreach_get copies matching types in bulk.
"""
import numpy as np

# Largest per-component difference at which a corner normal counts as its vertex's.
_SAME_NORMAL = 1e-5


class MeshArrays:
    """positions (float32, 3 per vertex), normals (float32, 3 per vertex),
    triangles (uint32, 3 per triangle), material_indices (uint32, 1 per
    triangle, into the object's material slots; None with one slot),
    slot_count (>= 1), uvs (float32, u and v of each triangle's three
    corners; None without a UV map)."""

    __slots__ = ("positions", "normals", "triangles", "material_indices", "slot_count", "uvs")

    def __init__(self, positions, normals, triangles, material_indices, slot_count, uvs=None):
        self.positions = positions
        self.normals = normals
        self.triangles = triangles
        self.material_indices = material_indices
        self.slot_count = slot_count
        self.uvs = uvs

    @property
    def vertex_count(self):
        return len(self.positions) // 3

    @property
    def triangle_count(self):
        return len(self.triangles) // 3


def _get(collection, attr, count, dtype):
    out = np.empty(count, dtype=dtype)
    collection.foreach_get(attr, out)
    return out


def _vertex_normals(mesh, vertex_count):
    if hasattr(mesh, "vertex_normals"):  # Blender 3.5+
        return _get(mesh.vertex_normals, "vector", vertex_count * 3, np.float32)
    return _get(mesh.vertices, "normal", vertex_count * 3, np.float32)


def _corner_normals(mesh, loop_count):
    if hasattr(mesh, "corner_normals"):  # Blender 4.1+
        return _get(mesh.corner_normals, "vector", loop_count * 3, np.float32)
    mesh.calc_normals_split()  # Blender 3.4 - 4.0
    return _get(mesh.loops, "normal", loop_count * 3, np.float32)


def normals_case(mesh, face_count):
    """('POINT' | 'FACE' | 'CORNER', per-face smooth flags or None): POINT
    when every face is smooth and nothing is per corner, FACE when faces are
    smooth or flat and nothing is per corner, CORNER otherwise."""
    domain = getattr(mesh, "normals_domain", None)  # Blender 4.1+
    if domain is not None:
        return domain, None
    if mesh.use_auto_smooth or mesh.has_custom_normals:
        return "CORNER", None
    smooth = _get(mesh.polygons, "use_smooth", face_count, bool)
    return ("POINT" if smooth.all() else "FACE"), smooth


def corner_uvs(mesh, loop_count, tri_loops):
    """u, v per triangle corner from the active render UV map (float32,
    6 per triangle), or None when the mesh has no UV map."""
    layers = mesh.uv_layers
    if len(layers) == 0:
        return None
    layer = next((layer for layer in layers if layer.active_render), None) or layers.active or layers[0]
    uv = _get(layer.data, "uv", loop_count * 2, np.float32).reshape(-1, 2)
    return np.ascontiguousarray(uv[tri_loops].reshape(-1))


def mesh_arrays(mesh, slot_count):
    """The arrays of an evaluated mesh; None when it has no triangles."""
    arrays = _geometry_arrays(mesh, slot_count)
    if arrays is not None:
        nt = len(mesh.loop_triangles)
        tri_loops = _get(mesh.loop_triangles, "loops", nt * 3, np.uint32)
        arrays.uvs = corner_uvs(mesh, len(mesh.loops), tri_loops)
    return arrays


def _geometry_arrays(mesh, slot_count):
    mesh.calc_loop_triangles()
    nt = len(mesh.loop_triangles)
    nv = len(mesh.vertices)
    nl = len(mesh.loops)
    nf = len(mesh.polygons)
    if nt == 0 or nv == 0:
        return None
    slots = max(int(slot_count), 1)
    material_indices = None
    if slots > 1:
        material_indices = _get(mesh.loop_triangles, "material_index", nt, np.uint32)
        np.minimum(material_indices, slots - 1, out=material_indices)

    co = _get(mesh.vertices, "co", nv * 3, np.float32)
    case, smooth = normals_case(mesh, nf)
    if case == "POINT":
        triangles = _get(mesh.loop_triangles, "vertices", nt * 3, np.uint32)
        return MeshArrays(co, _vertex_normals(mesh, nv), triangles, material_indices, slots)

    tri_loops = _get(mesh.loop_triangles, "loops", nt * 3, np.uint32)
    loop_vertex = _get(mesh.loops, "vertex_index", nl, np.uint32)
    if case == "FACE" and smooth is None:
        smooth = _get(mesh.polygons, "use_smooth", nf, bool)
    if case == "FACE" and not smooth.any():
        # All flat: every corner is a vertex with its face's normal, and the
        # corners are the vertices (no original vertex is left unused).
        face_normal = _get(mesh.polygons, "normal", nf * 3, np.float32).reshape(-1, 3)
        loop_total = _get(mesh.polygons, "loop_total", nf, np.uint32)
        loop_face = np.repeat(np.arange(nf, dtype=np.uint32), loop_total)
        positions = co.reshape(-1, 3)[loop_vertex].reshape(-1)
        return MeshArrays(positions, face_normal[loop_face].reshape(-1), tri_loops, material_indices, slots)

    vnor = _vertex_normals(mesh, nv)
    if case == "FACE":
        tri_face = _get(mesh.loop_triangles, "polygon_index", nt, np.uint32)
        face_normal = _get(mesh.polygons, "normal", nf * 3, np.float32).reshape(-1, 3)
        flat_tri = ~smooth[tri_face]
        split_mask = np.zeros(nl, dtype=bool)
        split_mask[tri_loops.reshape(-1, 3)[flat_tri].reshape(-1)] = True
        split = np.flatnonzero(split_mask)
        loop_face = np.empty(nl, dtype=np.uint32)
        loop_face[tri_loops] = np.repeat(tri_face, 3)
        split_normals = face_normal[loop_face[split]]
    else:
        lnor = _corner_normals(mesh, nl).reshape(-1, 3)
        differs = np.abs(lnor - vnor.reshape(-1, 3)[loop_vertex]).max(axis=1) > _SAME_NORMAL
        split = np.flatnonzero(differs)
        split_normals = lnor[split]

    if split.size == 0:
        return MeshArrays(co, vnor, loop_vertex[tri_loops], material_indices, slots)
    if split.size == nl:
        positions = co.reshape(-1, 3)[loop_vertex].reshape(-1)
        return MeshArrays(positions, np.ascontiguousarray(split_normals.reshape(-1)), tri_loops,
                          material_indices, slots)
    corner_to_vertex = loop_vertex.copy()
    corner_to_vertex[split] = np.arange(nv, nv + split.size, dtype=np.uint32)
    positions = np.concatenate((co, co.reshape(-1, 3)[loop_vertex[split]].reshape(-1)))
    normals = np.concatenate((vnor, split_normals.reshape(-1)))
    return MeshArrays(positions, normals, corner_to_vertex[tri_loops], material_indices, slots)
