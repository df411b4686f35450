# SPDX-License-Identifier: MIT
"""Instances that are not collection instances (test_export.py has those):
a hair particle system showing an object, and a Geometry Nodes Instance on
Points, each reach the scene file as one shared mesh and an instance of it
per particle or point, placed where Blender's depsgraph places them.
Run by ctest inside Blender (see CMakeLists.txt)."""
import os
import sys
import unittest

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
OUT = T.out_dir("instances")


def base_scene():
    """A camera, a lamp and an ico sphere (80 triangles) far below, to be instanced."""
    T.clear_scene()
    bpy.ops.object.camera_add(location=(0.0, -8.0, 6.0), rotation=(0.9, 0.0, 0.0))
    bpy.context.scene.camera = bpy.context.active_object
    T.add_light("Lamp", "POINT", (2.0, -3.0, 5.0), (1.0, 1.0, 1.0), 500.0)
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2, radius=0.2, location=(0.0, 0.0, -20.0))
    ico = bpy.context.active_object
    ico.name = "Pebble"
    ico.data.materials.append(T.principled("Stone", (0.5, 0.5, 0.45)))
    return ico


def depsgraph_instance_positions(parent_name):
    """Where Blender's depsgraph puts the instances that object `parent_name` makes."""
    dg = bpy.context.evaluated_depsgraph_get()
    return sorted(tuple(round(v, 4) for v in inst.matrix_world.translation)
                  for inst in dg.object_instances if inst.is_instance and inst.parent.name == parent_name)


def index_count(array):
    """Numbers in a scene-file array: inline, or a binary buffer's count."""
    return array["count"] if isinstance(array, dict) else len(array)


def shared_instances(doc, triangles, parent):
    """The shared meshes with `triangles` triangles and the objects `parent` makes
    that are instances of them (the instanced object itself shows the mesh too)."""
    meshes = [m["name"] for m in doc.get("meshes", []) if index_count(m["triangles"]) == 3 * triangles]
    return meshes, [o for o in doc["objects"] if o.get("instance_of") in meshes and o["name"].startswith(parent + "/")]


class NonCollectionInstances(unittest.TestCase):
    def check(self, doc, parent, expected_count):
        positions = depsgraph_instance_positions(parent)
        self.assertEqual(len(positions), expected_count)
        meshes, instances = shared_instances(doc, 80, parent)
        # One shared mesh for all of them, written once.
        self.assertEqual(len(meshes), 1, [m["name"] for m in doc.get("meshes", [])])
        self.assertEqual(len(instances), expected_count)
        self.assertTrue(all("mesh" not in o and o["material"] == "Stone" for o in instances))
        placed = sorted(tuple(round(o["transform"][r][3], 4) for r in range(3)) for o in instances)
        self.assertEqual(placed, positions)

    def test_hair_particles_showing_an_object(self):
        ico = base_scene()
        bpy.ops.mesh.primitive_plane_add(size=4.0)
        ground = bpy.context.active_object
        system = ground.modifiers.new("Scatter", "PARTICLE_SYSTEM").particle_system
        settings = system.settings
        settings.type = "HAIR"
        settings.count = 25
        settings.hair_length = 0.3
        settings.render_type = "OBJECT"
        settings.instance_object = ico
        ground.show_instancer_for_render = ground.show_instancer_for_viewport = True
        self.check(T.export_json(OUT, "particles"), ground.name, 25)

    def test_geometry_nodes_instance_on_points(self):
        ico = base_scene()
        bpy.ops.mesh.primitive_grid_add(x_subdivisions=4, y_subdivisions=3, size=4.0)
        grid = bpy.context.active_object
        tree = bpy.data.node_groups.new("Scatter", "GeometryNodeTree")
        tree.inputs.new("NodeSocketGeometry", "Geometry")
        tree.outputs.new("NodeSocketGeometry", "Geometry")
        group_in = tree.nodes.new("NodeGroupInput")
        group_out = tree.nodes.new("NodeGroupOutput")
        on_points = tree.nodes.new("GeometryNodeInstanceOnPoints")
        info = tree.nodes.new("GeometryNodeObjectInfo")
        info.inputs["Object"].default_value = ico
        tree.links.new(group_in.outputs[0], on_points.inputs["Points"])
        tree.links.new(info.outputs["Geometry"], on_points.inputs["Instance"])
        tree.links.new(on_points.outputs["Instances"], group_out.inputs[0])
        grid.modifiers.new("Scatter", "NODES").node_group = tree
        self.check(T.export_json(OUT, "geometry_nodes"), grid.name, len(grid.data.vertices))


if __name__ == "__main__":
    T.run([NonCollectionInstances])
