"""Whether anything a Blender scene renders takes light from Blender's lights or world. Ombrage's
course models are Emission shaders (the illumination is computed in the node groups), and halos
are emitting volumes; only a BSDF, a scattering volume or Blender's default surface is lit."""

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
# Object types with no surface or volume of their own.
UNDRAWN = frozenset({"EMPTY", "CAMERA", "LIGHT", "LIGHT_PROBE", "SPEAKER", "ARMATURE", "LATTICE"})


def _lit_node(node, seen):
    """Whether `node` is a shader taking light, or a group holding one."""
    if node.bl_idname == "ShaderNodeGroup":
        return node.node_tree is not None and _lit_tree(node.node_tree, seen)
    shades = any(socket.type == "SHADER" for socket in node.outputs)
    return shades and node.bl_idname not in UNLIT_SHADERS


def _lit_tree(tree, seen):
    """Whether any node of a node group (and of its subgroups) takes light."""
    if tree.name in seen:
        return False
    seen.add(tree.name)
    return any(_lit_node(node, seen) for node in tree.nodes)


def _lit_output(tree, output_type):
    """Whether what feeds the active output of a material or world tree takes light: the nodes
    upstream of it (an artist's nodes left unlinked beside an Ombrage node do not count)."""
    output = next((n for n in tree.nodes if n.bl_idname == output_type and n.is_active_output), None)
    if output is None:
        return False
    seen, stack, visited = set(), [output], set()
    while stack:
        node = stack.pop()
        if node.name in visited:
            continue
        visited.add(node.name)
        if node is not output and _lit_node(node, seen):
            return True
        stack.extend(link.from_node for socket in node.inputs for link in socket.links)
    return False


def material_takes_light(material) -> bool:
    """Whether a material (None: Blender's default surface) is shaded by Blender's lights or world."""
    if material is None or material.node_tree is None:
        return True
    if bpy.app.version < (5, 0, 0) and not material.use_nodes:  # drawn with its own lit surface
        return True
    return _lit_output(material.node_tree, "ShaderNodeOutputMaterial")


def scene_takes_light(bscene) -> bool:
    """Whether any object of `bscene` or its world's volume is shaded by Blender's lights or world."""
    world = bscene.world
    if world is not None and world.node_tree is not None:
        output = next((n for n in world.node_tree.nodes if n.bl_idname == "ShaderNodeOutputWorld"), None)
        if output is not None and output.inputs["Volume"].is_linked:
            return True
    for obj in bscene.objects:
        if obj.type in UNDRAWN:
            continue
        slots = obj.material_slots
        if not slots or any(material_takes_light(slot.material) for slot in slots):
            return True
    return False


def skip_unused_lighting(bscene) -> None:
    """EEVEE settings for a scene nothing in which takes Blender's light (`scene_takes_light` false):
    no shadow maps, the world's light probe at its smallest size; the image is the same to the bit
    (tests/test_blender_scene.py). Both are EEVEE's fixed cost of every render on llvmpipe."""
    bscene.eevee.use_shadows = False
    if bscene.world is not None:
        bscene.world.probe_resolution = min(
            bpy.types.World.bl_rna.properties["probe_resolution"].enum_items.keys(), key=int
        )
