"""Time EEVEE (1 sample) and Cycles (1 sample, CPU) on the benchmark scenes; prints JSON lines.

Run in its own process: one Blender per process, and the NumPy timings stay unaffected."""

import json
import sys
import time
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from scene import RESOLUTIONS, SIZES, benchmark_scene  # noqa: E402

EEVEE = "BLENDER_EEVEE" if bpy.app.version >= (5, 0, 0) else "BLENDER_EEVEE_NEXT"


def build(scene_model):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    obj_model = scene_model.objects[0]
    mesh_model = obj_model.mesh
    mesh = bpy.data.meshes.new("sphere")
    mesh.vertices.add(len(mesh_model.positions))
    mesh.vertices.foreach_set("co", mesh_model.positions.astype(np.float32).ravel())
    mesh.loops.add(mesh_model.triangles.size)
    mesh.loops.foreach_set("vertex_index", mesh_model.triangles.astype(np.int32).ravel())
    mesh.polygons.add(len(mesh_model.triangles))
    mesh.polygons.foreach_set("loop_start", np.arange(0, mesh_model.triangles.size, 3, dtype=np.int32))
    mesh.polygons.foreach_set("use_smooth", np.ones(len(mesh_model.triangles), bool))
    mesh.update()
    scene.collection.objects.link(bpy.data.objects.new("sphere", mesh))
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.matrix_world = [list(r) for r in scene_model.camera.matrix]
    cam.data.angle = scene_model.camera.fov
    scene.collection.objects.link(cam)
    scene.camera = cam
    light = bpy.data.objects.new("light", bpy.data.lights.new("light", "POINT"))
    light.location = scene_model.lights[0].position.tolist()
    scene.collection.objects.link(light)
    scene.render.resolution_x, scene.render.resolution_y = scene_model.render.width, scene_model.render.height
    scene.render.resolution_percentage = 100
    return scene


def timed_render(scene, engine):
    scene.render.engine = engine
    if engine == "CYCLES":
        scene.cycles.device = "CPU"
        scene.cycles.samples = 1
        scene.cycles.use_adaptive_sampling = False
        scene.cycles.use_denoising = False
    else:
        scene.eevee.taa_render_samples = 1
    start = time.perf_counter()
    bpy.ops.render.render(write_still=False)
    return time.perf_counter() - start


def main():
    warm = build(benchmark_scene("10k", 64, 48))  # EEVEE compiles its shaders once, here
    timed_render(warm, EEVEE)
    for size in SIZES:
        for width, height in RESOLUTIONS:
            scene = build(benchmark_scene(size, width, height))
            for engine, name in ((EEVEE, "eevee"), ("CYCLES", "cycles")):
                seconds = timed_render(scene, engine)
                print(json.dumps({"size": size, "width": width, "height": height, "engine": name,
                                  "seconds": seconds}), flush=True)


if __name__ == "__main__":
    main()
