"""Properties-editor panels: the Ombrage material, light, world and object shading settings."""

import bpy

from ..pipeline.blender.extract import LIGHT_TYPES, RAYCAST, ombrage_node
from ..pipeline.blender.groups import MATERIAL_INPUTS, TERM_NAMES
from ..pipeline.blender.textures import MAP_LABELS
from .operators import OMBRAGE_OT_build_mip_levels, OMBRAGE_OT_convert_material
from .views import geometry_object


class _Properties:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"


class OMBRAGE_PT_material(_Properties, bpy.types.Panel):
    bl_label = "Ombrage"
    bl_context = "material"

    @classmethod
    def poll(cls, context):
        return geometry_object(context) is not None

    def draw(self, context):
        layout = self.layout
        material = context.material
        node = ombrage_node(material)
        if node is None:
            layout.operator(OMBRAGE_OT_convert_material.bl_idname, icon="SHADING_RENDERED")
            return
        layout.use_property_split = True
        layout.prop(material, "ombrage_model")
        row = layout.row(heading="Terms", align=True)
        for name in TERM_NAMES:
            row.prop(material, f"ombrage_{name}", toggle=True)
        if getattr(material, "ombrage_specular"):
            layout.prop(material, "ombrage_law")
        column = layout.column()
        for _, label, *_ in MATERIAL_INPUTS:
            column.prop(node.inputs[label], "default_value", text=label)
        if any(node.inputs[label].is_linked for label in MAP_LABELS.values()):
            layout.operator(OMBRAGE_OT_build_mip_levels.bl_idname, icon="TEXTURE")


class OMBRAGE_PT_light(_Properties, bpy.types.Panel):
    bl_label = "Ombrage"
    bl_context = "data"

    @classmethod
    def poll(cls, context):
        return context.light is not None

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        light = context.light
        if light.type not in LIGHT_TYPES:
            layout.label(text="The course has point, sun and spot lights", icon="INFO")
            return
        props = light.ombrage
        layout.prop(light, "color")
        layout.prop(props, "intensity")
        if light.type != "SUN":
            layout.prop(props, "attenuation")
        if light.type == "SPOT":
            layout.prop(light, "spot_size", text="Cone Angle (2 × half-angle)")
            layout.prop(props, "concentration")
        if light.type != "SUN":
            layout.prop(light, "shadow_soft_size", text="Radius (soft shadows, §10.2)")
            layout.prop(props, "shadow_samples")
            layout.prop(props, "halo")
            column = layout.column()
            column.active = props.halo
            column.prop(props, "halo_radius")
            column.prop(props, "halo_strength")


class OMBRAGE_PT_world(_Properties, bpy.types.Panel):
    bl_label = "Ombrage Ambient Light"
    bl_context = "world"

    @classmethod
    def poll(cls, context):
        return context.world is not None

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(context.world.ombrage, "ambient_color")
        layout.prop(context.world.ombrage, "ambient_intensity")


class OMBRAGE_PT_object(_Properties, bpy.types.Panel):
    bl_label = "Ombrage Shading"
    bl_context = "object"

    @classmethod
    def poll(cls, context):
        return geometry_object(context) is not None

    def draw(self, context):
        self.layout.prop(context.object, "ombrage_shading", expand=True)


class OMBRAGE_PT_render(_Properties, bpy.types.Panel):
    """The course's render method, for the Ombrage engine and the Cycles node groups alike."""

    bl_label = "Ombrage"
    bl_context = "render"

    @classmethod
    def poll(cls, context):
        return context.scene is not None

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        props = context.scene.ombrage
        layout.prop(props, "supersample")
        layout.prop(props, "method")
        column = layout.column()
        column.active = props.method == "raytrace"
        column.prop(props, "max_depth")
        column.prop(props, "shadows")
        column.prop(props, "seed")
        if props.method == "raytrace" and props.shadows and not RAYCAST:
            layout.label(text="Cycles casts shadow rays from Blender 5.3 (Raycast node)", icon="INFO")


CLASSES = (OMBRAGE_PT_material, OMBRAGE_PT_light, OMBRAGE_PT_world, OMBRAGE_PT_object, OMBRAGE_PT_render)
