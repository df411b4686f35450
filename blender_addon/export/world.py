# SPDX-License-Identifier: MIT
"""The world: its colour as Illum's ambient Ia and background.

With "From World Colour" (the default) both are the world's colour: the
Background node's Color times Strength when the world uses nodes, otherwise
World.color; clamped to [0,1]. Otherwise the world's Illum ambient and
background colours are used as set. No world: both black.
"""
from .. import capi


def world_color(world):
    if world is None:
        return (0.0, 0.0, 0.0)
    color, strength = tuple(world.color), 1.0
    if world.use_nodes and world.node_tree is not None:
        for node in world.node_tree.nodes:
            if node.type == "BACKGROUND":
                color = tuple(node.inputs["Color"].default_value[:3])
                strength = float(node.inputs["Strength"].default_value)
                break
    return tuple(min(max(c * strength, 0.0), 1.0) for c in color[:3])


def world_desc(world):
    d = capi.world_desc()
    if world is None:
        return d
    p = world.illum
    if p.use_world_color:
        c = world_color(world)
        d.ambient[:] = c
        d.background[:] = c
    else:
        d.ambient[:] = tuple(p.ambient)
        d.background[:] = tuple(p.background)
    return d
