"""What Blender holds reaches every engine: the depsgraph translation (ngons, custom normals,
several materials, instances, negative scale, hidden objects, modifiers), the NumPy render
engine, the recipe round trip, the scene sync of lights and values, and the command line."""

import numpy as np
import pytest

from ombrage.pipeline.blender import materials, shading
from ombrage.pipeline.blender.render import configure
from ombrage.pipeline.imageio import read_image
from ombrage.pipeline.raster import render
from ombrage.pipeline.recipe import load_recipe
from ombrage.pipeline.scene import Material

from blender_helpers import assert_equal, blender_scene, bpy, compare, engine_image, fresh, numpy_image

pytestmark = pytest.mark.bpy


def _camera(bscene, location=(0.0, -7.0, 1.5), target=(0.0, 0.0, 0.0), size=(160, 120)):
    from mathutils import Vector

    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bscene.collection.objects.link(cam)
    cam.location = location
    cam.rotation_euler = (Vector(target) - Vector(location)).to_track_quat("-Z", "Y").to_euler()
    bscene.camera = cam
    bscene.render.resolution_x, bscene.render.resolution_y = size
    bscene.render.film_transparent = True


def _light(bscene, name, kind="POINT", location=(-3.0, -4.0, 3.0), color=(1.0, 1.0, 1.0)):
    light = bpy.data.objects.new(name, bpy.data.lights.new(name, kind))
    light.data.color = color
    light.location = location
    bscene.collection.objects.link(light)
    return light


def _ombrage_material(name, color, model="blinn_phong"):
    c = np.array(color, float)
    return materials.new_material(Material(name=name, model=model, ambient=c, diffuse=c))


def _add(op, material, location, **kw):
    op(location=location, **kw)
    obj = bpy.context.object
    obj.data.materials.append(material)
    return obj


def test_depsgraph_translation_matches_cycles():
    """Ngons, custom normals on a mirrored object, two materials on one mesh, a collection
    instanced twice, a user's modifier under the shading modifier, an object hidden from render."""
    bscene = fresh()
    _camera(bscene)
    _light(bscene, "key")
    bscene.world = bpy.data.worlds.new("World")
    bscene.world["ombrage_ambient_intensity"] = 0.2
    red, blue = _ombrage_material("red", (0.8, 0.2, 0.2)), _ombrage_material("blue", (0.2, 0.3, 0.9))
    ngon = _add(
        bpy.ops.mesh.primitive_cylinder_add,
        red,
        (-2.2, 0, 0.8),
        vertices=10,
        radius=0.5,
        depth=0.8,
        end_fill_type="NGON",
        rotation=(0.9, 0.3, 0),
    )
    shading.set_shading(ngon, "flat", bscene)
    custom = _add(bpy.ops.mesh.primitive_uv_sphere_add, red, (-0.8, 0, 0.8), radius=0.5, segments=16, ring_count=8)
    rng = np.random.default_rng(1)
    n = rng.normal(size=(len(custom.data.loops), 3)) * 0.3 + np.array([0.0, -1.0, 0.3])
    custom.data.normals_split_custom_set((n / np.linalg.norm(n, axis=1, keepdims=True)).tolist())
    custom.scale = (-1.0, 1.0, 1.0)  # mirrored: reversed winding, normals through the inverse transpose
    shading.set_shading(custom, "gouraud", bscene)
    two = _add(bpy.ops.mesh.primitive_cube_add, red, (0.6, 0, 0.8), size=0.8, rotation=(0.5, 0.4, 0.3))
    two.data.materials.append(blue)
    two.data.polygons.foreach_set("material_index", [0, 1, 0, 1, 0, 1])
    mirrored = _add(bpy.ops.mesh.primitive_monkey_add, blue, (2.1, 0, 0.8), size=0.9, rotation=(0.3, 0, 0.4))
    mirrored.scale = (-1.0, 1.0, 1.0)
    mirrored.modifiers.new("Subdivision", "SUBSURF").levels = 1
    shading.set_shading(mirrored, "flat", bscene)
    hidden = _add(bpy.ops.mesh.primitive_cube_add, blue, (0, -2, 0.8), size=1.5)
    hidden.hide_render = True
    group = bpy.data.collections.new("Group")
    ball = bpy.data.objects.new("ball", bpy.data.meshes.new("ball"))
    import bmesh

    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=2, radius=0.45)
    bm.to_mesh(ball.data)
    ball.data.materials.append(blue)
    group.objects.link(ball)
    for x in (-1.0, 1.0):
        empty = bpy.data.objects.new(f"instance {x}", None)
        empty.instance_type, empty.instance_collection = "COLLECTION", group
        empty.location = (x, 0, -0.6)
        bscene.collection.objects.link(empty)
    assert [m.name for m in mirrored.modifiers] == ["Subdivision", "Ombrage Shading"]
    images = {e: engine_image(bscene, e) for e in ("numpy", "cycles")}
    assert_equal("depsgraph translation", images, pairs=(("numpy", "cycles"),))
    # The cube hidden from render, in front of everything, is in neither image until shown.
    hidden.hide_render = False
    shown = engine_image(bscene, "numpy")
    assert shown[..., 3].sum() > images["numpy"][..., 3].sum() + 500


def test_numpy_engine_renders_from_blender_equal_to_the_recipe(tmp_path):
    """F12 / bpy.ops.render.render with the Ombrage engine (resolution percentage honoured)
    renders the recipe as the foundation path does, given the float32 values Blender stores (the
    recipe is rounded the same way: a camera rotated by one float32 step moves a highlight by
    more than 1e-5)."""
    import ombrage

    model = load_recipe("scenes/demo.toml", size=(160, 90))
    model.render.supersample = 1
    model.render.transparent = True
    bscene = blender_scene(model)
    bscene.render.resolution_x, bscene.render.resolution_y = 320, 180
    bscene.render.resolution_percentage = 50  # renders at 160 × 90
    ombrage.register()
    try:
        bscene.render.engine = "OMBRAGE_NUMPY"
        bscene.render.image_settings.file_format = "OPEN_EXR"
        bscene.render.filepath = str(tmp_path / "f12.exr")
        bpy.ops.render.render(write_still=True)
    finally:
        ombrage.unregister()
    via_engine = read_image(tmp_path / "f12.exr")
    # Blender stores float32 vertices and matrices; round the recipe the same way.
    for obj, bobj in zip(model.objects, (bpy.data.objects[o.name] for o in model.objects), strict=True):
        obj.mesh.positions = obj.mesh.positions.astype(np.float32).astype(float)
        obj.matrix = np.array(bobj.matrix_world, float)
    model.camera.matrix = np.array(bscene.camera.matrix_world, float)
    for light in model.lights:
        light.direction = light.direction / np.linalg.norm(light.direction)
    direct = render(model)
    assert via_engine.shape == direct.shape
    assert np.abs(via_engine - direct).max() <= 1e-5


def _param(material, source, field):
    tree = bpy.data.materials[material].node_tree.nodes["Ombrage"].node_tree
    node = next(n for n in tree.nodes if n.get("ombrage_source") == source and n.get("ombrage_field") == field)
    return (
        np.array([s.default_value for s in node.inputs[:3]])
        if node.bl_idname == "ShaderNodeCombineXYZ"
        else node.outputs[0].default_value
    )


def test_lights_and_values_reach_every_material_headless(tmp_path):
    """Moving, recolouring, re-valuing, adding and deleting lights, with the extension's handlers:
    the node groups follow after a depsgraph update, and a plain bpy.ops.render.render (no
    Ombrage call) agrees with the NumPy engine after each change."""
    import ombrage

    ombrage.register()
    try:
        bscene = fresh()
        _camera(bscene)
        _light(bscene, "key")
        ball = _add(
            bpy.ops.mesh.primitive_uv_sphere_add, _ombrage_material("ball", (0.8, 0.6, 0.3)), (0, 0, 0.5), radius=0.8
        )
        _add(
            bpy.ops.mesh.primitive_plane_add,
            _ombrage_material("floor", (0.6, 0.6, 0.6), "ambient_diffuse"),
            (0, 0, -0.3),
            size=6,
        )
        shading.set_shading(ball, "gouraud", bscene)

        def check(name):
            bpy.context.view_layer.update()
            configure(bscene, "cycles")  # settings only: the handlers alone bring the groups up to date
            bscene.render.image_settings.file_format = "OPEN_EXR"
            bscene.render.filepath = str(tmp_path / "cycles.exr")
            bpy.ops.render.render(write_still=True)
            m = compare(numpy_image(bscene), read_image(tmp_path / "cycles.exr"))
            assert m["over"] <= 0.001 and m["mask"] <= 0.005, f"{name}: {m}"

        check("initial")
        key = bpy.data.objects["key"]
        key.location = (2.5, -3.0, 2.0)
        bpy.context.view_layer.update()
        assert np.allclose(_param("floor", "light:key", "position"), (2.5, -3.0, 2.0))
        check("moved")
        key.data.color = (1.0, 0.3, 0.1)
        key.data.energy = 2000.0
        key.data["ombrage_k_l"], key.data["ombrage_k_q"] = 0.2, 0.1
        bpy.context.view_layer.update()
        assert np.allclose(_param("ball", "light:key", "color"), (1.0, 0.3, 0.1))
        assert _param("ball", "light:key", "intensity") == pytest.approx(2.0)
        check("recoloured")
        spot = _light(bscene, "spot", "SPOT", (0.0, -2.0, 3.0), (0.2, 0.5, 1.0))
        spot.rotation_euler = (0.6, 0.0, 0.0)
        spot.data.spot_size = 1.0
        bpy.context.view_layer.update()  # the sync gives the new light its course parameters
        spot.data["ombrage_concentration"] = 4.0
        bpy.context.view_layer.update()
        assert _param("ball", "light:spot", "spot_angle") == pytest.approx(0.5)
        kept = bpy.data.materials["ball"].node_tree.nodes["Ombrage"].inputs["Diffuse"].default_value
        assert np.allclose(kept[:3], (0.8, 0.6, 0.3)), "a rebuilt group keeps the material's values"
        check("spot added")
        bpy.data.objects.remove(key)
        bpy.context.view_layer.update()
        tree = bpy.data.materials["ball"].node_tree.nodes["Ombrage"].node_tree
        assert not any(n.get("ombrage_source") == "light:key" for n in tree.nodes)
        check("key deleted")
        bscene.world = bscene.world or bpy.data.worlds.new("World")
        bscene.world["ombrage_ambient_intensity"] = 0.4
        bpy.data.materials["ball"].node_tree.nodes["Ombrage"].inputs["Shininess"].default_value = 5.0
        check("ambient and shininess changed")
        assert not [g.name for g in bpy.data.node_groups if g.name[-4:-3] == "." and g.name[-3:].isdigit()]
    finally:
        ombrage.unregister()


def test_cli_renders_recipes_with_blender_engines_and_blend_files(tmp_path, capsys):
    from ombrage.pipeline.cli import main

    blend = tmp_path / "demo.blend"
    assert (
        main(
            [
                "render",
                "scenes/demo.toml",
                "--engine",
                "cycles",
                "--engine",
                "numpy",
                "--size",
                "96x54",
                "--out",
                str(tmp_path / "a"),
                "--blend",
                str(blend),
            ]
        )
        == 0
    )
    assert blend.exists()
    assert main(["render", str(blend), "--engine", "numpy", "--out", str(tmp_path / "b")]) == 0
    cycles = read_image(tmp_path / "a" / "demo.cycles.exr")
    from_blend = read_image(tmp_path / "b" / "demo.numpy.exr")
    assert cycles.shape == from_blend.shape == (54, 96, 4)
    m = compare(from_blend, cycles)
    # the recipe supersamples 2×2: NumPy averages a grid, Cycles four random samples; interiors agree
    assert m["mask"] < 0.05 and np.median(np.abs(from_blend - cycles)) < 1e-3
    assert main(["render", str(tmp_path / "missing.blend"), "--engine", "numpy"]) == 2
    assert "missing.blend: no such .blend file" in capsys.readouterr().err


def test_sync_settles_after_one_update():
    """The handler writes only what changed: once synced, depsgraph updates stop (no loop in the UI)."""
    import ombrage

    model = load_recipe("scenes/demo.toml", size=(64, 36))
    ombrage.register()
    try:
        blender_scene(model)
        bpy.context.view_layer.update()
        updates = []
        record = lambda scene, depsgraph: updates.append(len(depsgraph.updates))  # noqa: E731
        bpy.app.handlers.depsgraph_update_post.append(record)
        try:
            for _ in range(3):
                bpy.context.view_layer.update()
            assert updates == []
            bpy.data.objects["key"].location.x += 1.0
            for _ in range(3):
                bpy.context.view_layer.update()
            assert len(updates) == 1
        finally:
            bpy.app.handlers.depsgraph_update_post.remove(record)
    finally:
        ombrage.unregister()


FARM = """
import sys, bpy
assert not hasattr(bpy.types.Scene, "ombrage")  # no Ombrage code in this process: a render farm's Blender
blend, out = sys.argv[-2], sys.argv[-1]
bpy.ops.wm.open_mainfile(filepath=blend)
scene = bpy.context.scene
scene.render.image_settings.file_format = "OPEN_EXR"
for engine in ("CYCLES", "BLENDER_EEVEE" if bpy.app.version >= (5, 0, 0) else "BLENDER_EEVEE_NEXT"):
    scene.render.engine = engine
    for frame in (1, 3):
        scene.frame_set(frame)
        scene.render.filepath = f"{out}/{engine}.{frame}.exr"
        bpy.ops.render.render(write_still=True)
"""


def test_an_animated_light_renders_right_without_the_extension(tmp_path):
    """A light keyframed over three frames (position, colour, power and the course's k_q), saved and
    rendered by a Blender with no Ombrage code: frames 1 and 3 equal the NumPy engine's, in Cycles and
    EEVEE, on Phong, flat and Gouraud objects: drivers carry everything, no script runs."""
    import subprocess
    import sys

    import ombrage

    ombrage.register()
    try:
        bscene = fresh()
        _camera(bscene)
        key = _light(bscene, "key", location=(-3.0, -4.0, 3.0))
        key.data.energy = 1000.0
        bscene.world = bpy.data.worlds.new("World")
        for k, mode in enumerate(("phong", "flat", "gouraud")):
            ball = _add(
                bpy.ops.mesh.primitive_uv_sphere_add,
                _ombrage_material(f"ball {mode}", (0.8, 0.5 - 0.1 * k, 0.3)),
                ((k - 1) * 1.8, 0.0, 0.3),
                radius=0.8,
                segments=24,
                ring_count=12,
            )
            shading.set_shading(ball, mode, bscene)
        bpy.context.view_layer.update()
        for frame, location, color, k_q in (
            (1, (-3.0, -4.0, 3.0), (1.0, 1.0, 1.0), 0.0),
            (3, (3.0, -3.0, 1.0), (1.0, 0.4, 0.2), 0.05),
        ):
            key.location, key.data.color, key.data["ombrage_k_q"] = location, color, k_q
            key.data.energy = 1000.0 * frame
            key.keyframe_insert("location", frame=frame)
            key.data.keyframe_insert("color", frame=frame)
            key.data.keyframe_insert("energy", frame=frame)
            key.data.keyframe_insert('["ombrage_k_q"]', frame=frame)
        configure(bscene, "eevee")  # the comparable settings of both engines travel in the file
        configure(bscene, "cycles")
        frames = {}
        for frame in (1, 3):
            bscene.frame_set(frame)
            frames[frame] = numpy_image(bscene)
        blend = tmp_path / "animated.blend"
        bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    finally:
        ombrage.unregister()
    script = tmp_path / "farm.py"
    script.write_text(FARM)
    run = subprocess.run(
        [sys.executable, str(script), str(blend), str(tmp_path)], capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert not np.allclose(frames[1], frames[3], atol=0.05)  # the light did move and change
    eevee = "BLENDER_EEVEE" if bpy.app.version >= (5, 0, 0) else "BLENDER_EEVEE_NEXT"
    for frame in (1, 3):
        images = {
            "numpy": frames[frame],
            "cycles": read_image(tmp_path / f"CYCLES.{frame}.exr"),
            "eevee": read_image(tmp_path / f"{eevee}.{frame}.exr"),
        }
        assert_equal(
            f"animated light, frame {frame}, no extension", images, pairs=(("numpy", "cycles"), ("numpy", "eevee"))
        )


def test_eevee_renders_without_the_lighting_nothing_takes(monkeypatch):
    """Ombrage's materials are Emission shaders and its halos emitting volumes: in a scene of them
    EEVEE's shadow maps and world probe light nothing, so `render_image` drops them while it
    renders, and the image is EEVEE's with them, to the bit (halo, see-through surfaces, lights);
    the scene's own settings are back afterwards."""
    from ombrage.pipeline.blender import lighting

    from pipeline_helpers import COURSE

    model = load_recipe(COURSE / "11-halo.toml", size=(96, 64))
    bscene = blender_scene(model)
    during = []

    @bpy.app.handlers.persistent  # kept across the second scene's factory settings
    def seen(scene, *_):
        during.append((scene.eevee.use_shadows, scene.world.probe_resolution))

    bpy.app.handlers.render_pre.append(seen)
    try:
        without = engine_image(bscene, "eevee")
        assert during == [(False, "128")]
        assert (bscene.eevee.use_shadows, bscene.world.probe_resolution) == (True, "1024")  # put back
        monkeypatch.setattr(lighting, "scene_takes_light", lambda _: True)
        full = engine_image(blender_scene(model), "eevee")
    finally:
        bpy.app.handlers.render_pre.remove(seen)
    assert during[1] == (True, "1024")
    assert np.array_equal(without, full)
    assert without[..., 3].min() == 1.0 and np.ptp(without[..., :3]) > 0.5  # the halo and spheres, lit


def test_blenders_lighting_stays_for_what_takes_it():
    """A Principled surface, an object without a material (Blender's default surface), a
    Principled object drawn through a collection instance, a Principled surface on the output
    Blender picks for EEVEE (an inactive EEVEE output beats the active "All" one), a scattering
    world and Ombrage's ray-traced variant (Glossy and Refraction BSDFs) take Blender's light; the
    artist's Principled node left unlinked beside an Ombrage node does not."""
    from ombrage.pipeline.blender import sync
    from ombrage.pipeline.blender.lighting import scene_takes_light

    from pipeline_helpers import COURSE

    bscene = blender_scene(load_recipe(COURSE / "10-transparency.toml", size=(32, 24)))
    sync.sync(bscene)
    assert not scene_takes_light(bscene)
    principled = bpy.data.materials.new("Principled")
    if bpy.app.version < (5, 0, 0):  # always on from 5.0
        principled.use_nodes = True
    bpy.ops.mesh.primitive_cube_add()
    cube = bpy.context.object
    assert scene_takes_light(bscene)  # no material: Blender's default surface
    cube.data.materials.append(principled)
    assert scene_takes_light(bscene)
    converted, _ = materials.convert(principled, scene=bscene)  # its Principled node stays, unlinked
    assert any(n.bl_idname == "ShaderNodeBsdfPrincipled" for n in converted.node_tree.nodes)
    cube.data.materials[0] = converted
    assert not scene_takes_light(bscene)
    tree = converted.node_tree
    eevee_output = tree.nodes.new("ShaderNodeOutputMaterial")
    eevee_output.target = "EEVEE"
    tree.links.new(
        next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled").outputs[0],
        eevee_output.inputs["Surface"],
    )
    assert not eevee_output.is_active_output and scene_takes_light(bscene)
    tree.nodes.remove(eevee_output)
    assert not scene_takes_light(bscene)
    elsewhere = bpy.data.collections.new("Linked")  # in no scene: drawn only through the instance
    lit = bpy.data.objects.new("Lit", bpy.data.meshes.new("Lit"))
    lit.data.materials.append(principled)
    elsewhere.objects.link(lit)
    instance = bpy.data.objects.new("Instance", None)
    instance.instance_type, instance.instance_collection = "COLLECTION", elsewhere
    bscene.collection.objects.link(instance)
    assert scene_takes_light(bscene)
    bpy.data.objects.remove(instance)
    assert not scene_takes_light(bscene)
    world = bscene.world.node_tree
    scatter = world.nodes.new("ShaderNodeVolumeScatter")
    output = next(n for n in world.nodes if n.bl_idname == "ShaderNodeOutputWorld")
    world.links.new(scatter.outputs[0], output.inputs["Volume"])
    assert scene_takes_light(bscene)
    world.nodes.remove(scatter)
    assert not scene_takes_light(bscene)
    bscene.ombrage.method = "raytrace"
    sync.sync(bscene)
    assert scene_takes_light(bscene)


def test_cycles_and_eevee_of_one_build_are_those_of_their_own_builds(monkeypatch):
    """A batch worker builds a scene once for Cycles and EEVEE (`render_jobs`): each image is equal to
    the bit to the one a build of its own gives (`render_job`), in either order; the second engine
    spends nothing on building; a scene built in between, or a failed render, has the next engine
    build its scene anew."""
    from ombrage.pipeline.batch import work
    from ombrage.pipeline.batch.jobs import Job

    from pipeline_helpers import COURSE

    recipe = str(COURSE / "10-transparency.toml")
    cycles, eevee = (Job(recipe, e, "10", size=(64, 48)) for e in ("cycles", "eevee"))
    alone = {job.engine: work.render_job(job) for job in (cycles, eevee)}
    for order in ((cycles, eevee), (eevee, cycles)):
        results = work.render_jobs(order)
        for job, result in zip(order, results, strict=True):
            assert result["error"] is None
            assert np.array_equal(result["image"], alone[job.engine]["image"])
        assert results[0]["build_seconds"] > 0.05 > results[1]["build_seconds"]
    # another scene built in between frees the first (one Blender file): it is built again
    other = Job(str(COURSE / "02-diffuse.toml"), "cycles", "02", size=(64, 48))
    results = work.render_jobs((cycles, other, eevee))
    assert [r["error"] for r in results] == [None] * 3
    assert np.array_equal(results[2]["image"], alone["eevee"]["image"]) and results[2]["build_seconds"] > 0.05
    from ombrage.pipeline.blender import render as blender_render

    render_image, calls = blender_render.render_image, []

    def failing_once(bscene, engine, path=None):
        calls.append(engine)
        if len(calls) == 1:
            raise RuntimeError("GPU lost")
        return render_image(bscene, engine, path)

    monkeypatch.setattr(blender_render, "render_image", failing_once)
    first, second = work.render_jobs((cycles, eevee))
    assert first["error"] == "cycles failed: RuntimeError: GPU lost" and first["kind"] == "engine"
    assert second["error"] is None and np.array_equal(second["image"], alone["eevee"]["image"])
    assert second["build_seconds"] > 0.05  # built again
