"""Blender data -> the scene model: what the NumPy engine renders and the values the sync writes
into the node groups (one translation for both, so they cannot disagree).

Meshes are read with `foreach_get` from the evaluated depsgraph: loop triangles (ngons included),
Blender's corner normals (custom and sharp edges included), material indices and the active UV map.
"""

import bpy
import numpy as np

from .. import scene as S
from .groups import MATERIAL_INPUTS, parse_terms
from .textures import MAP_LABELS, read_map

LIGHT_TYPES = {"POINT": "point", "SUN": "sun", "SPOT": "spot"}
GEOMETRY_TYPES = {"MESH", "CURVE", "SURFACE", "FONT", "META", "CURVES"}


def foreach_array(collection, attribute, width, dtype=np.float32):
    """A Blender collection's attribute as an (n, width) array (n, for width 1), by foreach_get."""
    out = np.empty(len(collection) * width, dtype)
    collection.foreach_get(attribute, out)
    return out.reshape(-1, width) if width > 1 else out


def ombrage_node(material):
    """The material's Ombrage group node (the one its values live in), or None."""
    if material is None or material.node_tree is None:
        return None
    for node in material.node_tree.nodes:
        if node.bl_idname == "ShaderNodeGroup" and node.node_tree is not None and "ombrage_model" in node.node_tree:
            return node
    return None


def material_values(node):
    """The values of an Ombrage group node's inputs by scene.Material field (colours as RGB)."""
    values = {}
    for field, label, kind, *_ in MATERIAL_INPUTS:
        v = node.inputs[label].default_value
        values[field] = np.array(v[:3], float) if kind == "NodeSocketColor" else float(v)
    return values


def material_variant(node):
    """(model, terms, law) of an Ombrage group node."""
    tree = node.node_tree
    return tree["ombrage_model"], parse_terms(tree["ombrage_terms"]), tree["ombrage_law"]


def material_textures(node, cache):
    maps = {kind: read_map(node, kind, cache) for kind in MAP_LABELS}
    return {kind: m for kind, m in maps.items() if m is not None}


def material_from_blender(material, cache=None):
    node = ombrage_node(material)
    if node is None:  # not an Ombrage material: its viewport colour, lit by the course's Lambert model
        color = np.array(material.diffuse_color[:3], float) if material is not None else np.full(3, 0.8)
        return S.Material(name=getattr(material, "name", "default"), model="ambient_diffuse",
                          ambient=color, diffuse=color)
    model, terms, law = material_variant(node)
    return S.Material(name=material.name, model=model, terms=terms, specular_law=law, **material_values(node),
                      textures=material_textures(node, {} if cache is None else cache))


def shading_modifier(obj):
    """The object's Ombrage shading modifier, or None (Phong shading)."""
    for mod in getattr(obj, "modifiers", ()):
        if mod.type == "NODES" and mod.node_group is not None and "ombrage_shading" in mod.node_group:
            return mod
    return None


def shading_mode(obj):
    mod = shading_modifier(obj)
    return mod.node_group["ombrage_shading"] if mod is not None and mod.show_render else "phong"


def light_from_object(obj, matrix=None):
    """A scene.Light from a Blender light object (None for area lights, which the course lacks)."""
    data, kind = obj.data, LIGHT_TYPES.get(obj.data.type)
    if kind is None:
        return None
    m = np.array(matrix if matrix is not None else obj.matrix_world, float)
    props = data.ombrage
    direction = -m[:3, 2]
    halo = S.Halo(props.halo_radius, props.halo_strength) if props.halo and kind != "sun" else None
    return S.Light(name=obj.name, type=kind, color=np.array(data.color, float), intensity=props.intensity,
                   position=m[:3, 3].copy(), direction=direction / np.linalg.norm(direction),
                   attenuation=tuple(props.attenuation),
                   spot_angle=data.spot_size / 2 if kind == "spot" else np.radians(30.0),
                   spot_exponent=props.concentration, halo=halo,
                   radius=0.0 if kind == "sun" else data.shadow_soft_size, shadow_samples=props.shadow_samples)


def scene_light_objects(bscene):
    """The scene's render-visible lights of the course's kinds, by name."""
    lights = [o for o in bscene.objects if o.type == "LIGHT" and not o.hide_render and o.data.type in LIGHT_TYPES]
    return sorted(lights, key=lambda o: o.name)


def scene_lights(bscene):
    """((name, kind), …): what the structure of the node groups depends on."""
    return tuple((o.name, LIGHT_TYPES[o.data.type]) for o in scene_light_objects(bscene))


RAYCAST = hasattr(bpy.types, "ShaderNodeRaycast")  # the shader Raycast node: Blender 5.3 and later


def casts_shadows(bscene):
    """Whether the node groups cast the shadow rays of §10.2: ray tracing with shadows, and a
    Raycast node to cast them with."""
    r = bscene.ombrage
    return RAYCAST and r.method == "raytrace" and r.shadows


def ambient_from_world(world):
    if world is None:
        return S.Ambient()
    return S.Ambient(color=np.array(world.ombrage.ambient_color, float), intensity=world.ombrage.ambient_intensity)


def background_from_world(world):
    """The colour camera rays see: the world's Background node (colour × strength) or its colour."""
    if world is None:
        return np.zeros(3)
    if world.node_tree is not None and (bpy.app.version >= (5, 0, 0) or world.use_nodes):
        for node in world.node_tree.nodes:
            if node.bl_idname == "ShaderNodeBackground":
                return np.array(node.inputs["Color"].default_value[:3]) * node.inputs["Strength"].default_value
    return np.array(world.color, float)


def camera_from_object(obj):
    if obj is None:
        return S.Camera()
    m = np.array(obj.matrix_world, float)
    m[:3, :3] /= np.linalg.norm(m[:3, :3], axis=0)  # the camera's scale does not change its view
    data = obj.data
    return S.Camera(matrix=m, projection="orthographic" if data.type == "ORTHO" else "perspective",
                    fov=data.angle, ortho_scale=data.ortho_scale, shift=(data.shift_x, data.shift_y),
                    clip_start=data.clip_start, clip_end=data.clip_end)


def _tangents(mesh, loops):
    """Blender's own (MikkTSpace) tangents of the active UV map per loop-triangle corner, or None
    where Blender cannot make them (n-gons): the NumPy engine then builds its own."""
    try:
        mesh.calc_tangents(uvmap=mesh.uv_layers.active.name)
    except RuntimeError:
        return None
    tangent = foreach_array(mesh.loops, "tangent", 3)
    sign = foreach_array(mesh.loops, "bitangent_sign", 1)
    return np.concatenate([tangent, sign[:, None]], 1)[loops].astype(float)


def mesh_from_evaluated(obj, tangents=False):
    """A scene.Mesh from an evaluated object's mesh: loop triangles with their polygon (facet),
    corner normals, material index and active UV map (and Blender's tangents, if asked)."""
    mesh = obj.to_mesh() if obj.type != "MESH" else obj.data
    mesh.calc_loop_triangles()
    tris = mesh.loop_triangles
    loops = foreach_array(tris, "loops", 3, np.int32)
    normals = foreach_array(mesh.corner_normals, "vector", 3)[loops]
    uvs = frame = None
    if mesh.uv_layers.active is not None:
        uvs = foreach_array(mesh.uv_layers.active.uv, "vector", 2)[loops]
        frame = _tangents(mesh, loops) if tangents else None
    result = S.Mesh(foreach_array(mesh.vertices, "co", 3), foreach_array(tris, "vertices", 3, np.int32),
                    polygons=foreach_array(tris, "polygon_index", 1, np.int32),
                    normals=normals.astype(float), uvs=uvs, material=foreach_array(tris, "material_index", 1, np.int32),
                    tangents=frame)
    if obj.type != "MESH":
        obj.to_mesh_clear()
    return result


def _hidden_from_render(inst):
    parent = inst.parent.original if inst.is_instance and inst.parent is not None else None
    return inst.object.original.hide_render or (parent is not None and parent.hide_render)


def scene_from_depsgraph(depsgraph, width, height, transparent=False):
    """The evaluated Blender scene as a scene model rendered at width × height."""
    bscene = depsgraph.scene
    world = bscene.world
    o = bscene.ombrage
    out = S.Scene(render=S.RenderSettings(width=width, height=height, background=background_from_world(world),
                                          transparent=transparent, supersample=o.supersample, method=o.method,
                                          max_depth=o.max_depth, shadows=o.shadows, seed=o.seed),
                  camera=camera_from_object(bscene.camera), ambient=ambient_from_world(world))
    meshes, materials, images = {}, {}, {}
    for inst in depsgraph.object_instances:
        obj = inst.object
        # A render depsgraph has no hidden objects; a viewport one (headless scripts) still does.
        if depsgraph.mode != "RENDER" and _hidden_from_render(inst):
            continue
        if obj.type == "LIGHT":
            if inst.is_instance:  # the node groups read the scene's own light objects only
                continue
            light = light_from_object(obj, inst.matrix_world)
            if light is not None:
                out.lights.append(light)
        elif obj.type in GEOMETRY_TYPES and "ombrage_halo" not in obj:
            key = obj.data.as_pointer() if obj.type == "MESH" else obj.as_pointer()
            for s in obj.material_slots:
                if s.material not in materials:
                    materials[s.material] = material_from_blender(s.material, images)
            if key not in meshes:
                normal_mapped = any("normal" in materials[s.material].textures for s in obj.material_slots)
                meshes[key] = mesh_from_evaluated(obj, tangents=normal_mapped)
            slots = [materials[s.material] for s in obj.material_slots]
            mesh = meshes[key]
            if not len(mesh.triangles):
                continue
            slots = slots or [material_from_blender(None)]
            mesh.material = np.minimum(mesh.material, len(slots) - 1)
            out.objects.append(S.Object(name=obj.name, mesh=mesh, matrix=np.array(inst.matrix_world, float),
                                        materials=slots, shading=shading_mode(obj.original),
                                        interpolation=obj.original.get("ombrage_interpolation", "perspective")))
    return out
