// The parameter registry: every parameter of the library, in one table.
// Defaults follow the reference implementation (SPEC-lightgraph.md §1.2) where it gives one,
// in physical units: coefficients are per world length per unit density.
#include <cfloat>

#include "core/params.h"

namespace lg {

namespace {

constexpr double kBig = 1e12;        // upper bound for scales: finite, far past any sane use
constexpr double kMaxInt = 2147483647.0;

ParamSpec intParam(const char* scope, const char* name, int64_t def, double lo, double hi,
                   const char* doc) {
    return {scope, name, ParamType::Int, lo, hi, false, false, {double(def), 0, 0}, "", doc};
}
ParamSpec floatParam(const char* scope, const char* name, double def, double lo, double hi,
                     bool loExclusive, const char* doc) {
    return {scope, name, ParamType::Float, lo, hi, loExclusive, false, {def, 0, 0}, "", doc};
}
// A float in the open interval (lo, hi).
ParamSpec openFloatParam(const char* scope, const char* name, double def, double lo, double hi, const char* doc) {
    return {scope, name, ParamType::Float, lo, hi, true, true, {def, 0, 0}, "", doc};
}
ParamSpec float3Param(const char* scope, const char* name, Vec3 def, double lo, double hi,
                      const char* doc) {
    return {scope, name, ParamType::Float3, lo, hi, false, false, {def.x, def.y, def.z}, "", doc};
}
ParamSpec stringParam(const char* scope, const char* name, const char* def, const char* doc) {
    return {scope, name, ParamType::String, 0, 0, false, false, {0, 0, 0}, def, doc};
}

std::vector<ParamSpec> buildRegistry() {
    const double inf = DBL_MAX;
    return {
        // --- volume: lg_volume_open
        stringParam("volume", "density_grid", "density", "Name of the float grid of densities."),
        stringParam("volume", "emission_grid", "temperature",
                    "Name of the float grid driving emission through the temperature ramp "
                    "(e.g. 'temperature' or 'flame'); '' for none. The default may be absent."),

        // --- procedural: lg_volume_create_procedural
        intParam("procedural", "resolution", 128, 4, 1024,
                 "Voxels across the procedural volume's 2-unit extent."),
        intParam("procedural", "seed", 0, 0, kMaxInt, "Seed of the procedural noise."),

        // --- shading: lg_scene_create
        floatParam("shading", "density_scale", 1.0, 0, kBig, false,
                   "Multiplier of the grid's density."),
        floatParam("shading", "density_max", 100.0, 0, inf, true,
                   "Clamp of the scaled density (applied after every multiplier)."),
        floatParam("shading", "shadow_density_scale", 1.0, 0, kBig, false,
                   "Extra density multiplier on shadow rays (1 is physical)."),
        float3Param("shading", "absorption", {0.1, 0.1, 0.1}, 0, kBig,
                    "Absorption coefficient per world length per unit density (RGB)."),
        float3Param("shading", "scattering", {1.5, 1.5, 1.5}, 0, kBig,
                    "Scattering coefficient per world length per unit density (RGB)."),
        stringParam("shading", "color_space", "",
                    "OpenColorIO colour space of volume_color, scatter_tint and the emission ramp's colours "
                    "('' for the working space); absorption and scattering are per working-space channel."),
        float3Param("shading", "volume_color", {1, 1, 1}, 0, 1,
                    "Tint of scattered light: the single-scattering albedo is "
                    "volume_color * scattering / (scattering + absorption)."),
        floatParam("shading", "emission_scale", 0.0, 0, kBig, false,
                   "Multiplier of emission; 0 disables emission work entirely."),
        stringParam("shading", "emission_ramp",
                    "0:0,0,0 0.33:1,0.076,0 0.66:1,0.322,0 1:1,0.45,0.15",
                    "Temperature colour ramp: space-separated 'position:r,g,b' entries with "
                    "positions strictly increasing from 0 to 1; linear RGB emission per world "
                    "length, interpolated linearly."),
        floatParam("shading", "emission_temperature_min", 0.0, -kBig, kBig, false,
                   "Emission-grid value mapped to ramp position 0."),
        floatParam("shading", "emission_temperature_max", 1.0, -kBig, kBig, false,
                   "Emission-grid value mapped to ramp position 1 (must exceed the minimum)."),
        floatParam("shading", "scatter_scale", 1.0, 0, kBig, false,
                   "Multiplier of multiple scattering read from the multiple-scattering grid (1: as the "
                   "probes calibrated it, docs/multiple-scattering.md)."),
        float3Param("shading", "scatter_tint", {1, 1, 1}, 0, kBig,
                    "Per-channel multiplier of multiple scattering (the original's inverse scattering "
                    "tint in legacy mode)."),
        stringParam("shading", "emission_model", "per_length",
                    "How emission enters: 'per_length' (an emission coefficient per world length, as "
                    "Cycles) or 'opacity' (a radiance weighted by each step's opacity, as the original "
                    "LightGraph)."),
        floatParam("shading", "scatter_mask_power", 1.0, 0, 16, false,
                   "Exponent p of the density mask clamp(density, 0, 1)^p that restores fine detail "
                   "in the coarse multiple-scattering grid; 0 disables the mask."),
        floatParam("shading", "scatter_mask_density", 1.0, 0, kBig, true,
                   "Primary density (scaled and clamped, per world length) at which the mask reaches 1: "
                   "clamp(density / this, 0, 1)^p (legacy mode: 1 per voxel, the original's units)."),
        openFloatParam("shading", "anisotropy", 0.0, -1, 1,
                       "Henyey-Greenstein asymmetry g of the phase function: 0 isotropic, > 0 scatters "
                       "forward (along the light's direction of travel; clouds 0.8-0.9), < 0 backward."),
        openFloatParam("shading", "anisotropy_back", 0.0, -1, 1,
                       "Asymmetry g of a second Henyey-Greenstein lobe (usually backward, < 0), mixed in "
                       "with weight anisotropy_back_weight."),
        floatParam("shading", "anisotropy_back_weight", 0.0, 0, 1, false,
                   "Weight of the second lobe: phase = (1 - w) HG(anisotropy) + w HG(anisotropy_back); "
                   "0 is a single lobe."),

        // --- graph: lg_graph_create (SPEC-lightgraph.md §2-3)
        intParam("graph", "iterations", 10, 1, 1000000, "Number of independent random graphs (lambda)."),
        intParam("graph", "first_iteration", 0, 0, 1000000000,
                 "Global index of the first iteration: a piece of a bake split across processes builds "
                 "iterations first_iteration ... + iterations - 1 exactly as a whole bake would."),
        intParam("graph", "seed", 0, 0, kMaxInt, "Seed of point throwing."),
        intParam("graph", "points", 750, 2, 100000, "Target number of vertices per graph."),
        intParam("graph", "max_edges", 12, 1, 256, "Maximum edges per vertex (nearest first)."),
        floatParam("graph", "connection_radius", 1.7, 0, 100, true,
                   "Edges join vertices closer than this multiple of the final minimum spacing."),
        floatParam("graph", "initial_spacing", 0.13, 0, 10, true,
                   "Initial minimum spacing of points, as a fraction of the mean extent of the volume."),
        floatParam("graph", "dart_density", 0.001, 0, kBig, false,
                   "Raw grid density a candidate point needs to be accepted."),
        intParam("graph", "darts_per_point", 27, 1, 100000,
                 "Candidate points thrown per graph, per target point (the original threw 10^6 "
                 "per graph into the bounding box; ours land inside active voxels)."),
        floatParam("graph", "growth_power", 0.17, 0, 1, true,
                   "Exponent of the expected point count schedule that adapts the spacing."),
        intParam("graph", "growth_checks", 100, 1, 100000, "Times the spacing adapts during throwing."),
        floatParam("graph", "step", 3.0, 0.01, 1e4, false,
                   "Step, in density voxels, of edge marching and of vertex shadow rays."),
        floatParam("graph", "scatter_density_scale", 1.0, 0, kBig, false,
                   "Density multiplier of the medium light diffuses through (edges, vertex shadows); "
                   "1 is the physical medium (the original's 0.35 in legacy mode)."),
        floatParam("graph", "scatter_density_min", 0.025, 0, kBig, false,
                   "Minimum density along edges inside the volume's active region."),
        floatParam("graph", "path_cutoff", 1e-6, 0, 0.1, false,
                   "Paths whose transmittance (in the most transmissive channel) is below this carry no "
                   "light and are not searched further; 0 keeps every path."),
        stringParam("graph", "spacing_update", "tempered",
                    "How the minimum spacing follows the point-count schedule: 'tempered' — shrinking only as far "
                    "as the spacing turned darts away; 'ratio' — by the whole count ratio, as the original."),
        stringParam("graph", "dart_region", "active",
                    "Where candidate points are drawn: 'active' — the active voxels' cells; 'box' — their centres' "
                    "bounding box, as the original (darts_per_point then counts darts in the whole box)."),
        stringParam("graph", "edge_order", "nearest",
                    "Which partners within the connection radius a vertex's edges go to: 'nearest' first, or "
                    "'index' — the first in acceptance order, as the original LightGraph's greedy loop."),
        stringParam("graph", "quadrature", "unbiased",
                    "unbiased: edge depths by the midpoint rule; legacy: the original LightGraph's samples every "
                    "step from one step off the edge's start — for matching its renders."),
        intParam("graph", "path_cache_mb", 1024, 0, 1000000,
                 "Memory for all-pairs path depths kept in the graph; above it paths are recomputed "
                 "at every bake."),

        // --- msg: lg_msg_bake (SPEC-lightgraph.md §3.7-3.11)
        intParam("msg", "grid_factor", 0, 0, 64,
                 "Multiple-scattering grid voxel size, in density voxels; 0: as fine as the probes' correction "
                 "resolves (a third of its kernel radius), or 4 without probes."),
        intParam("msg", "points_per_kernel", 3, 1, 100000,
                 "k: points per graph under the Gaussian kernel (the kernel holds k x iterations)."),
        floatParam("msg", "kernel_tail_weight", 0.1, 0, 1, true, "Gaussian weight at the kernel radius."),
        intParam("msg", "points_per_cell", 8, 1, 1000,
                 "Points per cell targeted by the point-grid voxel size the kernel radius derives from."),
        intParam("msg", "light_sample_scale", 10, 1, 1000,
                 "Environment-light samples per vertex: this times the light's samples (when above 1)."),
        floatParam("msg", "cutoff", 0.005, 0, 0.5, false,
                   "Transmittance below which vertex shadow rays continue only by Russian roulette."),
        intParam("msg", "seed", 0, 0, kMaxInt, "Seed of vertex lighting."),
        stringParam("msg", "energy_model", "escape",
                    "Light diffusion carries: 'escape' — what a vertex's scattered light feeds in all later "
                    "orders, L·P/(1 − albedo·P), P the chance it meets the medium again; 'conserve' — all "
                    "received light, as the original LightGraph."),
        stringParam("msg", "shadow_cache", "on",
                    "on: the light at graph vertices is read from the scene's light caches (those of "
                    "the render parameter shadow_cache, at its default resolutions, built once and shared "
                    "with renders that use them); off: marched. The probes always march."),
        intParam("msg", "escape_directions", 16, 1, 1024,
                 "Directions per vertex that estimate the chance P of scattering again (energy_model escape)."),
        stringParam("msg", "calibration", "auto",
                    "Path-traced probes that measure the multiple scattering the grid should hold and "
                    "correct it in space: 'probes', 'off', or 'auto' (probes with energy_model escape, "
                    "off with conserve)."),
        intParam("msg", "probes", 32768, 16, 1000000,
                 "Probe positions (drawn in proportion to density), each estimated by two random walks."),
        intParam("msg", "probe_kernel", 384, 2, 1000000,
                 "Probes under the correction's Gaussian kernel, on average: larger is smoother and "
                 "less noisy, smaller follows the probes more closely."),
        intParam("msg", "directional_probes", 4, 1, 64,
                 "With an anisotropic phase, the bake traces this many times 'probes' and holds as many "
                 "times 'probe_kernel' under its kernel (the same radius, less noise): the directional "
                 "term is fitted to the probes' flux, noisier than their fluence (docs/trade.md)."),
        stringParam("msg", "probe_weighting", "visible",
                    "Where probes go: 'visible' — in proportion to density times the mean transmittance "
                    "to outside (what any camera sees), 'mass' — in proportion to density."),
        intParam("msg", "probe_density_knots", 8, 0, 64,
                 "Knots of the lookup's density response the probes fit (log-density, from the 2% to the "
                 "98% quantile of the probes' densities); 0 fits none."),
        intParam("msg", "probe_contrast_knots", 8, 0, 64,
                 "Knots of the lookup's contrast response the probes fit: a factor of the density over its "
                 "mean across the MSG voxel (log contrast, from the 2% to the 98% quantile at the probes), "
                 "so that multiple scattering does not follow the density into filaments and gaps finer "
                 "than the grid; 0 fits none."),
        intParam("msg", "probe_openness_knots", 8, 0, 64,
                 "Knots of the grid's openness response the probes fit: a factor of each MSG voxel's mean "
                 "transmittance to outside over 26 directions (log, from the 2% to the 98% quantile at "
                 "the probes), baked into the voxels, so that multiple scattering falls towards the "
                 "medium's open faces and rises in its closed depths at scales the correction's kernel "
                 "cannot follow; 0 fits none. Isotropic phases only (under an anisotropic one it is not "
                 "fitted: docs/multiple-scattering.md)."),
        stringParam("msg", "keep_probes", "off",
                    "on: the MSG keeps the bake's probes as traced (positions, fluence, flux, openness, and "
                    "the directional grids there) for lg_msg_probes, to analyse the estimate against them "
                    "(bench/trade/probe_bins.py); off: they are freed after the bake. No effect on the MSG."),
        floatParam("msg", "probe_step", 2.0, 0.05, 1e4, false,
                   "Step, in density voxels, of the probes' free flights and shadow rays."),
        stringParam("msg", "phase_similarity", "off",
                    "on: with an anisotropic phase, light diffuses through the graph in the similarity "
                    "relation's reduced medium, scattering * (1 - mean g); off: in the true medium, "
                    "which measured closer (docs/trade.md). The probes always sample the phase exactly."),
        stringParam("msg", "quadrature", "unbiased",
                    "unbiased: vertex shadow rays jittered, with Russian roulette (or the light caches); legacy: "
                    "the original LightGraph's fixed steps from one step off the vertex, densities below cutoff "
                    "per voxel skipped, |T|^2 < cutoff blocked — for matching its renders."),
        floatParam("msg", "skip_below", 0.01, 0, 1, false,
                   "Skip the bake (an MSG of zeros, with a log line) when the probes find multiple "
                   "scattering below this fraction of single scattering; 0 never skips."),

        // --- light: lg_light_create
        float3Param("light", "direction", {0, -1, 0}, -kBig, kBig,
                    "distant: the direction in which light travels (normalised; not zero)."),
        float3Param("light", "position", {0, 0, 0}, -kBig, kBig, "point: position in world space."),
        float3Param("light", "color", {1, 1, 1}, 0, kBig, "Colour of the light, in 'color_space'."),
        stringParam("light", "color_space", "",
                    "OpenColorIO colour space of 'color' ('' for the working space, the config's scene_linear)."),
        floatParam("light", "intensity", 1.0, 0, 1e30, false,
                   "distant: irradiance; point: radiant intensity (W/sr); environment: radiance "
                   "scale of the map."),
        stringParam("light", "map_color_space", "",
                    "environment: OpenColorIO colour space of the map ('' for the file's: its metadata, e.g. "
                    "an EXR's colorSpace or sRGB for 8-bit PNG, else the config's file rules)."),
        stringParam("light", "map", "",
                    "environment: lat-long radiance map (EXR through OpenEXR; HDR, PNG, ... through OpenImageIO); "
                    "'' for a constant colour."),
        float3Param("light", "rotation", {0, 0, 0}, -360, 360,
                    "environment: Euler rotation of the map in degrees (X, then Y, then Z)."),
        intParam("light", "samples", 1, 1, 1024,
                 "environment: importance-sampled directions per shading point."),

        // --- camera: lg_camera_create
        float3Param("camera", "position", {0, 0, 0}, -kBig, kBig, "Eye position in world space."),
        float3Param("camera", "look_at", {0, 0, -1}, -kBig, kBig,
                    "Point the camera looks at (excludes 'rotation')."),
        float3Param("camera", "up", {0, 1, 0}, -kBig, kBig, "Up vector used with 'look_at'."),
        float3Param("camera", "rotation", {0, 0, 0}, -360, 360,
                    "Euler rotation in degrees (X, then Y, then Z) of a camera that looks down "
                    "-Z with +Y up (excludes 'look_at')."),
        floatParam("camera", "focal_length", 50.0, 0, 1e6, true,
                   "Focal length in mm on a sensor 'sensor_width' wide (excludes 'fov')."),
        floatParam("camera", "sensor_width", 36.0, 0, 1e6, true, "Sensor width in mm."),
        floatParam("camera", "fov", 39.6, 0, 179, true,
                   "Horizontal field of view in degrees (excludes 'focal_length')."),

        // --- render: lg_render_tile
        intParam("render", "samples", 1, 1, 65536, "Camera rays per pixel (jittered)."),
        intParam("render", "ms_bounces", 0, 0, 64,
                 "Multiple scattering: 0 reads the multiple-scattering grid along camera rays (the "
                 "paper's estimator, no noise); b > 0 traces b real scattering bounces from one point "
                 "per camera ray (free flights, next-event estimation) and then reads the grid: noisier, "
                 "and closer to a path tracer as b grows."),
        intParam("render", "seed", 0, 0, kMaxInt, "Seed of every random decision of the render."),
        floatParam("render", "primary_step", 1.0, 0.01, 1e4, false,
                   "Step of camera rays, in density voxels."),
        floatParam("render", "primary_step_max", 7.0, 0.01, 7, false,
                   "Longest step of camera rays, in density voxels: steps grow from primary_step "
                   "where a coarse bound of the density keeps their optical depth under "
                   "primary_optical_step. At or below primary_step: fixed steps."),
        floatParam("render", "primary_optical_step", 0.2, 0.001, 10, false,
                   "Optical depth an adaptive camera-ray step may reach (by the density's bound)."),
        floatParam("render", "shadow_step", 3.0, 0.01, 1e4, false,
                   "Step of shadow rays, in density voxels."),
        stringParam("render", "shadow_cache", "on",
                    "on: shadow rays are read from light caches built once per scene (a deep-shadow "
                    "volume per distant or point light, a coarse lattice of shadowed sky light per "
                    "environment light); off: marched at every step (exact, for references)."),
        intParam("render", "shadow_cache_resolution", 256, 8, 1024,
                 "Most shadow-cache nodes along the density's longest axis (never finer than its voxels)."),
        intParam("render", "environment_cache_resolution", 64, 4, 256,
                 "Most environment-cache nodes along the density's longest axis."),
        intParam("render", "environment_cache_samples", 0, 0, 65536,
                 "Directions the environment cache gathers at every node (importance-sampled by the light); 0: by the "
                 "sky's share of the scene's light, 32 for a sky alone down to 16 beside a sun of twice its light."),
        stringParam("render", "quadrature", "unbiased",
                    "unbiased: jittered lattices, Russian roulette, light caches as shadow_cache says; legacy: "
                    "the original LightGraph's quadrature (steps anchored at each ray's origin, jittered by "
                    "+-25%, densities below cutoff per voxel skipped, rays ended when |T|^2 < cutoff, shadow rays "
                    "marched from one step off the point) — biased, for matching its renders."),
        floatParam("render", "cutoff", 0.005, 0, 0.5, false,
                   "Transmittance below which a ray continues only by Russian roulette "
                   "(unbiased early termination); 0 disables termination."),

        // --- image: lg_image_write
        intParam("image", "half", 0, 0, 1, "EXR: 1 writes half floats, 0 full floats."),
        stringParam("image", "compression", "zip", "EXR compression: none, rle, zip, zips, piz."),
        stringParam("image", "display", "",
                    "Previews: OpenColorIO display ('' for the config's default)."),
        stringParam("image", "view", "", "Previews: OpenColorIO view ('' for the default)."),
        stringParam("image", "look", "", "Previews: OpenColorIO look applied before the view ('' for none)."),
        stringParam("image", "output_color_space", "",
                    "EXR: OpenColorIO colour space the layers are written in ('' for the working space); "
                    "the file names its space and, where known, its primaries."),
        floatParam("image", "exposure", 0.0, -64, 64, false, "Previews: exposure in stops."),
        stringParam("image", "aov_naming", "default",
                    "EXR layer names: 'default' (single, multiple, emission) or 'legacy' "
                    "(direct, scatter, emission, as the original LightGraph wrote)."),
    };
}

}  // namespace

const std::vector<ParamSpec>& paramRegistry() {
    static const std::vector<ParamSpec> registry = buildRegistry();
    return registry;
}

}  // namespace lg
