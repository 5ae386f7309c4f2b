"""Texture maps in Blender: the texture as a packed float image, and an "Ombrage Texture" node
group per image and sampler that reads it as OpenGL does at level 0.

The group computes the texels of a NEAREST or LINEAR lookup with the wrap formulas of
`pipeline.texture.wrap` (emitted as nodes, per axis), reads each with a Closest-interpolated Image
Texture node at the texel's centre (EXTEND, so nothing wraps twice) and blends them with the
bilinear weights: Cycles and EEVEE then agree with the NumPy sampler texel for texel, whatever the
wrap mode of each axis. Blender has no screen-space derivatives in shader nodes, so the group
samples level 0 (magnification); minified textures differ from the NumPy engine's MIP-mapping.
"""

import dataclasses
import json

import bpy
import numpy as np

from ..scene import TextureMap
from ..texture import Sampler, Texture
from ..texture.maps import coverage
from ..texture.sample import level_weight
from ..texture.wrap import taps
from .groups import ENVIRONMENT_INPUT, LIGHT_MAP_INPUTS, MAP_INPUTS, reflection_uv_group
from .nodeops import NodeOps, get_or_create, is_socket

IMAGE_PREFIX = "Ombrage · "
MAP_LABELS = {**{kind: label for kind, (label, _) in MAP_INPUTS.items()}, "environment": ENVIRONMENT_INPUT,
              "light": LIGHT_MAP_INPUTS["multiply"]}


def _label(kind, texture_map):
    return LIGHT_MAP_INPUTS[texture_map.blend] if kind == "light" else MAP_LABELS[kind]


def blender_image(texture):
    """A packed float image of the texture's texels (level 0), created once per texture name."""
    name = IMAGE_PREFIX + texture.name
    h, w, c = texture.pixels.shape
    image = bpy.data.images.get(name)
    if image is None or tuple(image.size) != (w, h):
        image = bpy.data.images.new(name, w, h, alpha=True, float_buffer=True)
    rgba = np.ones((h, w, 4), np.float32)
    rgba[..., :3] = texture.pixels[..., :3] if c >= 3 else texture.pixels[..., :1]
    if c == 4:
        rgba[..., 3] = texture.pixels[..., 3]
    image.colorspace_settings.name = "Non-Color"  # texels are the values the course multiplies
    image.pixels.foreach_set(rgba.ravel())  # Blender's rows, like the texture's, start at the bottom
    image.pack()
    image["ombrage_texture"] = texture.name
    return image


def sampler_code(sampler):
    return f"{sampler.wrap_s}/{sampler.wrap_t}/{sampler.mag_filter}"


def attach_map(material, node, kind, texture_map):
    """Feed a texture map into the Ombrage node's input for `kind` (MAP_LABELS), through its UVs (or, for an
    environment map, the mirror direction)."""
    if kind not in MAP_LABELS:
        raise ValueError(f"material '{material.name}': textures.{kind}: not available in Blender yet "
                         f"(Blender materials take {', '.join(MAP_LABELS)} maps)")
    tree = material.node_tree
    group = tree.nodes.new("ShaderNodeGroup")
    group.node_tree = texture_group(bpy.data.node_groups, blender_image(texture_map.texture), texture_map.sampler)
    group["ombrage_sampler"] = json.dumps(dataclasses.asdict(texture_map.sampler))  # min filter, bias: for NumPy
    group.location = (node.location.x - 260, node.location.y - 200 * (1 + list(MAP_LABELS).index(kind)))
    if kind == "environment":  # read in the mirror direction, not at the mesh's UVs
        uv = tree.nodes.new("ShaderNodeGroup")
        uv.node_tree = reflection_uv_group(bpy.data.node_groups)
    else:
        uv = tree.nodes.new("ShaderNodeUVMap")
        uv.uv_map = "UVMap"
    uv.location = (group.location.x - 200, group.location.y)
    tree.links.new(uv.outputs["UV"], group.inputs["UV"])
    tree.links.new(group.outputs["Color"], node.inputs[_label(kind, texture_map)])


def read_map(node, kind, cache):
    """The TextureMap linked into an Ombrage node's input for `kind`, or None."""
    labels = LIGHT_MAP_INPUTS if kind == "light" else {None: MAP_LABELS[kind]}
    linked = [(blend, node.inputs[label]) for blend, label in labels.items() if node.inputs[label].is_linked]
    if not linked:
        return None
    blend, socket = linked[0]
    source = socket.links[0].from_node
    tree = getattr(source, "node_tree", None)
    if tree is None or "ombrage_image" not in tree:
        return None
    image = bpy.data.images[tree["ombrage_image"]]
    if image.name not in cache:
        w, h = image.size
        pixels = np.empty(w * h * 4, np.float32)
        image.pixels.foreach_get(pixels)
        cache[image.name] = Texture(pixels.reshape(h, w, 4), name=image.get("ombrage_texture", image.name))
    return TextureMap(cache[image.name], Sampler(**json.loads(source["ombrage_sampler"])), blend=blend or "multiply")


def _texel(o, image, centre):
    """The texel of `image` whose centre is at UV `centre`, in a shader or a geometry node tree."""
    if o.tree.bl_idname == "GeometryNodeTree":
        node = o.node("GeometryNodeImageTexture", [("Vector", centre)], interpolation="Closest", extension="EXTEND")
        node.inputs["Image"].default_value = image
    else:
        node = o.node("ShaderNodeTexImage", [(0, centre)], image=image, interpolation="Closest", extension="EXTEND")
    return node.outputs["Color"]


def _lookup(o, image, u, v, linear, sampler):
    """One level's NEAREST or LINEAR lookup: its texels (wrapped by `wrap.taps`) read at their
    centres by Closest image texture nodes, blended by the bilinear weights."""
    w, h = image.size
    color = (0.0, 0.0, 0.0)
    for j, b in taps(o, v, h, linear, sampler.wrap_t):
        for i, a in taps(o, u, w, linear, sampler.wrap_s):
            centre = o.node("ShaderNodeCombineXYZ", [(0, o.div(o.add(i, 0.5), float(w))),
                                                     (1, o.div(o.add(j, 0.5), float(h)))]).outputs[0]
            texel = _texel(o, image, centre)
            color = o.vadd(color, o.scale(texel, o.mul(a, b)) if linear else texel)
    return color


def texture_group(node_groups, image, sampler):
    """Shader group "Ombrage Texture · <image> · <sampler>": UV in, the texel colour out (level 0)."""
    w, h = image.size

    def build(tree):
        o = NodeOps(tree, node_groups, None)
        uv = o.node("NodeGroupInput", column=0).outputs[0]
        split = o.node("ShaderNodeSeparateXYZ", [(0, uv)]).outputs
        color = _lookup(o, image, split[0], split[1], sampler.mag_filter == "linear", sampler)
        o.node("NodeGroupOutput", [(0, color)]).is_active_output = True

    sockets = [("UV", "INPUT", "NodeSocketVector", {}), ("Color", "OUTPUT", "NodeSocketColor", {})]
    name = f"Ombrage Texture · {image.name[len(IMAGE_PREFIX):]} · {sampler_code(sampler)}"
    tree = get_or_create(node_groups, name, "ShaderNodeTree", repr((image.name, w, h, sampler_code(sampler))), sockets, build)
    tree["ombrage_image"], tree["ombrage_sampler"] = image.name, sampler_code(sampler)
    return tree


def show_image(name, rgba, context=None):
    """Put an (H, W, 4) image into the Blender image `name` (replaced if its size changed) and show
    it in any open Image Editor."""
    h, w = rgba.shape[:2]
    image = bpy.data.images.get(name)
    if image is None or tuple(image.size) != (w, h):
        if image is not None:
            bpy.data.images.remove(image)
        image = bpy.data.images.new(name, w, h, alpha=True, float_buffer=True)
    image.pixels.foreach_set(np.ascontiguousarray(rgba[::-1], np.float32).ravel())
    for area in getattr(getattr(context, "screen", None), "areas", ()):
        if area.type == "IMAGE_EDITOR":
            area.spaces.active.image = image
    return image


def level_images(texture):
    """The texture's MIP levels (the NumPy pyramid, `mipmap.pyramid`) as packed Blender images."""
    return [blender_image(texture)] + [blender_image(Texture(level, name=f"{texture.name} · L{k}"))
                                       for k, level in enumerate(texture.levels[1:], 1)]


def mip_texture_group(node_groups, images, sampler):
    """Shader group "Ombrage MIP Texture · …": UV and the level of detail λ in, OpenGL's lookup out —
    the mag filter on level 0 for λ ≤ 0, else the min filter over the levels `level_weight` picks."""
    n = len(images)

    def build(tree):
        o = NodeOps(tree, node_groups, None)
        given = o.node("NodeGroupInput", column=0).outputs
        split = o.node("ShaderNodeSeparateXYZ", [(0, given["UV"])]).outputs
        lam = given["Level"]
        minified = o.greater(lam, 0.0)
        color = o.scale(_lookup(o, images[0], split[0], split[1], sampler.mag_filter == "linear", sampler),
                        o.sub(1.0, minified))
        linear = sampler.min_filter.startswith("linear")
        for k, image in enumerate(images):
            weight = level_weight(o, lam, k, n, sampler.min_filter)
            if not is_socket(weight) and weight == 0.0:
                continue
            color = o.vadd(color, o.scale(_lookup(o, image, split[0], split[1], linear, sampler), o.mul(weight, minified)))
        o.node("NodeGroupOutput", [(0, color)]).is_active_output = True

    code = f"{sampler_code(sampler)}/{sampler.min_filter}"
    name = f"Ombrage MIP Texture · {images[0].name[len(IMAGE_PREFIX):]} · {code}"
    sockets = [("UV", "INPUT", "NodeSocketVector", {}), ("Level", "INPUT", "NodeSocketFloat", {}),
               ("Color", "OUTPUT", "NodeSocketColor", {})]
    tree = get_or_create(node_groups, name, "ShaderNodeTree", repr(([i.name for i in images], code)), sockets, build)
    tree["ombrage_image"], tree["ombrage_sampler"] = images[0].name, code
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


def use_mip_levels(material, kind, level=None, texels_per_unit=None):
    """Switch a material's `kind` map to its MIP levels, at a fixed λ (`level`, a slider) or
    automatically (`texels_per_unit` of the object's UV map); returns the level node."""
    node = next(n for n in material.node_tree.nodes if n.bl_idname == "ShaderNodeGroup" and n.node_tree is not None
                and "ombrage_model" in n.node_tree)
    labels = LIGHT_MAP_INPUTS.values() if kind == "light" else [MAP_LABELS[kind]]
    source = next(node.inputs[label] for label in labels if node.inputs[label].is_linked).links[0].from_node
    texture_map = read_map(node, kind, {})
    tree = material.node_tree
    uv_link = source.inputs["UV"].links[0].from_socket
    targets = [link.to_socket for link in source.outputs["Color"].links]
    source.node_tree = mip_texture_group(bpy.data.node_groups, level_images(texture_map.texture), texture_map.sampler)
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


DISPLACE_MODIFIER = "Ombrage Displace"


def _course_normal(o):
    """The course's vertex normal on the point domain: the normalized mean of the faces' normals."""
    true_normal = o.node("GeometryNodeInputNormal", column=0).outputs["True Normal"]
    return o.normalize(o.node("GeometryNodeFieldOnDomain", [("Value", true_normal)], domain="FACE",
                              data_type="FLOAT_VECTOR").outputs[0])


def displace_group(node_groups, image, sampler, strength):
    """Geometry-nodes group "Ombrage Displace · …" (`pipeline.texture.displace` as nodes): each
    vertex moves by strength × the mean, over its corners, of the map's value at their UVs, along
    the course's vertex normal; the new shape's course normals are stored as custom normals."""

    def build(tree):
        o = NodeOps(tree, node_groups, None)
        given = o.node("NodeGroupInput", column=0).outputs
        uv = o.node("GeometryNodeInputNamedAttribute", [("Name", "UVMap")], data_type="FLOAT_VECTOR", column=0)
        split = o.node("ShaderNodeSeparateXYZ", [(0, uv.outputs["Attribute"])]).outputs
        height = coverage(o, _lookup(o, image, split[0], split[1], sampler.mag_filter == "linear", sampler))
        per_vertex = o.node("GeometryNodeFieldOnDomain", [("Value", height)], domain="CORNER",
                            data_type="FLOAT").outputs[0]
        offset = o.scale(_course_normal(o), o.mul(per_vertex, float(strength)))
        moved = o.node("GeometryNodeSetPosition", [("Geometry", given["Geometry"]), ("Offset", offset)]).outputs[0]
        stored = o.node("GeometryNodeStoreNamedAttribute", [("Geometry", moved), ("Name", "custom_normal"),
                                                            ("Value", _course_normal(o))],
                        data_type="FLOAT_VECTOR", domain="POINT").outputs[0]
        o.node("NodeGroupOutput", [(0, stored)]).is_active_output = True

    sockets = [("Geometry", "INPUT", "NodeSocketGeometry", {}), ("Geometry", "OUTPUT", "NodeSocketGeometry", {})]
    name = f"{DISPLACE_MODIFIER} · {image.name[len(IMAGE_PREFIX):]} · {sampler_code(sampler)} × {strength:g}"
    key = repr((image.name, sampler_code(sampler), float(strength)))
    return get_or_create(node_groups, name, "GeometryNodeTree", key, sockets, build)


def add_displacement(obj, texture_map):
    """The object's displacement modifier (before its other modifiers' shading): a new one."""
    mod = obj.modifiers.new(DISPLACE_MODIFIER, "NODES")
    mod.node_group = displace_group(bpy.data.node_groups, blender_image(texture_map.texture), texture_map.sampler,
                                    texture_map.strength)
    return mod
