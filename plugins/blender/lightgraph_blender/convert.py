"""Blender scene -> LightGraph scene: lights, world and Principled Volume settings, expressed in
the volume object's local space (where the .vdb's world coordinates live, and where Cycles reads
the baked grid). Measured facts this relies on (bpy 5.0.1, Cycles CPU):
  - Principled Volume: d = Density x grid value, sigma_s = Color * d,
    sigma_a = max(1 - Color, 0) * max(1 - sqrt(Absorption Color), 0) * d; Anisotropy is the
    Henyey-Greenstein g of our `anisotropy`;
  - a sun's Strength is irradiance; a point light of Power P has radiant intensity P / (4 pi);
  - the world's Background colour x strength is a constant radiance.
"""
from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Tuple

import lightgraph as lg

RGB = Tuple[float, float, float]


def principled_volume(material) -> Optional[Any]:
    """The Principled Volume node feeding the material's volume output, or None."""
    if material is None or not material.use_nodes:
        return None
    for node in material.node_tree.nodes:
        if node.bl_idname == "ShaderNodeVolumePrincipled":
            return node
    return None


def shading_of(node) -> Dict[str, Any]:
    """Our shading parameters for a Principled Volume node (grid value x Density = our density)."""
    linked = [name for name in ("Color", "Density", "Absorption Color", "Anisotropy") if node.inputs[name].is_linked]
    if linked:
        raise ValueError(f"the Principled Volume's {', '.join(linked)} input is driven by nodes: LightGraph "
                         "needs constant values there (the grid gives the spatial variation)")
    color = tuple(float(c) for c in node.inputs["Color"].default_value[:3])
    absorption_color = tuple(float(c) for c in node.inputs["Absorption Color"].default_value[:3])
    absorption = tuple(max(1.0 - c, 0.0) * max(1.0 - math.sqrt(max(a, 0.0)), 0.0)
                       for c, a in zip(color, absorption_color))
    # Cycles' Henyey-Greenstein has our convention (g > 0 forward) and clamps |g| to 1 - 1e-3; ours
    # needs |g| < 1, so the slider's ends map to the same clamp.
    anisotropy = max(-0.999, min(0.999, float(node.inputs["Anisotropy"].default_value)))
    return {"density_scale": float(node.inputs["Density"].default_value), "scattering": color,
            "absorption": absorption, "volume_color": (1.0, 1.0, 1.0), "emission_scale": 0.0,
            "anisotropy": anisotropy}


def _to_local(obj, matrix):
    return obj.matrix_world.inverted() @ matrix


def _uniform_scale(obj) -> float:
    scale = obj.matrix_world.to_scale()
    if max(scale) - min(scale) > 1e-4 * max(scale):
        raise ValueError(f"'{obj.name}' has a non-uniform scale {tuple(scale)}: LightGraph needs uniform voxels")
    return float(scale[0])


def lights_of(scene, obj) -> List[lg.Light]:
    """Suns, point lights and a constant world as LightGraph lights in the object's local space."""
    lights: List[lg.Light] = []
    scale = _uniform_scale(obj)
    for light_obj in scene.objects:
        if light_obj.type != "LIGHT" or light_obj.hide_render:
            continue
        light = light_obj.data
        color = tuple(float(c) for c in light.color)
        local = _to_local(obj, light_obj.matrix_world)
        if light.type == "SUN":
            direction = (local.to_3x3() @ _vec(0, 0, -1)).normalized()  # a sun shines along its -Z
            lights.append(lg.DistantLight(direction=tuple(direction), color=color, intensity=float(light.energy)))
        elif light.type == "POINT":
            # Radiant intensity P/(4π); distances shrink by the object's scale, so irradiance
            # ∝ I/d² keeps its value with I/scale².
            intensity = float(light.energy) / (4 * math.pi) / (scale * scale)
            lights.append(lg.PointLight(position=tuple(local.translation), color=color, intensity=intensity))
        else:
            raise ValueError(f"light '{light_obj.name}' is a {light.type} light: only suns and point lights convert")
    world = scene.world
    if world is not None and world.use_nodes:
        background = next((n for n in world.node_tree.nodes if n.bl_idname == "ShaderNodeBackground"), None)
        if background is not None and not background.inputs["Color"].is_linked:
            color = tuple(float(c) for c in background.inputs["Color"].default_value[:3])
            strength = float(background.inputs["Strength"].default_value)
            if strength > 0 and max(color) > 0:
                lights.append(lg.EnvironmentLight(color=color, intensity=strength))
    return lights


def camera_of(scene, obj) -> lg.Camera:
    """The scene camera in the object's local space (horizontal field of view)."""
    cam_obj = scene.camera
    local = _to_local(obj, cam_obj.matrix_world)
    forward = (local.to_3x3() @ _vec(0, 0, -1)).normalized()
    up = (local.to_3x3() @ _vec(0, 1, 0)).normalized()
    position = local.translation
    render = scene.render
    width = render.resolution_x * render.pixel_aspect_x
    height = render.resolution_y * render.pixel_aspect_y
    cam = cam_obj.data
    fov = cam.angle_x if (cam.sensor_fit == "HORIZONTAL" or (cam.sensor_fit == "AUTO" and width >= height)) else \
        2 * math.atan(math.tan(cam.angle_y / 2) * width / height)
    return lg.Camera(position=tuple(position), look_at=tuple(position + forward), up=tuple(up), fov=math.degrees(fov))


def _vec(x, y, z):
    from mathutils import Vector

    return Vector((x, y, z))
