"""Whether anything a Blender scene renders in EEVEE takes light from Blender's lights or world.
Ombrage's course models are Emission shaders (the illumination is computed in the node groups),
and its halos are emitting volumes; a BSDF, a scattering volume or Blender's default surface is
lit. Where the scene holds what cannot be read without evaluating it (instancing particles,
another Geometry Nodes modifier, a background set, a material override), it counts as lit."""

from contextlib import contextmanager

import bpy

# Shader nodes that emit, mix or cut out: nothing they draw depends on Blender's lighting.
UNLIT_SHADERS = frozenset(
    {
        "ShaderNodeEmission",
        "ShaderNodeBsdfTransparent",
        "ShaderNodeHoldout",
        "ShaderNodeMixShader",
        "ShaderNodeAddShader",
        "ShaderNodeBackground",
    }
)
# Object types with no surface or volume of their own (an empty may instance a collection).
UNDRAWN = frozenset({"EMPTY", "CAMERA", "LIGHT", "LIGHT_PROBE", "SPEAKER", "ARMATURE", "LATTICE"})


def _lit_node(node, seen):
    """Whether `node` is a shader taking light, or a group holding one."""
    tree = getattr(node, "node_tree", None)
    if tree is not None:  # a group, built-in or custom
        return _lit_tree(tree, seen)
    shades = any(socket.type == "SHADER" for socket in node.outputs)
    return shades and node.bl_idname not in UNLIT_SHADERS


def _lit_tree(tree, seen):
    """Whether any node of a node group (and of its subgroups) takes light."""
    if tree.as_pointer() in seen:
        return False
    seen.add(tree.as_pointer())
    return any(_lit_node(node, seen) for node in tree.nodes)


def _lit_upstream(tree, roots):
    """Whether any node upstream of `roots` takes light (an artist's nodes left unlinked beside
    an Ombrage node do not count)."""
    seen, stack, visited = set(), list(roots), set()
    while stack:
        node = stack.pop()
        if node.name in visited:
            continue
        visited.add(node.name)
        if node not in roots and _lit_node(node, seen):
            return True
        stack.extend(link.from_node for socket in node.inputs for link in socket.links)
    return False


def _roots(tree):
    """The nodes EEVEE draws from: its output (as Blender picks it for EEVEE) and any AOV output."""
    output = tree.get_output_node("EEVEE")
    aovs = [n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputAOV"]
    return ([output] if output is not None else []) + aovs


def material_takes_light(material: bpy.types.Material | None) -> bool:
    """Whether a material (None: Blender's default surface) is shaded by Blender's lights or world."""
    if material is None or material.node_tree is None:
        return True
    if bpy.app.version < (5, 0, 0) and not material.use_nodes:  # drawn with its own lit surface
        return True
    return _lit_upstream(material.node_tree, _roots(material.node_tree))


def _unreadable(obj):
    """Whether what `obj` draws is only known once evaluated: particles, or a Geometry Nodes
    modifier not Ombrage's (instances, Set Material)."""
    foreign = any(
        m.type == "NODES" and (m.node_group is None or "ombrage_version" not in m.node_group) for m in obj.modifiers
    )
    return foreign or len(getattr(obj, "particle_systems", ())) > 0


def _object_takes_light(obj, seen, materials):
    """Whether `obj` (or what it instances) is lit; `materials` memoizes each material's answer,
    which objects share."""
    if obj.as_pointer() in seen:
        return False
    seen.add(obj.as_pointer())
    if obj.instance_type == "COLLECTION" and obj.instance_collection is not None:
        if any(_object_takes_light(o, seen, materials) for o in obj.instance_collection.all_objects):
            return True
    if obj.type in UNDRAWN:
        return False
    if _unreadable(obj):
        return True

    def lit(material):
        key = material.as_pointer() if material is not None else None
        if key not in materials:
            materials[key] = material_takes_light(material)
        return materials[key]

    slots = obj.material_slots
    return not slots or any(lit(slot.material) for slot in slots)


def _world_takes_light(world):
    """Whether the world has a volume (which EEVEE lights) feeding its EEVEE output."""
    if world is None or world.node_tree is None:
        return False
    output = world.node_tree.get_output_node("EEVEE")
    return output is not None and output.inputs["Volume"].is_linked


def scene_takes_light(bscene: bpy.types.Scene) -> bool:
    """Whether anything EEVEE renders of `bscene` is shaded by Blender's lights or world."""
    if bscene.background_set is not None or any(layer.use and layer.material_override for layer in bscene.view_layers):
        return True
    seen, materials = set(), {}
    return _world_takes_light(bscene.world) or any(_object_takes_light(obj, seen, materials) for obj in bscene.objects)


@contextmanager
def unused_lighting_skipped(bscene: bpy.types.Scene):
    """While EEVEE renders a scene nothing in which takes Blender's light (`scene_takes_light`
    false): no shadow maps, the world's light probe at its smallest size, the scene's own settings
    back afterwards. The image is the same to the bit (tests/test_blender_scene.py checks the halo
    figure; docs/blender.md, the 28 EEVEE figures of the gallery); both are most of EEVEE's fixed
    cost of a render on llvmpipe."""
    if scene_takes_light(bscene):
        yield
        return
    eevee, world = bscene.eevee, bscene.world
    kept = (eevee.use_shadows, world.probe_resolution if world is not None else None)
    eevee.use_shadows = False
    if world is not None:
        world.probe_resolution = min(type(world).bl_rna.properties["probe_resolution"].enum_items.keys(), key=int)
    try:
        yield
    finally:
        eevee.use_shadows = kept[0]
        if world is not None:
            world.probe_resolution = kept[1]
