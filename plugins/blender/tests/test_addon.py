"""The Blender add-on, headless (PyPI bpy), on the Mantaflow plume at 64x36 in Cycles on the CPU:
it registers, bakes and renders; with LightGraph the image carries multiple scattering close to
our renderer's multiple-scattering AOV of the same scene; against Cycles' own full multiple
scattering at high spp, LightGraph-in-Cycles is closer than Cycles' single scattering alone; and
moving the sun re-bakes over the kept graph."""
import math
from pathlib import Path

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")
import lightgraph as lg  # noqa: E402

import lightgraph_blender as addon  # noqa: E402
from lightgraph_blender import convert  # noqa: E402

from scene import H, W, build_scene, render  # noqa: E402


def rel_rmse(a, b, mask):
    return float(np.sqrt(np.mean((a[mask] - b[mask]) ** 2)) / np.mean(b[mask]))


@pytest.fixture(scope="module")
def registered():
    addon.register()
    yield
    addon.unregister()


def test_the_addon_registers_and_its_panel_polls(registered):
    assert hasattr(bpy.types.Volume, "lightgraph")
    assert bpy.ops.lightgraph.bake.poll() is False  # no volume selected yet


def test_bake_and_render_in_cycles(registered, tmp_path):
    scene, obj = build_scene(tmp_path)
    single, single_seconds = render(scene, tmp_path, "single", samples=64, volume_bounces=0)

    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.lightgraph.bake() == {"FINISHED"}
    baked = obj.data.lightgraph.baked_path
    assert Path(baked).is_file() and obj.data.filepath == baked
    assert {g.name for g in obj.data.grids} >= {"density", "ms", "ms_emission"}
    assert scene.cycles.volume_bounces == 0
    assert getattr(scene.cycles, "volume_biased", True)  # ray marching where Blender offers the choice
    # The shader reads the baked emission (one attribute), not the lookup rebuilt from nodes.
    material = obj.active_material
    node = convert.principled_volume(material)
    wired = {l.to_socket.name: l.from_node for l in material.node_tree.links if l.to_node == node}
    assert getattr(wired["Emission Color"], "attribute_name", "") == "ms_emission"
    assert wired["Emission Strength"].bl_idname == "ShaderNodeLightPath"
    with_lg, lg_seconds = render(scene, tmp_path, "lightgraph", samples=64)

    # Cycles' own multiple scattering, at high spp: the reference.
    for link in list(material.node_tree.links):
        if link.to_node == node and link.to_socket.name in ("Emission Color", "Emission Strength"):
            material.node_tree.links.remove(link)
    node.inputs["Emission Strength"].default_value = 0.0
    reference, reference_seconds = render(scene, tmp_path, "reference", samples=1024, volume_bounces=256)
    alpha_mask = reference.sum(-1) > 1e-3
    mask = np.broadcast_to(alpha_mask[..., None], reference.shape)

    ms_cycles = with_lg - single
    assert ms_cycles.mean() > 0.05 * single.mean(), "LightGraph added no multiple scattering"

    # Our renderer's multiple-scattering AOV of the same scene (in the object's space).
    volume = lg.Volume.open(baked, density_grid="density", emission_grid="")
    shading = convert.shading_of(node)
    settings = obj.data.lightgraph
    ours_scene = lg.Scene(volume, convert.lights_of(scene, obj), **shading, scatter_scale=settings.scale,
                          scatter_mask_power=settings.mask_power)
    msg = lg.Msg.read(ours_scene, baked)
    ours = lg.render(ours_scene, convert.camera_of(scene, obj), W, H, aovs=("single", "multiple"), msg=msg, samples=16)
    ratio = ms_cycles.mean() / ours["multiple"].mean()
    print(f"MS in Cycles / ours: {ratio:.3f}; single in Cycles / ours: {single.mean() / ours['single'].mean():.3f}")
    assert 0.75 < ratio < 1.33

    error_single, error_lg = rel_rmse(single, reference, mask), rel_rmse(with_lg, reference, mask)
    print(f"means: single {single.mean():.4f} with LG {with_lg.mean():.4f} reference {reference.mean():.4f}")
    print(f"error vs Cycles full MS ({reference_seconds:.1f} s): single {error_single:.3f} ({single_seconds:.1f} s), "
          f"with LightGraph {error_lg:.3f} ({lg_seconds:.1f} s)")
    assert error_lg < error_single


def test_moving_the_sun_rebakes_over_the_kept_graph(registered, tmp_path):
    scene, obj = build_scene(tmp_path)
    bpy.context.view_layer.objects.active = obj
    first = addon.bake(bpy.context, obj)
    scene.objects["sun"].rotation_euler = (math.radians(30), 0.0, math.radians(120))
    second = addon.bake(bpy.context, obj)
    assert second["graph_reused"] and second["graph_seconds"] < 0.1 * max(first["graph_seconds"], 1e-3) + 0.01
    tree = obj.active_material.node_tree
    node = convert.principled_volume(obj.active_material)
    value = tree.nodes.new("ShaderNodeValue")
    tree.links.new(value.outputs[0], node.inputs["Density"])
    with pytest.raises(ValueError, match="Density input is driven by nodes"):
        addon.bake(bpy.context, obj)
    with pytest.raises(ValueError, match="Principled Volume"):
        tree.nodes.clear()
        addon.bake(bpy.context, obj)


def test_principled_anisotropy_is_our_phase(registered, tmp_path):
    _, obj = build_scene(tmp_path)
    node = convert.principled_volume(obj.active_material)
    assert convert.shading_of(node)["anisotropy"] == 0.0
    node.inputs["Anisotropy"].default_value = 0.7
    assert convert.shading_of(node)["anisotropy"] == pytest.approx(0.7)
    node.inputs["Anisotropy"].default_value = -1.0  # the slider's end: Cycles' own clamp, |g| < 1 for us
    assert convert.shading_of(node)["anisotropy"] == pytest.approx(-0.999)
    lg.Scene(lg.Volume.procedural("cloud", resolution=8), [], **convert.shading_of(node))  # accepted
    tree = obj.active_material.node_tree
    tree.links.new(tree.nodes.new("ShaderNodeValue").outputs[0], node.inputs["Anisotropy"])
    with pytest.raises(ValueError, match="Anisotropy input is driven by nodes"):
        convert.shading_of(node)


def test_forward_scattering_wires_the_directional_lobe(registered, tmp_path):
    """With Anisotropy 0.85 the wired emission carries the MSG's directional lobe: Cycles' multiple
    scattering (with LightGraph minus single) agrees with our renderer's MS AOV of the same bake,
    which applies the lobe per camera ray, from the sun's side and from behind; without the lobe
    the two would differ by the lobe itself (x0.4-1.5 on the study's cloud)."""
    scene, obj = build_scene(tmp_path)
    node = convert.principled_volume(obj.active_material)
    node.inputs["Anisotropy"].default_value = 0.85
    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.lightgraph.bake() == {"FINISHED"}
    tree = obj.active_material.node_tree
    assert any(n.name == addon.NODE_PREFIX + "ms_flux" for n in tree.nodes)
    assert any(n.name == addon.NODE_PREFIX + "ms_low_share_0" for n in tree.nodes)  # a low-order lobe per light
    baked = obj.data.lightgraph.baked_path
    volume = lg.Volume.open(baked, density_grid="density", emission_grid="")
    settings = obj.data.lightgraph
    ours_scene = lg.Scene(volume, convert.lights_of(scene, obj), **convert.shading_of(node),
                          scatter_scale=settings.scale, scatter_mask_power=settings.mask_power)
    msg = lg.Msg.read(ours_scene, baked)
    ratios = []
    for side, rotation in (("front", (math.radians(90), 0.0, 0.0)), ("back", (math.radians(90), 0.0, math.radians(180)))):
        cam = scene.objects["camera"]
        cam.rotation_euler = rotation
        cam.location = (1.0, -3.6, 1.5) if side == "front" else (1.0, 5.6, 1.5)
        with_lg, _ = render(scene, tmp_path, f"lg_{side}", samples=32)
        tree_links = [l for l in tree.links if l.to_node == node and l.to_socket.name == "Emission Strength"]
        strength = tree_links[0].from_socket
        tree.links.remove(tree_links[0])
        single, _ = render(scene, tmp_path, f"single_{side}", samples=32)
        tree.links.new(strength, node.inputs["Emission Strength"])
        ours = lg.render(ours_scene, convert.camera_of(scene, obj), W, H, aovs=("multiple",), msg=msg, samples=16)
        ratios.append((with_lg - single).mean() / ours["multiple"].mean())
    print(f"Cycles MS / ours with the lobe: front {ratios[0]:.3f}, back {ratios[1]:.3f}")
    assert all(0.8 < r < 1.25 for r in ratios)
