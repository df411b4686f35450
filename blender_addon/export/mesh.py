# SPDX-License-Identifier: MIT
"""Meshes: an evaluated Blender mesh (modifiers applied) as flat numpy
arrays for illum_add_mesh, without a per-vertex Python loop.

Blender stores a normal per corner (loop): the split normals, which keep a
flat-shaded face's face normal and honour sharp edges, auto smooth and
custom normals. Illum takes one normal per vertex, so a corner whose normal
equals its vertex's normal (to 1e-5, which absorbs the summation-order
differences between Blender's vertex and corner normals) uses the vertex; the
other corners (flat faces, sharp edges) each become a vertex of their own with
their own normal. A fully smooth mesh therefore exports with exactly its own
vertex count; a fully flat one with one vertex per corner.
"""
import numpy as np

# Largest per-component difference at which a corner normal counts as its vertex's.
_SAME_NORMAL = 1e-5


class MeshArrays:
    """positions (float32, 3 per vertex), normals (float32, 3 per vertex),
    triangles (uint32, 3 per triangle), material_indices (uint32, 1 per
    triangle, into the object's material slots), slot_count (>= 1)."""

    __slots__ = ("positions", "normals", "triangles", "material_indices", "slot_count")

    def __init__(self, positions, normals, triangles, material_indices, slot_count):
        self.positions = positions
        self.normals = normals
        self.triangles = triangles
        self.material_indices = material_indices
        self.slot_count = slot_count

    @property
    def vertex_count(self):
        return len(self.positions) // 3

    @property
    def triangle_count(self):
        return len(self.triangles) // 3


def _corner_normals(mesh, loop_count):
    out = np.empty(loop_count * 3, dtype=np.float32)
    if hasattr(mesh, "corner_normals"):  # Blender 4.1+
        mesh.corner_normals.foreach_get("vector", out)
    else:  # Blender 3.4 - 4.0
        mesh.calc_normals_split()
        mesh.loops.foreach_get("normal", out)
    return out.reshape(-1, 3)


def _vertex_normals(mesh, vertex_count):
    out = np.empty(vertex_count * 3, dtype=np.float32)
    if hasattr(mesh, "vertex_normals"):  # Blender 3.5+
        mesh.vertex_normals.foreach_get("vector", out)
    else:
        mesh.vertices.foreach_get("normal", out)
    return out.reshape(-1, 3)


def mesh_arrays(mesh, slot_count):
    """The arrays of an evaluated mesh; None when it has no triangles."""
    mesh.calc_loop_triangles()
    nt = len(mesh.loop_triangles)
    nv = len(mesh.vertices)
    nl = len(mesh.loops)
    if nt == 0 or nv == 0:
        return None

    co = np.empty(nv * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    tri_loops = np.empty(nt * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("loops", tri_loops)
    mat_index = np.empty(nt, dtype=np.int32)
    mesh.loop_triangles.foreach_get("material_index", mat_index)
    loop_vertex = np.empty(nl, dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", loop_vertex)

    lnor = _corner_normals(mesh, nl)
    vnor = _vertex_normals(mesh, nv)

    # Corners whose normal is not their vertex's get a vertex of their own.
    differs = np.abs(lnor - vnor[loop_vertex]).max(axis=1) > _SAME_NORMAL
    split = np.flatnonzero(differs)
    if split.size == 0:
        positions = co
        normals = vnor.reshape(-1)
        corner_to_vertex = loop_vertex
    else:
        corner_to_vertex = loop_vertex.copy()
        corner_to_vertex[split] = nv + np.arange(split.size, dtype=np.int32)
        positions = np.concatenate((co, co.reshape(-1, 3)[loop_vertex[split]].reshape(-1)))
        normals = np.concatenate((vnor.reshape(-1), lnor[split].reshape(-1)))

    triangles = corner_to_vertex[tri_loops].view(np.uint32)
    slots = max(int(slot_count), 1)
    np.clip(mat_index, 0, slots - 1, out=mat_index)
    return MeshArrays(
        np.ascontiguousarray(positions, dtype=np.float32),
        np.ascontiguousarray(normals, dtype=np.float32),
        np.ascontiguousarray(triangles),
        mat_index.view(np.uint32),
        slots,
    )
