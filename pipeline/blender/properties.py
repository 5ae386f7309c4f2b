"""The course's light, world and render parameters Blender lacks, as PropertyGroups on the light,
world and scene data (the data schema, registered by the extension and by headless runs alike).

A light's colour is Blender's own `light.color`; its position, direction and cone half-angle
(`spot_size / 2`) come from the light object. Material values live in the material's Ombrage
node group inputs (`pipeline.blender.groups`), not here.
"""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty, PointerProperty


def _touch(self, context):
    # A changed value re-runs the sync, which writes it into every Ombrage node group.
    self.id_data.update_tag()


class OmbrageLight(bpy.types.PropertyGroup):
    intensity: FloatProperty(name="Intensity", default=1.0, min=0.0, soft_max=10.0, update=_touch,
                             description="I_l: the light's intensity, times its colour (independent of Watts)")
    attenuation: FloatVectorProperty(name="Attenuation", size=3, default=(1.0, 0.0, 0.0), min=0.0, update=_touch,
                                     description="k_c, k_l, k_q: F = min(1, 1/(k_c + k_l·d + k_q·d²)) (§5.7)")
    concentration: FloatProperty(name="Concentration", default=1.0, min=0.0, soft_max=128.0, update=_touch,
                                 description="p: spot falloff S = max(0, −L·D)^p inside the cone (§5.7)")
    halo: BoolProperty(name="Halo", default=False, update=_touch,
                       description="A glowing sphere around the light (§5.9)")
    halo_radius: FloatProperty(name="Radius", default=0.5, min=1e-4, soft_max=10.0, unit="LENGTH", update=_touch,
                               description="R: the halo sphere's radius")
    halo_strength: FloatProperty(name="Strength", default=1.0, min=0.0, soft_max=10.0, update=_touch,
                                 description="Halo radiance: strength·I_l·c/(2R) for a chord of length c")
    shadow_samples: IntProperty(name="Shadow Samples", default=16, min=1, soft_max=256,
                                description="Ray tracing: samples over the light's disc (its radius is Blender's "
                                            "light radius) for soft shadows (§10.2)")


class OmbrageWorld(bpy.types.PropertyGroup):
    ambient_color: FloatVectorProperty(name="Ambient Colour", subtype="COLOR", size=3, default=(1.0, 1.0, 1.0),
                                       min=0.0, soft_max=1.0, update=_touch,
                                       description="Colour of the ambient light I_a (§5.1)")
    ambient_intensity: FloatProperty(name="Ambient Intensity", default=0.0, min=0.0, soft_max=10.0, update=_touch,
                                     description="I_a = colour × intensity: light reaching every point (§5.1)")


class OmbrageScene(bpy.types.PropertyGroup):
    supersample: IntProperty(name="Supersampling", default=1, min=1, soft_max=8,
                             description="N×N samples per pixel, box filtered (1: one sample at the pixel centre). "
                                         "Cycles and EEVEE comparisons take N² samples over the pixel")
    method: EnumProperty(name="Method", default="raster", update=_touch,
                         items=[("raster", "Rasterization", "The course's rasterizer (§6–§9)"),
                                ("raytrace", "Ray Tracing", "Whitted ray tracing (§10): shadows, reflection, "
                                                            "refraction; Cycles casts the same shadow rays with the "
                                                            "Raycast node (Blender 5.3 and later)")])
    max_depth: IntProperty(name="Max Depth", default=5, min=0, soft_max=16,
                           description="Ray tracing: reflection and refraction bounces (Cycles' glossy and "
                                       "transmission bounces follow it)")
    shadows: BoolProperty(name="Shadows", default=True, update=_touch,
                          description="Ray tracing: a shadow ray to every light (§10.2)")
    seed: IntProperty(name="Seed", default=0, min=0, description="Ray tracing: soft-shadow sampling")


CLASSES = (OmbrageLight, OmbrageWorld, OmbrageScene)
OWNERS = ((bpy.types.Light, OmbrageLight), (bpy.types.World, OmbrageWorld), (bpy.types.Scene, OmbrageScene))


def register():
    """Register the schema unless it already is (the extension and a headless run may both ask)."""
    if hasattr(bpy.types.Light, "ombrage"):
        return
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    for owner, cls in OWNERS:
        owner.ombrage = PointerProperty(type=cls)


def unregister():
    for owner, _ in OWNERS:
        if hasattr(owner, "ombrage"):
            del owner.ombrage
    for cls in reversed(CLASSES):
        if cls.is_registered:
            bpy.utils.unregister_class(cls)
