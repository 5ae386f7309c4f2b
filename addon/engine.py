"""The render engine "Ombrage (NumPy reference)" in Blender's engine menu."""

import bpy

from ..pipeline.blender.numpy_engine import render_depsgraph, render_size

ENGINE_ID = "OMBRAGE_NUMPY"


class OmbrageRenderEngine(bpy.types.RenderEngine):
    """The course's models evaluated by Ombrage's NumPy rasterizer."""

    bl_idname = ENGINE_ID
    bl_label = "Ombrage (NumPy reference)"
    bl_use_preview = False
    bl_use_postprocess = True

    def render(self, depsgraph):
        def progress(fraction, stage):
            self.update_progress(fraction)
            self.update_stats("Ombrage", stage)

        image = render_depsgraph(depsgraph, progress, self.test_break)
        if image is None:
            return
        width, height = render_size(depsgraph.scene)
        result = self.begin_result(0, 0, width, height)
        # Blender's rows run bottom to top.
        result.layers[0].passes["Combined"].rect = image[::-1].reshape(-1, 4)
        self.end_result(result)


# Built-in panels that are engine-neutral (dimensions, output, camera, light colour …) list the
# engines they show for; the idiom from Blender's engine template adds ours next to its own.
def _compatible_panels():
    return [p for p in bpy.types.Panel.__subclasses__() if "BLENDER_RENDER" in getattr(p, "COMPAT_ENGINES", ())]


def register():
    for panel in _compatible_panels():
        panel.COMPAT_ENGINES.add(ENGINE_ID)


def unregister():
    for panel in _compatible_panels():
        panel.COMPAT_ENGINES.discard(ENGINE_ID)
