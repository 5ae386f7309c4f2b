"""Export a Blender scene to USD: geometry, cameras and lights by Blender's own exporter, then
Ombrage's materials and course parameters added with usd-core (pipeline.usd.write)."""

from pathlib import Path

import bpy

from ..usd import STAGE_SUFFIXES
from ..usd.write import annotate
from . import properties, sync
from .extract import scene_from_depsgraph
from .numpy_engine import render_size



def export_usd(bscene, path):
    """Write `bscene` to the stage at `path` (.usda, .usdc or .usd)."""
    path = Path(path).resolve()
    if path.suffix not in STAGE_SUFFIXES:
        raise OSError(f"{path}: a USD stage ends in {', '.join(STAGE_SUFFIXES)}")
    properties.register()
    sync.sync(bscene)
    path.parent.mkdir(parents=True, exist_ok=True)
    with bpy.context.temp_override(scene=bscene):
        result = bpy.ops.wm.usd_export(filepath=str(path), xform_op_mode="MAT", evaluation_mode="RENDER",
                                       export_materials=True, generate_preview_surface=True,
                                       convert_world_material=False, export_textures_mode="KEEP",
                                       root_prim_path="/root", export_animation=False)
    if "FINISHED" not in result:
        raise OSError(f"{path}: Blender's USD exporter failed")
    depsgraph = bscene.view_layers[0].depsgraph
    depsgraph.update()
    model = scene_from_depsgraph(depsgraph, *render_size(bscene), transparent=bscene.render.film_transparent)
    hidden = [o.name for o in bscene.objects if "ombrage_halo" in o]
    annotate(path, model, bscene.camera.name if bscene.camera else None, hidden)
    return path
