"""Keep every Ombrage node group in step with the Blender scene.

The node groups read scene values (each light's course parameters, I_a, the camera) from parameter
nodes, and their structure depends on which lights exist. `sync(scene)` rebuilds what the set of
lights changed, writes values only where they differ (so it settles after one pass), keeps the
derived copies of material values in the flat / Gouraud geometry nodes, the EEVEE blend mode of
transparent materials and the Cycles halo spheres up to date. Handlers run it after every
depsgraph update, before every render and on frame change: in the UI and headless alike.
"""

import bpy
import numpy as np
from bpy.app.handlers import persistent
from mathutils import Matrix

from .. import models
from ..meshes.primitives import uv_sphere
from ..ops import numpy_ops
from .extract import (ambient_from_world, camera_from_object, casts_shadows, light_from_object, material_values,
                      material_variant, ombrage_node, scene_light_objects, scene_lights, shading_modifier)
from .groups import material_group, shading_group, tilts
from .mesh import blender_mesh

HALO_PREFIX = "Ombrage Halo · "
HALO_SEGMENTS = (128, 64)


def _assign(socket, value):
    """Set a socket's value unless it holds it already (at its float32 precision): an unneeded
    write would trigger another depsgraph update, and the handler would never settle."""
    if not np.array_equal(np.float32(tuple(socket.default_value) if np.ndim(value) else socket.default_value),
                          np.float32(value)):
        socket.default_value = value


def write_param(node, value):
    """Set a parameter node (a Combine XYZ for vectors, a Value node for scalars) to `value`."""
    if node.bl_idname == "ShaderNodeCombineXYZ":
        for socket, v in zip(node.inputs, np.asarray(value, float)):
            _assign(socket, float(v))
    else:
        _assign(node.outputs[0], float(value))


def write_params(tree, values):
    """Write `values` ({source: {field: value}}) into a tree's parameter nodes."""
    for node in tree.nodes:
        fields = values.get(node.get("ombrage_source"))
        if fields is not None and node["ombrage_field"] in fields:
            write_param(node, fields[node["ombrage_field"]])


def light_values(light):
    k_c, k_l, k_q = light.attenuation
    return dict(color=light.color, intensity=light.intensity, position=light.position, direction=light.direction,
                spot_angle=light.spot_angle, spot_exponent=light.spot_exponent, k_c=k_c, k_l=k_l, k_q=k_q)


def scene_values(bscene, lights):
    camera = camera_from_object(bscene.camera)
    values = {f"light:{light.name}": light_values(light) for light in lights}
    values["world"] = {"I_a": ambient_from_world(bscene.world).I_a}
    r = bscene.render
    larger = max(r.resolution_x, r.resolution_y) * r.resolution_percentage / 100
    ortho = camera.projection == "orthographic"
    values["camera"] = {"eye": camera.position, "backward": camera.matrix[:3, 2], "orthographic": float(ortho),
                        # a pixel's size: view distance × pixel_angle + pixel_size (for MIP levels)
                        "pixel_angle": 0.0 if ortho else 2 * np.tan(camera.fov / 2) / larger,
                        "pixel_size": camera.ortho_scale / larger if ortho else 0.0}
    return values


def _set(owner, attribute, value):
    if getattr(owner, attribute) != value:
        setattr(owner, attribute, value)


def _sync_materials(lights, cast_shadows):
    groups = bpy.data.node_groups
    for material in bpy.data.materials:
        node = ombrage_node(material)
        if node is None:
            continue
        tree = material_group(groups, *material_variant(node), lights, cast_shadows=cast_shadows, **tilts(node))
        _set(node, "node_tree", tree)
        see_through = material_values(node)["alpha"] < 1.0 or node.inputs["Alpha Map"].is_linked
        _set(material, "surface_render_method", "BLENDED" if see_through else "DITHERED")


def _sync_shading(bscene, lights):
    for obj in bscene.objects:
        mod = shading_modifier(obj)
        if mod is None:
            continue
        nodes = [ombrage_node(slot.material) for slot in obj.material_slots]
        variants = [material_variant(n) if n is not None else None for n in nodes]
        tree = shading_group(bpy.data.node_groups, obj.name, mod.node_group["ombrage_shading"], variants, lights)
        _set(mod, "node_group", tree)
        slots = {f"slot:{k}": material_values(n) for k, n in enumerate(nodes) if n is not None}
        write_params(tree, slots)  # the scene's values reach every group afterwards, in `sync`


def _halo_object(name, radius):
    obj = bpy.data.objects.get(name)
    if obj is not None and obj.get("ombrage_radius") == radius:
        return obj
    mesh = blender_mesh(name, uv_sphere(*HALO_SEGMENTS, radius=radius))
    material = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):  # always on from 5.0
        material.use_nodes = True
    tree = material.node_tree
    tree.nodes.clear()
    emission = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(emission.outputs[0], tree.nodes.new("ShaderNodeOutputMaterial").inputs["Volume"])
    mesh.materials.append(material)
    if obj is None:
        obj = bpy.data.objects.new(name, mesh)
    else:
        old, obj.data = obj.data, mesh
        bpy.data.meshes.remove(old)
    obj["ombrage_radius"] = radius
    obj.hide_select = True
    return obj


def _sync_halos(bscene, lights):
    """Cycles draws a halo as a sphere of emitting volume: it gains density × chord along a ray,
    the course's law (§5.9). The NumPy engine skips these helper objects."""
    wanted = {}
    for light in lights:
        if light.halo is None:
            continue
        obj = _halo_object(HALO_PREFIX + light.name, light.halo.radius)
        obj["ombrage_halo"] = light.name
        if obj.name not in bscene.collection.objects:
            bscene.collection.objects.link(obj)
        _set(obj, "matrix_world", Matrix.Translation(light.position))
        emission = next(n for n in obj.data.materials[0].node_tree.nodes if n.bl_idname == "ShaderNodeEmission")
        density = models.halo_density(numpy_ops, light)
        _assign(emission.inputs["Color"], (*density, 1.0))
        wanted[obj.name] = obj
    for obj in [o for o in bscene.objects if "ombrage_halo" in o and o.name not in wanted]:
        mesh, material = obj.data, obj.data.materials[0] if obj.data.materials else None
        bpy.data.objects.remove(obj)
        bpy.data.meshes.remove(mesh)
        if material is not None and material.users == 0:
            bpy.data.materials.remove(material)


_busy = False


def sync(bscene):
    """Bring every Ombrage node group, shading modifier and halo in line with `bscene`."""
    global _busy
    if _busy:
        return
    _busy = True
    try:
        objects = scene_light_objects(bscene)
        lights = [light_from_object(o) for o in objects]
        values = scene_values(bscene, lights)
        structure = scene_lights(bscene)
        _sync_materials(structure, casts_shadows(bscene))
        _sync_shading(bscene, structure)
        for tree in bpy.data.node_groups:  # every Ombrage group that reads the scene, once rebuilt
            if "ombrage_version" in tree:
                write_params(tree, values)
        _sync_halos(bscene, lights)
    finally:
        _busy = False


@persistent
def _on_update(scene, depsgraph=None):
    sync(scene)


HANDLERS = ("depsgraph_update_post", "render_pre", "frame_change_post")


def register_handlers():
    for name in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if not any(getattr(h, "__name__", "") == "_on_update" and getattr(h, "__module__", "") == __name__ for h in handlers):
            handlers.append(_on_update)


def unregister_handlers():
    for name in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        for h in [h for h in handlers if getattr(h, "__module__", "") == __name__]:
            handlers.remove(h)
