"""The per-object shading mode (course §6): Phong per pixel in the material, flat or Gouraud by an
"Ombrage Shading" geometry-nodes modifier appended to the object's own modifiers (never replacing them)."""

import bpy

from .extract import material_variant, ombrage_node, scene_lights, shading_modifier
from .groups import SHADING_MODIFIER, shading_group


def slot_variants(obj):
    """(model, terms, law) of each material slot's Ombrage material, None for other materials."""
    nodes = [ombrage_node(slot.material) for slot in obj.material_slots]
    return [material_variant(n) if n is not None else None for n in nodes]


def shading_tree(obj, mode, scene=None):
    return shading_group(bpy.data.node_groups, obj.name, mode, slot_variants(obj),
                         scene_lights(scene or bpy.context.scene))


def set_shading(obj, mode, scene=None):
    """Set an object's shading mode to "flat", "gouraud" or "phong"."""
    mod = shading_modifier(obj)
    if mode == "phong":
        if mod is not None:
            obj.modifiers.remove(mod)
        return
    if mod is None:
        mod = obj.modifiers.new(SHADING_MODIFIER, "NODES")
    mod.node_group = shading_tree(obj, mode, scene)
    # Last in the stack, so it shades the geometry the other modifiers made.
    while obj.modifiers[-1] != mod:
        obj.modifiers.move(list(obj.modifiers).index(mod), len(obj.modifiers) - 1)

