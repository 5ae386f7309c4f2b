"""Render > Bake Ombrage Light Map (and F3): the radiosity solution (course §6) baked into a new
light-map UV map and a new image per selected object, added to its Ombrage materials (course §9.3)
so every engine, EEVEE's viewport included, shows the indirect light. Undoable; the artist's UV
maps, images and shared materials are kept."""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from ..pipeline.blender.lightmaps import LightMapError, bake_light_maps
from ..pipeline.radiosity.elements import RadiosityError
from ..pipeline.scene import FORM_FACTOR_METHODS, Radiosity, SceneError
from ..pipeline.validate import (
    ELEMENT_RAYS,
    HEMICUBE_RESOLUTIONS,
    MAX_BOUNCES,
    MAX_FORM_FACTOR_RAYS,
    validate_radiosity,
)

DEFAULTS = Radiosity()
FORM_FACTORS = {
    "hemicube": ("Hemicube", "Each patch draws every element onto a hemicube (Cohen & Greenberg 1985)"),
    "rays": ("Rays", "Lambert's contour integral of the patch at each element, with shadow rays"),
    "stochastic": (
        "Stochastic",
        "Every element shoots as a patch, casting cosine-distributed rays (the fastest for many elements; "
        "emitters by rays)",
    ),
}


class OMBRAGE_OT_bake_light_map(bpy.types.Operator):
    """Solve the scene's radiosity (its Ombrage materials' p_d and emission, its lights as first
    shooters) and bake each selected mesh's light map (ρ·H, the indirect light) into a new UV map
    and a new image, added to its Ombrage materials' result"""

    bl_idname = "ombrage.bake_light_map"
    bl_label = "Bake Ombrage Light Map"
    bl_options = {"REGISTER", "UNDO"}

    patch_size: FloatProperty(
        name="Patch Size",
        default=DEFAULTS.patch_size,
        min=0.0,
        subtype="DISTANCE",
        description="Longest patch edge (0: the scene's bounding-box diagonal / 8)",
    )
    element_size: FloatProperty(
        name="Element Size",
        default=DEFAULTS.element_size,
        min=0.0,
        subtype="DISTANCE",
        description="Longest element edge, where light is received (0: a quarter patch)",
    )
    threshold: FloatProperty(
        name="Threshold",
        default=DEFAULTS.threshold,
        min=1e-8,
        max=1.0,
        description="Stop when the unshot power is below this share of the power put in",
    )
    form_factors: EnumProperty(
        name="Form Factors",
        items=[(m, *FORM_FACTORS[m]) for m in FORM_FACTOR_METHODS],
        default=DEFAULTS.form_factors,
        description="How the share of a patch's light reaching each element is computed",
    )
    hemicube: IntProperty(
        name="Hemicube Resolution",
        default=DEFAULTS.hemicube,
        min=HEMICUBE_RESOLUTIONS[0],
        max=HEMICUBE_RESOLUTIONS[1],
        description="Pixels across the hemicube's top face (even)",
    )
    rays: IntProperty(
        name="Shadow Rays",
        default=DEFAULTS.rays,
        min=1,
        max=MAX_FORM_FACTOR_RAYS,
        description="Shadow rays per element and patch (form factors by rays, and the emitters' with stochastic)",
    )
    element_rays: IntProperty(
        name="Rays per Element",
        default=DEFAULTS.element_rays,
        min=ELEMENT_RAYS[0],
        max=ELEMENT_RAYS[1],
        description="Rays each element casts when it shoots (stochastic form factors): fewer are faster and noisier",
    )
    limit_bounces: BoolProperty(
        name="Limit Bounces",
        default=DEFAULTS.bounces is not None,
        description="Stop after a number of reflections (as Cycles' Max Bounces) instead of all of them",
    )
    bounces: IntProperty(
        name="Bounces",
        default=DEFAULTS.bounces or 0,
        min=0,
        max=MAX_BOUNCES,
        description="Reflections after the first (0: the direct light only)",
    )
    texels_per_unit: FloatProperty(
        name="Texels per Unit",
        default=0.0,
        min=0.0,
        max=1e6,
        description="Light-map density (0: 512 texels along the scene's diagonal)",
    )
    padding: IntProperty(
        name="Padding", default=2, min=1, max=64, description="Texels between charts, dilated so no seam bleeds"
    )

    @classmethod
    def poll(cls, context):
        return any(o.type == "MESH" for o in context.selected_objects)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        stochastic = self.form_factors == "stochastic"
        for name, used in (
            ("patch_size", not stochastic or self.element_size == 0),  # stochastic: elements are patches
            ("element_size", True),
            ("threshold", True),
            ("form_factors", True),
            ("hemicube", self.form_factors == "hemicube"),
            ("rays", self.form_factors != "hemicube"),
            ("element_rays", stochastic),
        ):
            row = layout.row()
            row.active = used
            row.prop(self, name)
        layout.prop(self, "limit_bounces")
        row = layout.row()
        row.active = self.limit_bounces
        row.prop(self, "bounces")
        layout.prop(self, "texels_per_unit")
        layout.prop(self, "padding")

    def settings(self) -> Radiosity:
        """The radiosity settings the operator's properties give."""
        return Radiosity(
            patch_size=self.patch_size,
            element_size=self.element_size,
            threshold=self.threshold,
            form_factors=self.form_factors,
            hemicube=self.hemicube,
            rays=self.rays,
            element_rays=self.element_rays,
            bounces=self.bounces if self.limit_bounces else None,
        )

    def execute(self, context):
        objects = [o for o in context.selected_objects if o.type == "MESH"]
        settings = self.settings()
        try:
            validate_radiosity(settings)
        except SceneError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        wm = context.window_manager
        wm.progress_begin(0, 100)
        try:
            baked = bake_light_maps(
                context,
                objects,
                settings,
                self.texels_per_unit,
                self.padding,
                lambda fraction: wm.progress_update(int(100 * fraction)),
            )
        except (LightMapError, RadiosityError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        for b in baked:
            for note in b.notes:
                self.report({"WARNING"}, f"{b.obj.name}: {note}")
            self.report(
                {"INFO"},
                f"{b.obj.name}: light map '{b.image.name}' ({b.image.size[0]} × {b.image.size[1]}) "
                f"on UV map '{b.uv_map}'",
            )
        return {"FINISHED"}


def render_menu(self, context):
    self.layout.operator(OMBRAGE_OT_bake_light_map.bl_idname)


CLASSES = (OMBRAGE_OT_bake_light_map,)


def register():
    bpy.types.TOPBAR_MT_render.append(render_menu)


def unregister():
    bpy.types.TOPBAR_MT_render.remove(render_menu)
