"""UI properties that are views, not copies: each reads and writes the one place its value lives
(the material's Ombrage node, the object's shading modifier), so nothing can drift."""

import bpy
from bpy.props import BoolProperty, EnumProperty

from ..pipeline.blender import materials, shading
from ..pipeline.blender.extract import GEOMETRY_TYPES, material_variant, ombrage_node, shading_mode
from ..pipeline.blender.groups import LAW_LABELS, MODEL_LABELS, TERM_NAMES
from ..pipeline.models import SPECULAR_LAWS
from ..pipeline.scene import SHADING_MODES

MODEL_ITEMS = [
    ("ambient", MODEL_LABELS["ambient"], "I = e + p_a·I_a (§5.1)"),
    ("diffuse", MODEL_LABELS["diffuse"], "Lambert: I = e + Σ p_d·I_l·max(0, N·L) (§5.2)"),
    ("ambient_diffuse", MODEL_LABELS["ambient_diffuse"], "I = e + p_a·I_a + Σ p_d·I_l·max(0, N·L) (§5.3)"),
    ("phong", MODEL_LABELS["phong"], "Adds p_s·I_l·max(0, R·V)^n (§5.5)"),
    ("blinn_phong", MODEL_LABELS["blinn_phong"], "Adds p_s·I_l·max(0, N·H)^n (§5.6)"),
]
LAW_ITEMS = [(law, LAW_LABELS[law], f"Specular law of the {LAW_LABELS[law]} model") for law in SPECULAR_LAWS]
SHADING_ITEMS = [
    ("flat", "Flat", "One evaluation per face, at its centroid with its normal (§6.1)"),
    ("gouraud", "Gouraud", "Evaluated at the vertices, colours interpolated (§6.2)"),
    ("phong", "Phong", "Normals interpolated, evaluated per pixel (§6.3)"),
]
TERM_TIPS = {"emission": "Emission e", "ambient": "Ambient term p_a·I_a",
             "diffuse": "Diffuse term p_d·I_l·max(0, N·L)", "specular": "Specular term p_s·I_l·spec"}


def geometry_object(context):
    """The active object if it has geometry the course can shade, else None (panels' and
    operators' poll)."""
    obj = context.object
    return obj if obj is not None and obj.type in GEOMETRY_TYPES else None


def shading_targets(context):
    """The selected objects with geometry, or the active one when nothing is selected."""
    return [o for o in (context.selected_objects or [context.object]) if o is not None and o.type in GEOMETRY_TYPES]


def _node(material):
    node = ombrage_node(material)
    if node is None:
        raise ValueError(f"material '{material.name}' is not an Ombrage material")
    return node


def _variant_index(items, value):
    return next(i for i, item in enumerate(items) if item[0] == value)


def _get_model(self):
    node = ombrage_node(self)
    return _variant_index(MODEL_ITEMS, material_variant(node)[0]) if node else 0


def _set_model(self, index):
    materials.set_model(_node(self), MODEL_ITEMS[index][0])


def _get_law(self):
    node = ombrage_node(self)
    return _variant_index(LAW_ITEMS, material_variant(node)[2]) if node else 0


def _set_law(self, index):
    model, terms, _ = material_variant(_node(self))
    materials.set_model(_node(self), model, terms, LAW_ITEMS[index][0])


def _term(name):
    def get(self):
        node = ombrage_node(self)
        return bool(node) and getattr(material_variant(node)[1], name)

    def set(self, value):
        materials.set_terms(_node(self), **{name: value})

    return BoolProperty(name=name.title(), description=TERM_TIPS[name], get=get, set=set)


def _get_shading(self):
    return SHADING_MODES.index(shading_mode(self))


def _set_shading(self, index):
    shading.set_shading(self, SHADING_ITEMS[index][0])


PROPERTIES = {
    bpy.types.Material: {
        "ombrage_model": EnumProperty(name="Model", items=MODEL_ITEMS, get=_get_model, set=_set_model,
                                      description="The course's illumination model"),
        "ombrage_law": EnumProperty(name="Specular Law", items=LAW_ITEMS, get=_get_law, set=_set_law,
                                    description="Phong (R·V) or Blinn-Phong (N·H) highlight"),
        **{f"ombrage_{name}": _term(name) for name in TERM_NAMES},
    },
    bpy.types.Object: {
        "ombrage_shading": EnumProperty(name="Shading", items=SHADING_ITEMS, get=_get_shading, set=_set_shading,
                                        description="The course's shading mode for this object (§6)"),
    },
}


def register():
    for owner, props in PROPERTIES.items():
        for name, prop in props.items():
            setattr(owner, name, prop)


def unregister():
    for owner, props in PROPERTIES.items():
        for name in props:
            if hasattr(owner, name):
                delattr(owner, name)
