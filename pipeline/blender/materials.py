"""Ombrage materials: a material whose surface is one Ombrage group node (`groups.material_group`),
whose inputs hold the material's values. Changing the model swaps the node's group and keeps them."""

import bpy
import numpy as np

from ..models import MODEL_TERMS
from ..scene import Material
from .extract import (casts_shadows, material_from_blender, material_values, material_variant, ombrage_node,
                      scene_lights)
from . import textures
from .groups import MATERIAL_INPUTS, NORMAL_INPUT, material_group, tilts

NODE_NAME = "Ombrage"


def _default_law(model):
    return "phong" if model == "phong" else "blinn_phong"


def set_values(node, material):
    """Write a scene.Material's values into an Ombrage group node's inputs."""
    for field, label, kind, *_ in MATERIAL_INPUTS:
        value = getattr(material, field)
        node.inputs[label].default_value = (*np.asarray(value, float)[:3], 1.0) if kind == "NodeSocketColor" else float(value)


def attach(material, model="blinn_phong", terms=None, law=None, scene=None):
    """Give `material` an Ombrage node feeding its output (other nodes are kept, just unlinked
    from the output); returns the node."""
    if bpy.app.version < (5, 0, 0):  # always on from 5.0
        material.use_nodes = True
    tree = material.node_tree
    node = ombrage_node(material)
    if node is None:
        node = tree.nodes.new("ShaderNodeGroup")
        node.name = node.label = NODE_NAME
        node.width = 220
    set_model(node, model, terms, law, scene)
    output = next((n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial" and n.is_active_output), None)
    output = output or tree.nodes.new("ShaderNodeOutputMaterial")
    node.location = (output.location.x - 300, output.location.y)
    tree.links.new(node.outputs["Shader"], output.inputs["Surface"])
    return node


def set_model(node, model, terms=None, law=None, scene=None):
    """Switch an Ombrage node to a model (and term switches / specular law), keeping its values."""
    terms = terms if terms is not None else MODEL_TERMS[model]
    law = law or _default_law(model)
    kept = material_values(node) if node.node_tree is not None else None
    variant = tilts(node) if NORMAL_INPUT in node.inputs else {}
    scene = scene or bpy.context.scene
    node.node_tree = material_group(bpy.data.node_groups, model, terms, law, scene_lights(scene),
                                    cast_shadows=casts_shadows(scene), **variant)
    if kept is not None:
        set_values(node, Material(**kept))


def set_terms(node, **switches):
    """Turn individual terms (emission, ambient, diffuse, specular) on or off."""
    model, terms, law = material_variant(node)
    set_model(node, model, terms.__class__(**{**terms.__dict__, **switches}), law)


def new_material(material, scene=None):
    """A new Blender material from a scene.Material."""
    bmat = bpy.data.materials.new(material.name)
    node = attach(bmat, material.model, material.terms, material.law, scene)
    set_values(node, material)
    for kind, texture_map in material.textures.items():
        if kind != "displacement":  # a modifier on the object (`displace.add_displacement`)
            textures.attach_map(bmat, node, kind, texture_map)
    if {"normal", "bump"} & set(material.textures):  # the variant of the group that tilts N
        set_model(node, material.model, material.terms, material.law, scene)
    bmat.diffuse_color = (*np.asarray(material.diffuse, float), material.alpha)
    return bmat


def _principled_values(node):
    """Course values from a Principled BSDF: base colour -> p_d (and p_a), specular/roughness ->
    p_s / n with n = 2/α² − 2 (α = roughness², the Beckmann / Phong correspondence), alpha -> t."""
    base = np.array(node.inputs["Base Color"].default_value[:3])
    specular = node.inputs["Specular IOR Level"].default_value if "Specular IOR Level" in node.inputs else 0.5
    alpha = max(node.inputs["Roughness"].default_value ** 2, 1e-3)
    return Material(ambient=base, diffuse=base, specular=np.full(3, specular), shininess=min(2 / alpha ** 2 - 2, 10000.0),
                    emission=np.array(node.inputs["Emission Color"].default_value[:3]) * node.inputs["Emission Strength"].default_value,
                    alpha=node.inputs["Alpha"].default_value)


def convert(material, model="blinn_phong", scene=None):
    """Make an existing material an Ombrage material, its values taken from its Principled BSDF
    (if any) or its viewport colour; its own nodes stay in the tree."""
    principled = None
    if material.node_tree is not None:
        principled = next((n for n in material.node_tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled"), None)
    values = _principled_values(principled) if principled is not None else material_from_blender(material)
    node = attach(material, model, scene=scene)
    set_values(node, values)
    return node
