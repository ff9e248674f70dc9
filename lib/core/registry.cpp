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
    return {scope, name, ParamType::Int, lo, hi, false, {double(def), 0, 0}, "", doc};
}
ParamSpec floatParam(const char* scope, const char* name, double def, double lo, double hi,
                     bool loExclusive, const char* doc) {
    return {scope, name, ParamType::Float, lo, hi, loExclusive, {def, 0, 0}, "", doc};
}
ParamSpec float3Param(const char* scope, const char* name, Vec3 def, double lo, double hi,
                      const char* doc) {
    return {scope, name, ParamType::Float3, lo, hi, false, {def.x, def.y, def.z}, "", doc};
}
ParamSpec stringParam(const char* scope, const char* name, const char* def, const char* doc) {
    return {scope, name, ParamType::String, 0, 0, false, {0, 0, 0}, def, doc};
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

        // --- light: lg_light_create
        float3Param("light", "direction", {0, -1, 0}, -kBig, kBig,
                    "distant: the direction in which light travels (normalised; not zero)."),
        float3Param("light", "position", {0, 0, 0}, -kBig, kBig, "point: position in world space."),
        float3Param("light", "color", {1, 1, 1}, 0, kBig, "Colour of the light (linear RGB)."),
        floatParam("light", "intensity", 1.0, 0, kBig, false,
                   "distant: irradiance; point: radiant intensity (W/sr); environment: radiance "
                   "scale of the map."),
        stringParam("light", "map", "",
                    "environment: lat-long radiance map read by OpenImageIO (EXR, HDR, ...); "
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
        intParam("render", "seed", 0, 0, kMaxInt, "Seed of every random decision of the render."),
        floatParam("render", "primary_step", 1.0, 0.01, 1e4, false,
                   "Step of camera rays, in density voxels."),
        floatParam("render", "shadow_step", 3.0, 0.01, 1e4, false,
                   "Step of shadow rays, in density voxels."),
        floatParam("render", "cutoff", 0.005, 0, 0.5, false,
                   "Transmittance below which a ray continues only by Russian roulette "
                   "(unbiased early termination); 0 disables termination."),

        // --- image: lg_image_write
        intParam("image", "half", 0, 0, 1, "EXR: 1 writes half floats, 0 full floats."),
        stringParam("image", "compression", "zip", "EXR compression: none, rle, zip, zips, piz."),
        stringParam("image", "display", "",
                    "Previews: OpenColorIO display ('' for the config's default)."),
        stringParam("image", "view", "", "Previews: OpenColorIO view ('' for the default)."),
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
