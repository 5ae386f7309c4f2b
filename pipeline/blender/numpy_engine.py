"""The NumPy reference renderer on what Blender holds: the evaluated depsgraph -> scene model ->
foundation rasterizer. Used by the extension's render engine and by headless `.blend` renders."""

from ..raster import render
from .extract import scene_from_depsgraph


def render_size(bscene):
    r = bscene.render
    scale = r.resolution_percentage / 100
    return max(1, int(r.resolution_x * scale)), max(1, int(r.resolution_y * scale))


def render_depsgraph(depsgraph, progress=lambda fraction, stage: None, cancelled=lambda: False):
    """The (H, W, 4) premultiplied scene-linear image of an evaluated depsgraph, or None when
    cancelled. `progress(fraction, stage)` reports each stage."""
    bscene = depsgraph.scene
    width, height = render_size(bscene)
    progress(0.0, "Reading the scene")
    model = scene_from_depsgraph(depsgraph, width, height, transparent=bscene.render.film_transparent)
    if cancelled():
        return None
    progress(0.3, f"Rasterizing {sum(len(o.mesh.triangles) for o in model.objects)} triangles")
    image = render(model)
    progress(1.0, "Done")
    return image
