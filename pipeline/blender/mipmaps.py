"""MIP levels in Blender (course §9.5): a map's pyramid as packed images, read through a group
that weighs the levels as the NumPy sampler does, at a level of detail set by a slider or from
the view distance and the texel density. Shader nodes have no screen-space derivatives, so this
automatic λ ignores the surface's tilt."""

import bpy

from ..texture import Texture
from ..texture.sample import LEVEL_COLORS, level_weight
from .nodeops import NodeOps, get_or_create, is_socket
from .textures import IMAGE_PREFIX, LIGHT_MAP_INPUTS, MAP_LABELS, lookup, blender_image, read_map, sampler_code


def level_images(texture):
    """The texture's MIP levels (the NumPy pyramid, `mipmap.pyramid`) as packed Blender images."""
    return [blender_image(texture)] + [blender_image(Texture(level, name=f"{texture.name} · L{k}"))
                                       for k, level in enumerate(texture.levels[1:], 1)]


def mip_texture_group(node_groups, images, sampler, show_levels=False):
    """Shader group "Ombrage MIP Texture · …": UV and the level of detail λ in, OpenGL's lookup out —
    the mag filter on level 0 for λ ≤ 0, else the min filter over the levels `level_weight` picks.
    With `show_levels`, each level's LEVEL_COLORS instead of its texels (the level view)."""
    n = len(images)

    def build(tree):
        o = NodeOps(tree, node_groups, None)
        given = o.node("NodeGroupInput", column=0).outputs
        split = o.node("ShaderNodeSeparateXYZ", [(0, given["UV"])]).outputs
        lam = given["Level"]
        minified = o.greater(lam, 0.0)

        def read(k, linear):
            if show_levels:
                return tuple(float(c) for c in LEVEL_COLORS[min(k, len(LEVEL_COLORS) - 1)])
            return lookup(o, images[k], split[0], split[1], linear, sampler)

        color = o.scale(read(0, sampler.mag_filter == "linear"), o.sub(1.0, minified))
        linear = sampler.min_filter.startswith("linear")
        for k in range(n):
            weight = level_weight(o, lam, k, n, sampler.min_filter)
            if not is_socket(weight) and weight == 0.0:
                continue
            color = o.vadd(color, o.scale(read(k, linear), o.mul(weight, minified)))
        o.node("NodeGroupOutput", [(0, color)]).is_active_output = True

    code = f"{sampler_code(sampler)}/{sampler.min_filter}" + ("/levels" if show_levels else "")
    name = f"Ombrage MIP Texture · {images[0].name[len(IMAGE_PREFIX):]} · {code}"
    sockets = [("UV", "INPUT", "NodeSocketVector", {}), ("Level", "INPUT", "NodeSocketFloat", {}),
               ("Color", "OUTPUT", "NodeSocketColor", {})]
    tree = get_or_create(node_groups, name, "ShaderNodeTree", repr(([i.name for i in images], code)), sockets, build)
    tree["ombrage_image"], tree["ombrage_sampler"], tree["ombrage_show_levels"] = images[0].name, code, show_levels
    return tree


def auto_level_group(node_groups):
    """Shader group "Ombrage MIP Level": λ = log2(texels per unit × the size of a pixel at the
    shading point) + bias, the pixel's size being view distance × pixel angle (perspective) or the
    pixel's width (orthographic), from the camera the sync writes. This ignores the surface's
    tilt, which the NumPy engine's derivatives include."""

    def build(tree):
        o = NodeOps(tree, node_groups, None)
        given = o.node("NodeGroupInput", column=0).outputs
        distance = o.node("ShaderNodeCameraData", column=0).outputs["View Distance"]
        size = o.add(o.mul(distance, o.param("camera", "pixel_angle", 0.0)), o.param("camera", "pixel_size", 0.0))
        rho = o.mul(given["Texels per Unit"], size)
        lam = o.node("ShaderNodeMath", [(0, rho), (1, 2.0)], operation="LOGARITHM").outputs[0]
        o.node("NodeGroupOutput", [(0, o.add(lam, given["Bias"]))]).is_active_output = True

    sockets = [("Texels per Unit", "INPUT", "NodeSocketFloat", {}), ("Bias", "INPUT", "NodeSocketFloat", {}),
               ("Level", "OUTPUT", "NodeSocketFloat", {})]
    return get_or_create(node_groups, "Ombrage MIP Level", "ShaderNodeTree", "", sockets, build)


def use_mip_levels(material, kind, level=None, texels_per_unit=None, show_levels=False):
    """Switch a material's `kind` map to its MIP levels, at a fixed λ (`level`, a slider) or
    automatically (`texels_per_unit` of the object's UV map), tinted by level if `show_levels`;
    returns the level node."""
    node = next(n for n in material.node_tree.nodes if n.bl_idname == "ShaderNodeGroup" and n.node_tree is not None
                and "ombrage_model" in n.node_tree)
    labels = LIGHT_MAP_INPUTS.values() if kind == "light" else [MAP_LABELS[kind]]
    source = next(node.inputs[label] for label in labels if node.inputs[label].is_linked).links[0].from_node
    texture_map = read_map(node, kind, {})
    tree = material.node_tree
    uv_link = source.inputs["UV"].links[0].from_socket
    targets = [link.to_socket for link in source.outputs["Color"].links]
    source.node_tree = mip_texture_group(bpy.data.node_groups, level_images(texture_map.texture), texture_map.sampler,
                                         show_levels)
    tree.links.new(uv_link, source.inputs["UV"])  # a new group drops the node's links: restore them
    for socket in targets:
        tree.links.new(source.outputs["Color"], socket)
    if level is not None:
        level_node = tree.nodes.new("ShaderNodeValue")
        level_node.label = "MIP Level"
        level_node.outputs[0].default_value = level
    else:
        level_node = tree.nodes.new("ShaderNodeGroup")
        level_node.node_tree = auto_level_group(bpy.data.node_groups)
        level_node.inputs["Texels per Unit"].default_value = texels_per_unit
        level_node.inputs["Bias"].default_value = texture_map.sampler.lod_bias
    level_node.location = (source.location.x - 200, source.location.y - 160)
    tree.links.new(level_node.outputs[0], source.inputs["Level"])
    return level_node
