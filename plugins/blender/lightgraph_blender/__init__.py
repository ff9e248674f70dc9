"""LightGraph multiple scattering for Cycles.

A panel on Volume objects (Properties > Volume data > LightGraph) with the LightGraph parameters
and a "Bake multiple scattering" operator. Baking converts the scene's suns, point lights and
constant world, and the object's Principled Volume, into a LightGraph scene; builds the graphs
(kept, so moving the lights re-bakes without create-graph); bakes the multiple-scattering grid
and writes it with the object's density into `<blend dir>/<object>_lightgraph.vdb`, which becomes
the object's file; and wires the material so that Cycles reads the grid as volume emission on
camera rays only, with volume bounces set to 0: Cycles computes single scattering, LightGraph
supplies the rest. Needs the `lightgraph` Python package (bindings/python) importable by Blender.
"""
from __future__ import annotations

import os
import time
from typing import Any, Dict, Tuple

import bpy

bl_info = {
    "name": "LightGraph multiple scattering",
    "author": "LightGraph",
    "version": (0, 1, 0),
    "blender": (4, 2, 0),
    "location": "Properties > Volume Data > LightGraph",
    "description": "Bakes LightGraph multiple scattering for a volume and renders it in Cycles",
    "category": "Render",
}

NODE_PREFIX = "LightGraph "

# Graphs kept between bakes: the key holds what a graph depends on (file, density shading,
# graph parameters), never the lights.
_GRAPHS: Dict[Tuple, Any] = {}
_STATS = {"graphs_built": 0, "bakes": 0}


def _default(scope: str, name: str, fallback):
    """The library's default (its registry), so the add-on follows the calibrated defaults."""
    try:
        import lightgraph

        return type(fallback)(lightgraph.parameters(scope)[name].default)
    except Exception:  # the panel still registers without the binding; baking reports it
        return fallback


class LightGraphSettings(bpy.types.PropertyGroup):
    iterations: bpy.props.IntProperty(name="Iterations", default=25, min=1, max=100000,
                                      description="LightGraph iterations (random graphs): more is smoother")
    points_per_kernel: bpy.props.IntProperty(name="Points per Kernel", default=_default("msg", "points_per_kernel", 3),
                                             min=1, max=1000)
    scatter_density_scale: bpy.props.FloatProperty(name="MS Density Scale",
                                                   default=_default("graph", "scatter_density_scale", 1.0), min=0.0, soft_max=4.0,
                                                   description="Density multiplier of the medium light diffuses through")
    scatter_density_min: bpy.props.FloatProperty(name="MS Density Minimum",
                                                 default=_default("graph", "scatter_density_min", 0.025), min=0.0, soft_max=1.0)
    grid_factor: bpy.props.IntProperty(name="Grid Factor", default=_default("msg", "grid_factor", 0), min=0, max=64,
                                       description="Multiple-scattering voxel size in density voxels "
                                                   "(0: as fine as the bake's probes resolve)")
    mask_power: bpy.props.FloatProperty(name="Mask Power", default=_default("shading", "scatter_mask_power", 1.0), min=0.0, max=16.0,
                                        description="Exponent of the density mask clamp(density, 0, 1)^p")
    scale: bpy.props.FloatProperty(name="Scale", default=_default("shading", "scatter_scale", 1.27), min=0.0, soft_max=10.0,
                                   description="Multiplier of the multiple scattering")
    seed: bpy.props.IntProperty(name="Seed", default=0, min=0)
    source_path: bpy.props.StringProperty(name="Source", subtype="FILE_PATH",
                                          description="The object's own .vdb before the first bake")
    baked_path: bpy.props.StringProperty(name="Baked", subtype="FILE_PATH")


def _source_path(volume) -> str:
    settings = volume.lightgraph
    if not settings.source_path:
        settings.source_path = volume.filepath
    return bpy.path.abspath(settings.source_path)


def _output_path(obj) -> str:
    directory = bpy.path.abspath("//") if bpy.data.filepath else bpy.app.tempdir
    return os.path.join(directory, f"{bpy.path.clean_name(obj.name)}_lightgraph.vdb")


def _wire_material(material, node, mean_cosine: float = 0.0, low_order_lights: int = 0) -> None:
    """Emission Color = the baked grid ms_emission, our renderer's LG_MSG_EMISSION per unit length
    at the density's voxels (ms ⊙ scattering colour × ρ × clamp(max(ρ, ρ₀), 0, 1)^p × g(ρ) ×
    scale / 4π, with ρ = Density × grid value and g the bake's density response), and Emission
    Strength = Is Camera Ray, so Cycles does not scatter it again; with an anisotropic phase
    (mean cosine ḡ ≠ 0) the strength is also the directional lobe lg_render_tile applies
    (_lobe_nodes). One attribute rather than the lookup rebuilt from nodes: Cycles evaluates the
    shader at every step of its volume tracking, and the 36-node chain of the density mask and
    response rendered 3× slower per sample (plugins/blender/README.md)."""
    tree = material.node_tree
    nodes, links = tree.nodes, tree.links
    for old in [n for n in nodes if n.name.startswith(NODE_PREFIX)]:
        nodes.remove(old)

    def add(kind, name, **props):
        n = nodes.new(kind)
        n.name = n.label = NODE_PREFIX + name
        for key, value in props.items():
            setattr(n, key, value)
        n.location = (node.location.x - 600, node.location.y - 100 * len([m for m in nodes if m.name.startswith(NODE_PREFIX)]))
        return n

    emission = add("ShaderNodeAttribute", "ms_emission", attribute_name="ms_emission", attribute_type="GEOMETRY")
    path = add("ShaderNodeLightPath", "light path")
    links.new(emission.outputs["Vector"], node.inputs["Emission Color"])
    if mean_cosine != 0:
        strength = add("ShaderNodeMath", "directional", operation="MULTIPLY")
        links.new(path.outputs["Is Camera Ray"], strength.inputs[0])
        links.new(_lobe_nodes(add, links, mean_cosine, low_order_lights), strength.inputs[1])
        links.new(strength.outputs[0], node.inputs["Emission Strength"])
    else:
        links.new(path.outputs["Is Camera Ray"], node.inputs["Emission Strength"])


def _lobe_nodes(add, links, mean_cosine: float, lights: int):
    """MsgSampler::directional as nodes, with ω the direction to the eye (Geometry's Incoming,
    into object space): Σ_l s_l × 4π HG_a(c_l) + (1 − Σ s_l) × vMF over the first `lights`
    lights, s_l = ms_low_share_<l>, each light's light of low orders, of the phase's own shape —
    (1 − a²) / (1 + a² − 2 a c_l)^{3/2} with r_l = ms_flux_low_<l>, c_l = ω·r_l/|r_l|,
    a = clamp(ḡ |r_l|, ±0.98) — and the higher orders' von Mises–Fisher lobe
    2κ e^{κ(c − 1)} / (1 − e^{−2κ}) with r = ms_flux, c = sign(ḡ) ω·r/|r|, a = min(|ḡ| |r|,
    0.95) and κ = a (3 − a²)/(1 − a²). Without the grids (a skipped bake) every attribute reads 0
    and the factor is 1."""
    def math_node(name, operation, a=None, b=None):
        n = add("ShaderNodeMath", name, operation=operation)
        for index, value in enumerate((a, b)):
            if value is None:
                continue
            if isinstance(value, (int, float)):
                n.inputs[index].default_value = float(value)
            else:
                links.new(value, n.inputs[index])
        return n.outputs[0]

    geometry = add("ShaderNodeNewGeometry", "geometry")
    to_object = add("ShaderNodeVectorTransform", "incoming in object space", vector_type="VECTOR",
                    convert_from="WORLD", convert_to="OBJECT")
    links.new(geometry.outputs["Incoming"], to_object.inputs[0])
    towards_eye = add("ShaderNodeVectorMath", "towards eye", operation="NORMALIZE")
    links.new(to_object.outputs[0], towards_eye.inputs[0])

    def flux_ratio(attribute):
        """(ω · r / |r|, |r|) of a flux-ratio attribute."""
        flux = add("ShaderNodeAttribute", attribute, attribute_name=attribute, attribute_type="GEOMETRY")
        along = add("ShaderNodeVectorMath", attribute + " along", operation="DOT_PRODUCT")
        links.new(towards_eye.outputs[0], along.inputs[0])
        links.new(flux.outputs["Vector"], along.inputs[1])
        magnitude = add("ShaderNodeVectorMath", attribute + " |r|", operation="LENGTH")
        links.new(flux.outputs["Vector"], magnitude.inputs[0])
        length = magnitude.outputs["Value"]
        cosine = math_node(attribute + " c", "DIVIDE", along.outputs["Value"],
                           math_node(attribute + " |r| floor", "MAXIMUM", length, 1e-6))
        return cosine, length

    cosine, length = flux_ratio("ms_flux")
    if mean_cosine < 0:
        cosine = math_node("c sign", "MULTIPLY", cosine, -1.0)
    a = math_node("a", "MAXIMUM", math_node("a cap", "MINIMUM", math_node("g|r|", "MULTIPLY", length, abs(mean_cosine)),
                                             0.95), 1e-4)
    a2 = math_node("a²", "MULTIPLY", a, a)
    kappa = math_node("κ", "DIVIDE", math_node("a(3-a²)", "MULTIPLY", a, math_node("3-a²", "SUBTRACT", 3.0, a2)),
                      math_node("1-a²", "SUBTRACT", 1.0, a2))
    peak = math_node("e^κ(c-1)", "EXPONENT", math_node("κ(c-1)", "MULTIPLY", kappa,
                                                       math_node("c-1", "SUBTRACT", cosine, 1.0)))
    tail = math_node("1-e^-2κ", "SUBTRACT", 1.0, math_node("e^-2κ", "EXPONENT", math_node("-2κ", "MULTIPLY", kappa, -2.0)))
    higher = math_node("lobe", "DIVIDE", math_node("2κ e", "MULTIPLY", math_node("2κ", "MULTIPLY", kappa, 2.0), peak), tail)

    factor, rest = None, 1.0
    for light in range(lights):
        low_cosine, low_length = flux_ratio(f"ms_flux_low_{light}")
        b = math_node(f"low a {light}", "MAXIMUM",
                      math_node(f"low a cap {light}", "MINIMUM",
                                math_node(f"g|r_l| {light}", "MULTIPLY", low_length, mean_cosine), 0.98), -0.98)
        b2 = math_node(f"low a² {light}", "MULTIPLY", b, b)
        base = math_node(f"1+a²-2ac {light}", "SUBTRACT", math_node(f"1+a² {light}", "ADD", b2, 1.0),
                         math_node(f"2ac {light}", "MULTIPLY", math_node(f"2a {light}", "MULTIPLY", b, 2.0), low_cosine))
        low = math_node(f"low lobe {light}", "DIVIDE", math_node(f"1-a² low {light}", "SUBTRACT", 1.0, b2),
                        math_node(f"^1.5 {light}", "POWER", math_node(f"base floor {light}", "MAXIMUM", base, 1e-6), 1.5))
        share = add("ShaderNodeAttribute", f"ms_low_share_{light}", attribute_name=f"ms_low_share_{light}",
                    attribute_type="GEOMETRY").outputs["Fac"]
        term = math_node(f"s low {light}", "MULTIPLY", share, low)
        factor = term if factor is None else math_node(f"sum {light}", "ADD", factor, term)
        rest = math_node(f"rest {light}", "SUBTRACT", rest, share)
    if factor is None:
        return higher
    return math_node("by share", "ADD", factor, math_node("rest lobe", "MULTIPLY", rest, higher))


def bake(context, obj) -> Dict[str, Any]:
    """Bakes and wires `obj`; returns timings and whether the graph was reused."""
    import lightgraph as lg

    from . import convert

    if obj is None or obj.type != "VOLUME":
        raise ValueError("select a Volume object")
    volume_data = obj.data
    settings = volume_data.lightgraph
    material = obj.active_material
    node = convert.principled_volume(material)
    if node is None:
        raise ValueError(f"'{obj.name}' needs a material with a Principled Volume node")
    source = _source_path(volume_data)
    density_attribute = node.inputs["Density Attribute"].default_value if "Density Attribute" in node.inputs else "density"
    density_attribute = density_attribute or "density"
    start = time.perf_counter()
    shading = convert.shading_of(node)
    shading.update(scatter_scale=settings.scale, scatter_mask_power=settings.mask_power)
    graph_params = {"iterations": settings.iterations, "seed": settings.seed,
                    "scatter_density_scale": settings.scatter_density_scale,
                    "scatter_density_min": settings.scatter_density_min}
    key = (source, os.path.getmtime(source), density_attribute,
           tuple(sorted((k, v) for k, v in shading.items() if k in ("density_scale", "absorption", "scattering"))),
           tuple(sorted(graph_params.items())))
    reused = key in _GRAPHS
    if reused:
        graph = _GRAPHS[key]
        volume = graph.scene.volume
    else:
        volume = lg.Volume.open(source, density_grid=density_attribute, emission_grid="")
        graph = lg.Graph(lg.Scene(volume, [], **shading), **graph_params)
        _GRAPHS.clear()  # one kept graph per session is enough to re-light; memory stays bounded
        _GRAPHS[key] = graph
        _STATS["graphs_built"] += 1
    graph_seconds = time.perf_counter() - start
    scene = lg.Scene(volume, convert.lights_of(context.scene, obj), **shading)
    msg = lg.Msg.bake(graph, scene, grid_factor=settings.grid_factor, points_per_kernel=settings.points_per_kernel)
    _STATS["bakes"] += 1
    output = _output_path(obj)
    msg.write_with_volume(output, emission=True)
    settings.baked_path = output
    volume_data.filepath = output
    volume_data.grids.load()
    volume_data.render.precision = "FULL"
    # Without the bake's ms_flux grid (isotropic, or a skipped bake) the attribute reads zero and
    # the lobe is 1.
    # One low-order lobe per light the bake held apart: the file's ms_low_share_<l> grids.
    low_order_lights = sum(1 for g in volume_data.grids if g.name.startswith("ms_low_share_"))
    _wire_material(material, node, shading["anisotropy"], low_order_lights)
    context.scene.cycles.volume_bounces = 0  # Cycles: single scattering; LightGraph: the rest
    # Blender 5.0+: ray marching ("Biased") integrates the smooth baked emission along each camera
    # ray, where null-scattering tracking meets it only at random collisions. Against Cycles' own
    # bounces in its fastest mode, equal error came 1.7-2.0x sooner this way and 0.5x the other
    # (bench/blender/equal_error.py, plugins/blender/README.md). Earlier versions only ray-march.
    if hasattr(context.scene.cycles, "volume_biased"):
        context.scene.cycles.volume_biased = True
    return {"graph_reused": reused, "graph_seconds": graph_seconds,
            "bake_seconds": time.perf_counter() - start - graph_seconds, "path": output}


class LIGHTGRAPH_OT_bake(bpy.types.Operator):
    """Bake LightGraph multiple scattering for the active volume and wire it into its material"""
    bl_idname = "lightgraph.bake"
    bl_label = "Bake Multiple Scattering"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return context.object is not None and context.object.type == "VOLUME"

    def execute(self, context):
        try:
            info = bake(context, context.object)
        except Exception as error:  # reported in the UI, never a crash
            self.report({"ERROR"}, f"LightGraph: {error}")
            return {"CANCELLED"}
        how = "graph reused" if info["graph_reused"] else "new graph"
        self.report({"INFO"}, f"LightGraph: baked in {info['graph_seconds'] + info['bake_seconds']:.2f} s ({how}) "
                              f"-> {info['path']}")
        return {"FINISHED"}


class LIGHTGRAPH_PT_panel(bpy.types.Panel):
    bl_label = "LightGraph"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "data"

    @classmethod
    def poll(cls, context):
        return context.volume is not None

    def draw(self, context):
        settings = context.volume.lightgraph
        layout = self.layout
        layout.use_property_split = True
        for name in ("iterations", "points_per_kernel", "scatter_density_scale", "scatter_density_min",
                     "grid_factor", "mask_power", "scale", "seed"):
            layout.prop(settings, name)
        layout.operator(LIGHTGRAPH_OT_bake.bl_idname, icon="RENDER_STILL")
        if settings.baked_path:
            layout.label(text=f"Baked: {os.path.basename(settings.baked_path)}")


_CLASSES = (LightGraphSettings, LIGHTGRAPH_OT_bake, LIGHTGRAPH_PT_panel)


def register():
    for cls in _CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Volume.lightgraph = bpy.props.PointerProperty(type=LightGraphSettings)


def unregister():
    del bpy.types.Volume.lightgraph
    for cls in reversed(_CLASSES):
        bpy.utils.unregister_class(cls)
