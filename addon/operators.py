"""Operators: convert a material to an Ombrage material, set objects' shading mode (both undoable,
leaving the user's own nodes, materials and modifiers in place), and the MIP / wrap preview.
All are in F3 search."""

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from ..pipeline.blender import materials, shading
from ..pipeline.blender.extract import mesh_from_evaluated, ombrage_node
from ..pipeline.blender.mipmaps import use_mip_levels
from ..pipeline.blender.textures import MAP_LABELS, read_map, show_image
from ..pipeline.texture.density import texels_per_unit
from ..pipeline.texture.preview import preview
from ..pipeline.texture.texture import MIN_FILTERS
from ..pipeline.texture.wrap import WRAP_MODES
from .views import MODEL_ITEMS, SHADING_ITEMS, geometry_object, shading_targets

PREVIEW_IMAGE = "Ombrage MIP / Wrap Preview"


class OMBRAGE_OT_convert_material(bpy.types.Operator):
    """Make the active material an Ombrage material: base colour -> p_d and p_a, specular and
    roughness -> p_s and n, alpha -> t (its Principled BSDF stays in the node tree)"""

    bl_idname = "ombrage.convert_material"
    bl_label = "Convert to Ombrage Material"
    bl_options = {"REGISTER", "UNDO"}

    model: EnumProperty(name="Model", items=MODEL_ITEMS, default="blinn_phong")

    @classmethod
    def poll(cls, context):
        return geometry_object(context) is not None

    def execute(self, context):
        obj = context.object
        material = obj.active_material
        if material is None:
            material = bpy.data.materials.new(f"{obj.name} Ombrage")
            if obj.material_slots:
                obj.active_material = material
            else:
                obj.data.materials.append(material)
        if ombrage_node(material) is not None:
            self.report({"INFO"}, f"'{material.name}' already is an Ombrage material")
            return {"CANCELLED"}
        materials.convert(material, self.model, context.scene)
        self.report({"INFO"}, f"'{material.name}' is now an Ombrage material ({self.model})")
        return {"FINISHED"}


class OMBRAGE_OT_set_shading(bpy.types.Operator):
    """Set the course's shading mode (flat, Gouraud, Phong) of the selected objects"""

    bl_idname = "ombrage.set_shading"
    bl_label = "Set Shading Mode"
    bl_options = {"REGISTER", "UNDO"}

    mode: EnumProperty(name="Mode", items=SHADING_ITEMS, default="phong")

    @classmethod
    def poll(cls, context):
        return bool(shading_targets(context))

    def execute(self, context):
        targets = shading_targets(context)
        for obj in targets:
            shading.set_shading(obj, self.mode, context.scene)
        self.report({"INFO"}, f"{len(targets)} object(s) set to {self.mode} shading")
        return {"FINISHED"}


class OMBRAGE_OT_texture_preview(bpy.types.Operator):
    """Render a receding checker plane and a tilted quad with UVs outside [0, 1] for each chosen
    filter and wrap mode with the NumPy engine (OpenGL's exact rules), into the image
    "Ombrage MIP / Wrap Preview" (open it in the Image Editor)"""

    bl_idname = "ombrage.texture_preview"
    bl_label = "MIP / Wrap Preview"
    bl_options = {"REGISTER"}

    filters: EnumProperty(name="Filters", options={"ENUM_FLAG"}, default={"nearest", "linear_mipmap_linear"},
                          items=[(f, f.replace("_", " ").title(), f"Minification filter {f.upper()}") for f in MIN_FILTERS])
    wraps: EnumProperty(name="Wrap Modes", options={"ENUM_FLAG"}, default=set(WRAP_MODES),
                        items=[(w, w.replace("_", " ").title(), f"Wrap mode {w.upper()}") for w in WRAP_MODES])
    levels: BoolProperty(name="Show MIP Levels", description="Tint the plane by the MIP level each pixel reads")
    size: IntProperty(name="Tile Size", default=256, min=64, max=1024)

    def execute(self, context):
        filters = [f for f in MIN_FILTERS if f in self.filters]
        wraps = [w for w in WRAP_MODES if w in self.wraps]
        if not filters or not wraps:
            self.report({"ERROR"}, "choose at least one filter and one wrap mode")
            return {"CANCELLED"}
        image = show_image(PREVIEW_IMAGE, preview(filters, wraps, self.size, show_levels=self.levels), context)
        self.report({"INFO"}, f"{image.name}: {len(filters)} filter(s) × {len(wraps)} wrap mode(s)")
        return {"FINISHED"}


class OMBRAGE_OT_build_mip_levels(bpy.types.Operator):
    """Build the MIP pyramid of a texture map of the active material (the NumPy box filter) as
    images, and read it at a level of detail set by a slider or computed from the camera distance
    and the texel density"""

    bl_idname = "ombrage.build_mip_levels"
    bl_label = "Build MIP Levels"
    bl_options = {"REGISTER", "UNDO"}

    kind: EnumProperty(name="Map", items=[(k, k.title(), f"The {k} map") for k in MAP_LABELS], default="diffuse")
    mode: EnumProperty(name="Level", items=[("AUTO", "Automatic", "From the view distance and the texel density"),
                                            ("SLIDER", "Slider", "A fixed level of detail λ")], default="AUTO")
    level: FloatProperty(name="λ", default=0.0, min=-4.0, max=16.0, description="Level of detail for the slider")
    show_levels: BoolProperty(name="Show Levels", description="Tint by the MIP level read, blended for *_MIPMAP_LINEAR")

    @classmethod
    def poll(cls, context):
        return context.object is not None and ombrage_node(context.object.active_material) is not None

    def execute(self, context):
        obj, material = context.object, context.object.active_material
        node = ombrage_node(material)
        texture_map = read_map(node, self.kind, {})
        if texture_map is None:
            self.report({"ERROR"}, f"material '{material.name}': no {self.kind} map to build levels for")
            return {"CANCELLED"}
        density = None
        if self.mode == "AUTO":
            mesh = mesh_from_evaluated(obj.evaluated_get(context.evaluated_depsgraph_get()))
            if mesh.uvs is None:
                self.report({"ERROR"}, f"object '{obj.name}': no UV map to measure the texel density on")
                return {"CANCELLED"}
            m = np.array(obj.matrix_world)
            corners = mesh.positions[mesh.triangles] @ m[:3, :3].T + m[:3, 3]
            density = texels_per_unit(corners, mesh.uvs, *texture_map.texture.size)
        use_mip_levels(material, self.kind, level=self.level if self.mode == "SLIDER" else None, texels_per_unit=density,
                       show_levels=self.show_levels)
        levels = len(texture_map.texture.levels)
        self.report({"INFO"}, f"'{material.name}': {levels} levels" + (f", {density:.1f} texels per unit" if density else ""))
        return {"FINISHED"}


def object_menu(self, context):
    self.layout.operator_menu_enum(OMBRAGE_OT_set_shading.bl_idname, "mode", text="Ombrage Shading Mode")


def material_menu(self, context):
    self.layout.operator(OMBRAGE_OT_convert_material.bl_idname)


def image_menu(self, context):
    self.layout.operator(OMBRAGE_OT_texture_preview.bl_idname)


CLASSES = (OMBRAGE_OT_convert_material, OMBRAGE_OT_set_shading, OMBRAGE_OT_texture_preview, OMBRAGE_OT_build_mip_levels)
MENUS = ((bpy.types.VIEW3D_MT_object, object_menu), (bpy.types.MATERIAL_MT_context_menu, material_menu),
         (bpy.types.IMAGE_MT_image, image_menu))


def register():
    for menu, draw in MENUS:
        menu.append(draw)


def unregister():
    for menu, draw in MENUS:
        menu.remove(draw)
