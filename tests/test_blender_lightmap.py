"""Bake Ombrage Light Map in Blender (course §9.3): a floor and a wall under a point light get each a
new light-map UV map and a new image of the indirect light, added to their Ombrage materials; the
NumPy engine, Cycles and EEVEE then render the scene alike within the equality thresholds of
tests/test_blender_equality.py, the light map showing where only interreflection lights the wall.
Nothing of the artist's is lost: a shared material is copied, a mesh without an Ombrage material
is refused in one line."""

import numpy as np
import pytest

from ombrage.pipeline.blender.extract import foreach_array
from ombrage.pipeline.blender.groups import ombrage_node
from ombrage.pipeline.blender.maps import map_source
from ombrage.pipeline.radiosity.lightmap import LIGHT_MAP_UV
from ombrage.pipeline.recipe import look_at
from ombrage.pipeline.scene import ENGINES, Ambient, Camera, Light, Material, Mesh, Object, RenderSettings, Scene

from blender_helpers import assert_equal, blender_scene, bpy, engine_image

pytestmark = pytest.mark.bpy


@pytest.fixture
def extension():
    import ombrage

    ombrage.register()
    yield ombrage
    ombrage.unregister()


def _quad(origin, u, v):
    o, u, v = (np.asarray(x, float) for x in (origin, u, v))
    return Mesh([o, o + u, o + u + v, o + v], [[0, 1, 2], [0, 2, 3]])


def _model():
    """A floor under a spot light (50°, 1 above the floor, 1.5 before the wall) that lights the floor
    only, and a wall behind it lit by what the floor reflects and nothing else."""
    white = Material(name="white", model="diffuse", diffuse=np.array([0.8, 0.7, 0.6]))
    floor = Object("floor", _quad([-2, -1, 0], [4, 0, 0], [0, 3, 0]), materials=[white])
    wall = Object("wall", _quad([-2, 2, 0], [4, 0, 0], [0, 0, 2]), materials=[white])
    light = Light(
        type="spot",
        position=np.array([0.0, 0.5, 1.0]),
        direction=np.array([0.0, 0.0, -1.0]),
        spot_angle=np.radians(50),
        spot_exponent=1.0,
        intensity=1.5,
    )
    camera = Camera(
        matrix=look_at(np.array([0.0, -5.0, 2.5]), np.array([0.0, 1.0, 0.6]), np.array([0, 0, 1.0])),
        fov=np.radians(50),
        clip_start=0.1,
        clip_end=50,
    )
    return Scene(
        render=RenderSettings(64, 48, np.zeros(3)),
        camera=camera,
        ambient=Ambient(intensity=0.0),
        lights=[light],
        objects=[floor, wall],
    )


def test_baked_light_map_renders_alike_in_numpy_cycles_and_eevee(extension):
    bscene = blender_scene(_model())
    floor, wall = bpy.data.objects["floor"], bpy.data.objects["wall"]
    wall.material_slots[0].material = floor.material_slots[0].material  # one material, shared
    shared = floor.material_slots[0].material
    before = engine_image(bscene, "numpy")
    for obj in bpy.data.objects:
        obj.select_set(obj.type == "MESH")
    assert bpy.ops.ombrage.bake_light_map(patch_size=0.5, texels_per_unit=16.0) == {"FINISHED"}
    for obj in (floor, wall):
        assert LIGHT_MAP_UV in obj.data.uv_layers
        uv = foreach_array(obj.data.uv_layers[LIGHT_MAP_UV].uv, "vector", 2)
        assert ((uv >= 0) & (uv <= 1)).all()
        material = obj.material_slots[0].material
        source, blend = map_source(ombrage_node(material), "light")
        assert blend == "add" and source.ombrage_texture.uv_map == LIGHT_MAP_UV
        assert source.ombrage_texture.image.name == f"{obj.name} Light Map"
    # the floor, baked first, got a copy of the material it shared; the wall, its last user, keeps it
    assert floor.material_slots[0].material is not shared and wall.material_slots[0].material is shared
    texels = np.array(bpy.data.images["wall Light Map"].pixels[:]).reshape(-1, 4)[:, :3]
    assert texels.max() > 0.02  # the floor's reflected light
    images = {e: engine_image(bscene, e) for e in ENGINES}
    # the wall is lit by the light map alone: black before, bright after
    gain = images["numpy"][..., :3].sum(-1) - before[..., :3].sum(-1)
    assert gain.max() > 0.05 and (gain > -1e-6).all()
    assert_equal("baked light map", images)


def test_a_mesh_without_an_ombrage_material_is_refused_in_one_line(extension):
    blender_scene(_model())
    plain = bpy.data.objects.new("plain", bpy.data.meshes["floor"].copy())
    bpy.context.scene.collection.objects.link(plain)
    plain.data.materials.clear()
    plain.data.materials.append(bpy.data.materials.new("painted"))
    for obj in bpy.data.objects:
        obj.select_set(obj is plain)
    with pytest.raises(RuntimeError, match="object 'plain': no Ombrage material to read a light map"):
        bpy.ops.ombrage.bake_light_map()
    assert LIGHT_MAP_UV not in plain.data.uv_layers


def test_the_operator_is_searchable_and_undoable(extension):
    rna = bpy.ops.ombrage.bake_light_map.get_rna_type()
    assert rna.name == "Bake Ombrage Light Map" and rna.description
    assert all(p.description for p in rna.properties if p.identifier != "rna_type")
    from ombrage.addon.bake_operators import OMBRAGE_OT_bake_light_map

    assert {"REGISTER", "UNDO"} <= OMBRAGE_OT_bake_light_map.bl_options


class _Layout:
    """What a redo panel's draw() asks of its layout: each property drawn, and whether active then."""

    def __init__(self, drawn=None):
        self.active, self.use_property_split, self.drawn = True, False, {} if drawn is None else drawn

    def row(self):
        return _Layout(self.drawn)

    def prop(self, owner, name):
        self.drawn[name] = self.active


def test_the_redo_panel_greys_out_what_the_form_factors_do_not_use(extension):
    from types import SimpleNamespace

    from ombrage.addon.bake_operators import OMBRAGE_OT_bake_light_map

    rna = {p.identifier for p in bpy.ops.ombrage.bake_light_map.get_rna_type().properties} - {"rna_type"}
    expected = {
        "hemicube": {"hemicube": True, "rays": False, "element_rays": False},
        "rays": {"hemicube": False, "rays": True, "element_rays": False},
        "stochastic": {"hemicube": False, "rays": True, "element_rays": True},
    }
    for method, active in expected.items():
        for limit in (False, True):
            for element_size in (0.0, 0.25):
                layout = _Layout()
                op = SimpleNamespace(layout=layout, form_factors=method, limit_bounces=limit, element_size=element_size)
                OMBRAGE_OT_bake_light_map.draw(op, bpy.context)
                assert set(layout.drawn) == rna  # every property is drawn
                assert {name: layout.drawn[name] for name in active} == active, method
                assert layout.drawn["bounces"] is limit
                # stochastic: the patch size only sets the default element size
                assert layout.drawn["patch_size"] is (method != "stochastic" or element_size == 0)


def test_stochastic_form_factors_bake_the_light_the_hemicube_bakes(extension):
    """The wall's light map (lit only by the floor's reflection) baked with stochastic rays from the
    operator's settings holds the hemicube's light within 5 % on average; an odd hemicube resolution
    is refused in one line, nothing added."""
    means = {}
    for method in ("hemicube", "stochastic"):
        blender_scene(_model())
        for obj in bpy.data.objects:
            obj.select_set(obj.type == "MESH")
        options = {"element_rays": 4096} if method == "stochastic" else {}
        result = bpy.ops.ombrage.bake_light_map(patch_size=0.5, texels_per_unit=16.0, form_factors=method, **options)
        assert result == {"FINISHED"}
        texels = np.array(bpy.data.images["wall Light Map"].pixels[:]).reshape(-1, 4)[:, :3]
        means[method] = texels[texels.sum(1) > 0].mean(0)
    assert not np.array_equal(means["stochastic"], means["hemicube"])  # two solutions, two images
    np.testing.assert_allclose(means["stochastic"], means["hemicube"], rtol=0.05)
    blender_scene(_model())
    for obj in bpy.data.objects:
        obj.select_set(obj.type == "MESH")
    with pytest.raises(RuntimeError, match="radiosity: hemicube: must be even"):
        bpy.ops.ombrage.bake_light_map(hemicube=129)
    assert LIGHT_MAP_UV not in bpy.data.objects["wall"].data.uv_layers


def test_usd_export_carries_the_light_maps_and_their_uv_set(extension, tmp_path):
    """The stage names the light-map UV set on every mesh (primvars:OmbrageLightMap, a copy of `st`
    where Blender exported it as the render map) and the light-map texture reads it; rendered from
    the stage alone (no bpy) it equals the bpy-driven NumPy render of the baked scene."""
    from pxr import Usd, UsdGeom, UsdShade

    from ombrage.pipeline.blender.usd_export import export_usd
    from ombrage.pipeline.raster import render
    from ombrage.pipeline.usd.check import compliance_errors
    from ombrage.pipeline.usd.read import scene_from_stage

    bscene = blender_scene(_model())
    for obj in bpy.data.objects:
        obj.select_set(obj.type == "MESH")
    assert bpy.ops.ombrage.bake_light_map(patch_size=0.5, texels_per_unit=16.0) == {"FINISHED"}
    reference = engine_image(bscene, "numpy")
    path = export_usd(bscene, tmp_path / "baked.usda")
    assert compliance_errors(path) == []
    stage = Usd.Stage.Open(str(path))
    meshes = [p for p in stage.Traverse() if p.IsA(UsdGeom.Mesh)]
    assert len(meshes) == 2
    for prim in meshes:
        primvar = UsdGeom.PrimvarsAPI(prim).GetPrimvar(LIGHT_MAP_UV)
        assert primvar and primvar.GetInterpolation() == "faceVarying"
        assert len(primvar.ComputeFlattened()) == 6  # two triangles' corners
    textures = [UsdShade.Shader(p) for p in stage.Traverse() if p.GetName() == "LightTexture"]
    assert len(textures) == 2
    for tex in textures:
        reader = UsdShade.Shader(tex.GetInput("st").GetConnectedSource()[0].GetPrim())
        assert reader.GetInput("varname").Get() == LIGHT_MAP_UV
        assert tex.GetPrim().GetAttribute("ombrage:blend").Get() == "add"
    image = render(scene_from_stage(path))
    assert np.abs(image - reference).max() <= 1e-5
