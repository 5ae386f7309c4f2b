"""Texture maps in Blender (course §9): images and the "Ombrage Texture" group that reads one as
OpenGL does.

The group ("Ombrage Texture · <image> · <sampler>") computes the texels of a NEAREST or LINEAR
lookup with the wrap formulas of `pipeline.texture.wrap` (emitted as nodes, per axis), reads each
with a Closest-interpolated Image Texture node at the texel's centre (EXTEND, so nothing wraps
twice) and blends them with the bilinear weights: Cycles and EEVEE then agree with the NumPy sampler
texel for texel, whatever the wrap mode of each axis. The image is the artist's own, so Blender
converts its colour space; the NumPy engine decodes it the same way (`texels`). The group reads
one image: level 0 (magnification), or one level for the "Ombrage MIP Texture" group, which reads
each MIP level through one (`pipeline.blender.mipmaps`) at a fixed level of detail or at the NumPy
engine's own (`auto_level_group`). A material's maps are texture nodes (`pipeline.blender.maps`); the
images themselves are in `pipeline.blender.images`. This module imports no `bpy`.
"""

import dataclasses

from .. import models
from ..texture import Sampler, footprint
from ..texture.sample import LEVEL_COLORS, level_weight
from ..texture.wrap import taps
from .corners import CORNER_POSITION, attribute, blend, corner_uv, on_affine, screen_weights
from .nodeops import NodeOps, Socket, get_or_create, is_socket

IMAGE_PREFIX = "Ombrage · "  # the images Ombrage makes (a recipe's textures, MIP levels)


def image_label(image):
    """An image's name without Ombrage's prefix (the name its texture and level groups carry)."""
    return image.name[len(IMAGE_PREFIX) :] if image.name.startswith(IMAGE_PREFIX) else image.name


SAMPLER_FIELDS = [f.name for f in dataclasses.fields(Sampler)]


def settings_sampler(settings):
    """The OpenGL sampler a texture node's settings (`node.ombrage_texture`) describe."""
    return Sampler(**{name: getattr(settings, name) for name in SAMPLER_FIELDS})


def sampler_code(sampler):
    return f"{sampler.wrap_s}/{sampler.wrap_t}/{sampler.mag_filter}"


def _texel(o, image, centre, channel="rgb"):
    """The texel of `image` whose centre is at UV `centre` (its colour, or its alpha), in a shader
    or a geometry node tree. Ombrage's images are packed float buffers: both are as stored."""
    if o.tree.bl_idname == "GeometryNodeTree":
        node = o.node("GeometryNodeImageTexture", [("Vector", centre)], interpolation="Closest", extension="EXTEND")
        node.inputs["Image"].default_value = image
    else:
        node = o.node("ShaderNodeTexImage", [(0, centre)], image=image, interpolation="Closest", extension="EXTEND")
    return node.outputs["Alpha" if channel == "alpha" else "Color"]


def lookup(o, image, u, v, linear, sampler, channel="rgb"):
    """One level's NEAREST or LINEAR lookup of the texels' colour (or alpha: a grey colour): its
    texels (wrapped by `wrap.taps`) read at their centres by Closest image texture nodes, blended by
    the bilinear weights."""
    w, h = image.size
    scalar = channel == "alpha"
    value = 0.0 if scalar else (0.0, 0.0, 0.0)
    for j, b in taps(o, v, h, linear, sampler.wrap_t):
        for i, a in taps(o, u, w, linear, sampler.wrap_s):
            centre = o.node(
                "ShaderNodeCombineXYZ", [(0, o.div(o.add(i, 0.5), float(w))), (1, o.div(o.add(j, 0.5), float(h)))]
            ).outputs[0]
            texel = _texel(o, image, centre, channel)
            if linear:
                texel = o.mul(texel, o.mul(a, b)) if scalar else o.scale(texel, o.mul(a, b))
            value = o.add(value, texel) if scalar else o.vadd(value, texel)
    return o.node("ShaderNodeCombineXYZ", [(0, value), (1, value), (2, value)]).outputs[0] if scalar else value


def texture_group(node_groups, image, sampler, channel="rgb"):
    """Shader group "Ombrage Texture · <image> · <sampler>": UV in, the texel colour (or alpha, as a
    grey colour) of that one image out (level 0, or one MIP level)."""
    w, h = image.size

    def build(tree, node_groups):
        o = NodeOps(tree, node_groups, None)
        uv = o.node("NodeGroupInput", column=0).outputs[0]
        split = o.node("ShaderNodeSeparateXYZ", [(0, uv)]).outputs
        color = lookup(o, image, split[0], split[1], sampler.mag_filter == "linear", sampler, channel)
        o.node("NodeGroupOutput", [(0, color)]).is_active_output = True

    sockets = [Socket("UV", "NodeSocketVector"), Socket("Color", "NodeSocketColor", "OUTPUT")]
    code = sampler_code(sampler) + ("/alpha" if channel == "alpha" else "")
    name = f"Ombrage Texture · {image_label(image)} · {code}"
    tree = get_or_create(node_groups, name, "ShaderNodeTree", repr((image.name, w, h, code)), sockets, build)
    tree["ombrage_image"], tree["ombrage_sampler"] = image.name, sampler_code(sampler)
    return tree


def mip_texture_group(node_groups, images, sampler, show_levels=False, channel="rgb"):
    """Shader group "Ombrage MIP Texture · …": UV and the level of detail λ in, OpenGL's lookup out —
    the mag filter on level 0 for λ ≤ 0, else the min filter over the levels `level_weight` picks.
    With `show_levels`, each level's LEVEL_COLORS instead of its texels (the level view)."""
    n = len(images)

    def build(tree, node_groups):
        o = NodeOps(tree, node_groups, None)
        given = o.node("NodeGroupInput", column=0).outputs
        lam = given["Level"]
        minified = o.greater(lam, 0.0)

        def read(k, linear):
            """Level k's lookup, a texture group of its own: Blender's cost of each node added or set
            grows with the tree it is in, and a level's lookup is some fifty nodes."""
            if show_levels:
                return tuple(float(c) for c in LEVEL_COLORS[min(k, len(LEVEL_COLORS) - 1)])
            level = dataclasses.replace(sampler, mag_filter="linear" if linear else "nearest")
            group = texture_group(node_groups, images[k], level, channel)
            return o.node("ShaderNodeGroup", [(0, given["UV"])], node_tree=group).outputs[0]

        color = o.scale(read(0, sampler.mag_filter == "linear"), o.sub(1.0, minified))
        linear = sampler.min_filter.startswith("linear")
        for k in range(n):
            weight = level_weight(o, lam, k, n, sampler.min_filter)
            if not is_socket(weight) and weight == 0.0:
                continue
            color = o.vadd(color, o.scale(read(k, linear), o.mul(weight, minified)))
        o.node("NodeGroupOutput", [(0, color)]).is_active_output = True

    code = (
        f"{sampler_code(sampler)}/{sampler.min_filter}"
        + ("/levels" if show_levels else "")
        + ("/alpha" if channel == "alpha" else "")
    )
    name = f"Ombrage MIP Texture · {image_label(images[0])} · {code}"
    sockets = [
        Socket("UV", "NodeSocketVector"),
        Socket("Level", "NodeSocketFloat"),
        Socket("Color", "NodeSocketColor", "OUTPUT"),
    ]
    # the levels' sizes in the key: the fingerprint names the level groups, not what they hold
    key = repr(([(i.name, *i.size) for i in images], code))
    tree = get_or_create(node_groups, name, "ShaderNodeTree", key, sockets, build)
    tree["ombrage_image"], tree["ombrage_sampler"], tree["ombrage_show_levels"] = images[0].name, code, show_levels
    return tree


def auto_level_group(node_groups, uv_map, bind, bound=""):
    """Shader group "Ombrage MIP Level · <UV map>": the level of detail λ the NumPy engine takes
    (§9.8), from the pixel's footprint at the shading point: a step of one sample across and up the
    image plane at the point's depth (or the orthographic pixel), carried onto the triangle's plane
    along the view ray (`footprint.surface_step`) and through the gradients of its UVs — from the
    corners the shading modifier stores (`corners`) — then + bias, clamped to [Min, Max]. The
    camera's values are driven by `bind` (for `bound`)."""

    def build(tree, node_groups):
        o = NodeOps(tree, node_groups, None, bind)
        given = o.node("NodeGroupInput", column=0).outputs
        P = o.node("ShaderNodeNewGeometry", column=0).outputs["Position"]
        eye, backward = o.param("camera", "eye", (0.0, 0.0, 0.0)), o.param("camera", "backward", (0.0, 0.0, 1.0))
        right, up = o.param("camera", "right", (1.0, 0.0, 0.0)), o.param("camera", "up", (0.0, 1.0, 0.0))
        D = o.scale(models.view_vector(o, eye, backward, o.param("camera", "orthographic", 0.0), P), -1.0)
        depth = o.dot(o.vsub(eye, P), o.normalize(backward))
        size = o.add(o.mul(depth, o.param("camera", "pixel_angle", 0.0)), o.param("camera", "pixel_size", 0.0))
        corners = [attribute(o, f"{CORNER_POSITION}{k}", "POINT") for k in range(3)]
        uvs = [o.node("ShaderNodeSeparateXYZ", [(0, attribute(o, corner_uv(k, uv_map)))]).outputs for k in range(3)]
        du = footprint.gradient(o, *corners, *(uv[0] for uv in uvs))
        dv = footprint.gradient(o, *corners, *(uv[1] for uv in uvs))
        n = o.cross(o.vsub(corners[1], corners[0]), o.vsub(corners[2], corners[0]))
        dx, dy = (footprint.surface_step(o, o.scale(o.normalize(axis), size), D, n) for axis in (right, up))
        lam = footprint.level_of_detail(
            o, o.dot(du, dx), o.dot(dv, dx), o.dot(du, dy), o.dot(dv, dy), given["Width"], given["Height"]
        )
        lam = o.minimum(o.maximum(o.add(lam, given["Bias"]), given["Min LOD"]), given["Max LOD"])
        o.node("NodeGroupOutput", [(0, lam)]).is_active_output = True

    sockets = [
        Socket("Width", "NodeSocketFloat", description="The image's width in texels"),
        Socket("Height", "NodeSocketFloat", description="The image's height in texels"),
        Socket("Bias", "NodeSocketFloat", description="Added to λ (OpenGL's LOD bias)"),
        Socket("Min LOD", "NodeSocketFloat", default=Sampler.min_lod, description="The least λ"),
        Socket("Max LOD", "NodeSocketFloat", default=Sampler.max_lod, description="The largest λ"),
        Socket("Level", "NodeSocketFloat", "OUTPUT"),
    ]
    name = "Ombrage MIP Level" + (f" · {uv_map}" if uv_map else "")
    return get_or_create(node_groups, name, "ShaderNodeTree", repr((uv_map, bound)), sockets, build)


def uv_group(node_groups, uv_map, bind, bound=""):
    """Shader group "Ombrage UV · <UV map>": the UVs a texture node reads — the UV map as the renderer
    interpolates it (perspective-correct, §8.2) or, on affine objects, the stored corner UVs blended
    with the screen-space barycentrics (§7), as the NumPy rasterizer does. The camera's values are
    driven by `bind` (for `bound`)."""

    def build(tree, node_groups):
        o = NodeOps(tree, node_groups, None, bind)
        interpolated = o.node("ShaderNodeUVMap", column=0, uv_map=uv_map).outputs["UV"]
        eye, backward = o.param("camera", "eye", (0.0, 0.0, 0.0)), o.param("camera", "backward", (0.0, 0.0, 1.0))
        lam = screen_weights(o, eye, backward, o.param("camera", "orthographic", 0.0))
        affine = blend(o, lam, [attribute(o, corner_uv(k, uv_map)) for k in range(3)])
        o.node("NodeGroupOutput", [(0, on_affine(o, interpolated, affine))]).is_active_output = True

    name = "Ombrage UV" + (f" · {uv_map}" if uv_map else "")
    return get_or_create(
        node_groups, name, "ShaderNodeTree", repr((uv_map, bound)), [Socket("UV", "NodeSocketVector", "OUTPUT")], build
    )
