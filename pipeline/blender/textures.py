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
import warnings

import bpy
import numpy as np

from ..scene import TextureMap
from ..texture import Sampler, Texture
from ..texture.texture import CubeMap, cube_to_equirect
from ..texture.wrap import taps
from .groups import (AMBIENT_MAP, BUMP_DISTANCE, BUMP_INPUT, ENVIRONMENT_INPUT, LIGHT_MAP_INPUTS, MAP_INPUTS,
                     NORMAL_INPUT, reflection_uv_group)
from .nodeops import NodeOps, get_or_create

IMAGE_PREFIX = "Ombrage · "
MAP_LABELS = {**{kind: label for kind, (label, _) in MAP_INPUTS.items() if kind != "ambient"},
              "environment": ENVIRONMENT_INPUT, "normal": NORMAL_INPUT, "bump": BUMP_INPUT,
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
    if isinstance(texture_map.texture, CubeMap):  # Blender has no cube-map lookup: resample it once
        warnings.warn(f"material '{material.name}': textures.{kind}: cube map resampled to an equirectangular "
                      "image for Blender (it has no cube maps)")
        texture_map = dataclasses.replace(texture_map, texture=cube_to_equirect(texture_map.texture))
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
    if kind == "diffuse" and texture_map.modulate_ambient:
        tree.links.new(group.outputs["Color"], node.inputs[AMBIENT_MAP])
    if kind == "bump":
        node.inputs[BUMP_DISTANCE].default_value = texture_map.strength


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
    strength = node.inputs[BUMP_DISTANCE].default_value if kind == "bump" else 1.0
    return TextureMap(cache[image.name], Sampler(**json.loads(source["ombrage_sampler"])),
                      modulate_ambient=node.inputs[AMBIENT_MAP].is_linked, blend=blend or "multiply",
                      strength=strength, show_levels=bool(tree.get("ombrage_show_levels", False)))


def _texel(o, image, centre):
    """The texel of `image` whose centre is at UV `centre`, in a shader or a geometry node tree."""
    if o.tree.bl_idname == "GeometryNodeTree":
        node = o.node("GeometryNodeImageTexture", [("Vector", centre)], interpolation="Closest", extension="EXTEND")
        node.inputs["Image"].default_value = image
    else:
        node = o.node("ShaderNodeTexImage", [(0, centre)], image=image, interpolation="Closest", extension="EXTEND")
    return node.outputs["Color"]


def lookup(o, image, u, v, linear, sampler):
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
        color = lookup(o, image, split[0], split[1], sampler.mag_filter == "linear", sampler)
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
