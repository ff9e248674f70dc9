"""The tests' Blender scene: the Mantaflow plume as a Volume object with a Principled Volume, a
sun, a constant world and a camera, rendered by Cycles on the CPU (imports no lightgraph, so the
extension test can use it before the extension provides the package)."""
import math
import os
import time
from pathlib import Path

import bpy
import numpy as np

W, H = 64, 36
DENSITY = 8.0
PLUME = Path(os.environ.get("LG_TEST_DATA", Path(__file__).resolve().parents[4] / "shared" / "data")) / "plume_f050.vdb"


def build_scene(tmp_path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    data = bpy.data.volumes.new("plume")
    data.filepath = str(PLUME)
    obj = bpy.data.objects.new("plume", data)
    scene.collection.objects.link(obj)
    material = bpy.data.materials.new("smoke")
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.clear()
    volume = nodes.new("ShaderNodeVolumePrincipled")
    volume.inputs["Density"].default_value = DENSITY
    volume.inputs["Color"].default_value = (0.94, 0.94, 0.94, 1.0)
    volume.inputs["Absorption Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    output = nodes.new("ShaderNodeOutputMaterial")
    material.node_tree.links.new(volume.outputs["Volume"], output.inputs["Volume"])
    data.materials.append(material)
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy = 4.0
    sun.rotation_euler = (math.radians(50), 0.0, math.radians(30))
    scene.collection.objects.link(sun)
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.location = (1.0, -3.6, 1.5)
    cam.rotation_euler = (math.radians(90), 0.0, 0.0)
    cam.data.lens_unit = "FOV"
    cam.data.angle = math.radians(50)
    scene.collection.objects.link(cam)
    scene.camera = cam
    world = bpy.data.worlds.new("sky")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.3, 0.4, 0.55, 1.0)
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.3
    scene.world = world
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = W, H, 100
    scene.render.film_transparent = True
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.use_denoising = False
    scene.cycles.sample_clamp_direct = scene.cycles.sample_clamp_indirect = 0.0
    scene.cycles.transparent_max_bounces = 64
    scene.cycles.max_bounces = 1024
    data.render.precision = "FULL"
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.view_settings.view_transform = "Standard"
    return scene, obj


def render(scene, tmp_path, name, samples, volume_bounces=None, seed=0):
    import OpenEXR

    scene.cycles.samples = samples
    scene.cycles.seed = seed
    if volume_bounces is not None:
        scene.cycles.volume_bounces = volume_bounces
    scene.render.filepath = str(tmp_path / f"{name}.exr")
    start = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    seconds = time.perf_counter() - start
    with OpenEXR.File(str(tmp_path / f"{name}.exr")) as f:
        channels = f.channels()
        rgba = channels["RGBA"].pixels if "RGBA" in channels else np.dstack([channels[c].pixels for c in "RGBA"])
    return np.asarray(rgba, dtype=np.float32)[..., :3], seconds
