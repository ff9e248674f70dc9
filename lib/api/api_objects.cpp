// Entry points that create the immutable objects: volumes, lights, scenes, cameras.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "scene/light_cache.h"
#include "api/handles.h"
#include "core/math.h"
#include "image/image_io.h"
#include "volume/procedural.h"

using lg::Status;
using lg::api::dictOf;
using lg::api::guard;
using lg::api::require;

namespace {

// A colour parameter converted from `space` into the working space. What the working space
// cannot hold as this parameter (a component below 0, or above `maxValue`) is clamped, with a
// warning: a colour outside the working space's gamut.
lg::Rgb colourInWorkingSpace(const lg::Context& context, const lg::ColorConfig& color, const std::string& space,
                             lg::Rgb value, const std::string& what, float maxValue) {
    lg::Rgb out = color.toWorking(space, value);
    bool clamped = false;
    for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(out[c]))
            lg::fail(Status::InvalidArgument, what + " converted from '" + space + "' to '" + color.workingSpace() +
                                                  "' is not finite");
        const float held = std::clamp(out[c], 0.0f, maxValue);
        clamped |= held != out[c];
        out[c] = held;
    }
    if (clamped)
        context.log(lg::LogLevel::Warning, what + " (" + std::to_string(value.r) + ", " + std::to_string(value.g) +
                                               ", " + std::to_string(value.b) + ") in '" + space +
                                               "' lies outside what '" + color.workingSpace() +
                                               "' holds for it and was clamped");
    return out;
}

std::shared_ptr<const lg::Light> makeLight(const lg::Context& context, const lg::ColorConfig& color,
                                           const std::string& type, const lg::ParamReader& params) {
    const std::string space = color.resolve(params.getString("color_space"), "parameter 'color_space' (light)");
    const lg::Rgb tint = colourInWorkingSpace(context, color, space, lg::toRgb(params.getFloat3("color")),
                                              "the light's 'color'", HUGE_VALF) *
                         float(params.getFloat("intensity"));
    if (type == "distant") {
        params.restrictTo({"direction", "color", "color_space", "intensity"}, "a distant light");
        return std::make_shared<lg::DistantLight>(params.getFloat3("direction"), tint);
    }
    if (type == "point") {
        params.restrictTo({"position", "color", "color_space", "intensity"}, "a point light");
        return std::make_shared<lg::PointLight>(params.getFloat3("position"), tint);
    }
    if (type == "environment") {
        params.restrictTo({"map", "map_color_space", "color", "color_space", "intensity", "rotation", "samples"},
                          "an environment light");
        const std::string path = params.getString("map");
        lg::RgbImage image;
        if (!path.empty()) {
            image = lg::readRgbImage(path);
            const std::string given = params.getString("map_color_space");
            const std::string mapSpace = given.empty() ? color.imageSpace(path, image.colorSpace)
                                                       : color.resolve(given, "parameter 'map_color_space'");
            if (mapSpace != color.workingSpace()) {
                color.toWorking(mapSpace, image.rgb.data(), image.rgb.size() / 3);
                for (float& v : image.rgb)  // out of gamut, or not finite after a faulty transform
                    v = std::isfinite(v) ? std::max(v, 0.0f) : 0.0f;
            }
            context.log(lg::LogLevel::Info, "environment map '" + path + "': read as '" + mapSpace + "'" +
                                                (given.empty() ? " (OpenImageIO: '" + image.colorSpace + "')" : "") +
                                                ", rendered in '" + color.workingSpace() + "'");
        } else if (!params.getString("map_color_space").empty()) {
            lg::fail(Status::InvalidArgument, "parameter 'map_color_space' is set but the light has no 'map'");
        }
        return std::make_shared<lg::EnvironmentLight>(image.width, image.height, std::move(image.rgb), tint,
                                                      lg::rotationEuler(params.getFloat3("rotation")),
                                                      int(params.getInt("samples")));
    }
    lg::fail(Status::InvalidArgument, "unknown light type '" + type +
                                          "'; expected distant, point or environment");
}

// The shading's colours from its 'color_space' into the working space; its coefficients
// (absorption, scattering) are the working space's channels already.
void convertShadingColours(const lg::Context& context, const lg::ColorConfig& color, const lg::ParamReader& params,
                           lg::Shading& shading) {
    const std::string space = color.resolve(params.getString("color_space"), "parameter 'color_space' (shading)");
    if (space == color.workingSpace()) return;
    shading.volumeColor = colourInWorkingSpace(context, color, space, shading.volumeColor, "'volume_color'", 1.0f);
    shading.scatterTint = colourInWorkingSpace(context, color, space, shading.scatterTint, "'scatter_tint'", HUGE_VALF);
    std::vector<lg::ColorRamp::Entry> ramp = shading.emissionRamp.entries();
    for (auto& entry : ramp)
        entry.color = colourInWorkingSpace(context, color, space, entry.color, "an 'emission_ramp' colour", HUGE_VALF);
    shading.emissionRamp = lg::ColorRamp(std::move(ramp));
    shading.finalize();
}

}  // namespace

extern "C" {

lg_status lg_volume_open(lg_context* context, const char* path, const lg_params* params, lg_volume** out) {
    return guard(__func__, [&] {
        require(context, "context");
        require(path, "path");
        require(out, "out");
        const lg::ParamReader reader(dictOf(params), LG_SCOPE_VOLUME);
        lg::VolumeOpenOptions options;
        options.densityGrid = reader.getString("density_grid");
        options.emissionGrid = reader.getString("emission_grid");
        options.emissionRequired = reader.isSet("emission_grid") && !options.emissionGrid.empty();
        if (options.densityGrid.empty())
            lg::fail(Status::InvalidArgument, "parameter 'density_grid' is empty");
        options.context = &context->context;
        auto handle = std::make_unique<lg_volume>();
        handle->volume = lg::openVolume(path, options);
        context->context.log(lg::LogLevel::Info, "opened " + handle->volume->description() + ": " +
                                                     std::to_string(handle->volume->activeVoxels()) + " active voxels");
        *out = handle.release();
    });
}

lg_status lg_volume_create_dense(lg_context* context, const float* density, const float* emission, int32_t nx,
                                 int32_t ny, int32_t nz, double voxel_size, const double origin[3],
                                 lg_volume** out) {
    return guard(__func__, [&] {
        require(context, "context");
        require(density, "density");
        require(origin, "origin");
        require(out, "out");
        const int32_t dims[3] = {nx, ny, nz};
        for (int i = 0; i < 3; ++i)
            if (dims[i] <= 0 || dims[i] > 65536)
                lg::fail(Status::InvalidArgument, std::string("dimension n") + "xyz"[i] + " is " +
                                                      std::to_string(dims[i]) + "; expected 1 to 65536");
        if (double(nx) * ny * nz > 4e9)
            lg::fail(Status::InvalidArgument, "dense volume of " + std::to_string(nx) + "x" + std::to_string(ny) +
                                                  "x" + std::to_string(nz) + " voxels is too large (limit 4e9)");
        if (!(voxel_size > 0) || !std::isfinite(voxel_size))
            lg::fail(Status::InvalidArgument, "voxel_size must be positive and finite");
        for (int i = 0; i < 3; ++i)
            if (!std::isfinite(origin[i])) lg::fail(Status::InvalidArgument, "origin is not finite");
        // The grids at worst hold every voxel (zeros become background, but the caller's values
        // are only known once read).
        context->context.checkMemory(lg::volumeBytes(double(nx) * ny * nz) * (emission ? 2 : 1),
                                     "a dense volume of " + std::to_string(nx) + "x" + std::to_string(ny) + "x" +
                                         std::to_string(nz) + " voxels");
        auto handle = std::make_unique<lg_volume>();
        handle->volume = lg::createDenseVolume(density, emission, nx, ny, nz, voxel_size,
                                               {origin[0], origin[1], origin[2]}, "dense volume");
        *out = handle.release();
    });
}

lg_status lg_volume_create_procedural(lg_context* context, const char* kind, const lg_params* params,
                                      lg_volume** out) {
    return guard(__func__, [&] {
        require(context, "context");
        require(kind, "kind");
        require(out, "out");
        const lg::ParamReader reader(dictOf(params), LG_SCOPE_PROCEDURAL);
        if (std::string(kind) != "cloud")
            lg::fail(Status::InvalidArgument, "unknown procedural volume '" + std::string(kind) + "'; expected cloud");
        const int resolution = int(reader.getInt("resolution"));
        const uint32_t seed = uint32_t(reader.getInt("seed"));
        const double voxels = std::pow(double(resolution), 3);  // a dense array, then its grid
        context->context.checkMemory(voxels * sizeof(float) + lg::volumeBytes(voxels),
                                     "a procedural cloud of resolution " + std::to_string(resolution));
        auto handle = std::make_unique<lg_volume>();
        context->context.run([&] { handle->volume = lg::createProceduralCloud(resolution, seed); });
        *out = handle.release();
    });
}

lg_status lg_volume_write(const lg_volume* volume, const char* path) {
    return guard(__func__, [&] {
        require(volume, "volume");
        require(path, "path");
        lg::writeVolume(*volume->volume, path);
    });
}

lg_status lg_volume_retain(lg_volume* volume) { return lg::api::retain(__func__, volume); }
lg_status lg_volume_release(lg_volume* volume) { return lg::api::release(__func__, volume); }

lg_status lg_volume_bounds(const lg_volume* volume, double min_out[3], double max_out[3]) {
    return guard(__func__, [&] {
        require(volume, "volume");
        require(min_out, "min_out");
        require(max_out, "max_out");
        for (int i = 0; i < 3; ++i) {
            min_out[i] = volume->volume->boundsMin()[i];
            max_out[i] = volume->volume->boundsMax()[i];
        }
    });
}

lg_status lg_volume_voxel_size(const lg_volume* volume, double* out) {
    return guard(__func__, [&] {
        require(volume, "volume");
        require(out, "out");
        *out = volume->volume->voxelSize();
    });
}

lg_status lg_volume_active_voxels(const lg_volume* volume, uint64_t* out) {
    return guard(__func__, [&] {
        require(volume, "volume");
        require(out, "out");
        *out = volume->volume->activeVoxels();
    });
}

lg_status lg_volume_has_emission(const lg_volume* volume, int32_t* out) {
    return guard(__func__, [&] {
        require(volume, "volume");
        require(out, "out");
        *out = volume->volume->hasEmission() ? 1 : 0;
    });
}

lg_status lg_volume_index_box(const lg_volume* volume, int32_t index_min[3], int32_t dims[3],
                              double index_to_world[16]) {
    return guard(__func__, [&] {
        require(volume, "volume");
        const lg::IndexBox box = lg::indexBox(*volume->volume);
        if (index_min) std::copy(box.min, box.min + 3, index_min);
        if (dims) std::copy(box.dims, box.dims + 3, dims);
        if (index_to_world) std::copy(box.indexToWorld, box.indexToWorld + 16, index_to_world);
    });
}

lg_status lg_volume_copy_dense(const lg_volume* volume, const char* grid, const int32_t index_min[3],
                               const int32_t dims[3], float* out, size_t out_count) {
    return guard(__func__, [&] {
        require(volume, "volume");
        require(grid, "grid");
        require(index_min, "index_min");
        require(dims, "dims");
        require(out, "out");
        const std::string name = grid;
        if (name != "density" && name != "emission")
            lg::fail(lg::Status::InvalidArgument, "grid '" + name + "' is neither 'density' nor 'emission'");
        uint64_t count = 1;
        for (int a = 0; a < 3; ++a) {
            if (dims[a] <= 0)
                lg::fail(lg::Status::InvalidArgument, "dims[" + std::to_string(a) + "] = " +
                                                          std::to_string(dims[a]) + " is not positive");
            if (int64_t(index_min[a]) + dims[a] > INT32_MAX)
                lg::fail(lg::Status::InvalidArgument, "the box leaves the 32-bit index range");
            count *= uint64_t(dims[a]);
        }
        if (count > (uint64_t(1) << 31))
            lg::fail(lg::Status::InvalidArgument, "a dense box of " + std::to_string(count) +
                                                      " values is above the 2^31 limit");
        if (count != out_count)
            lg::fail(lg::Status::InvalidArgument, "out_count is " + std::to_string(out_count) + ", the box holds " +
                                                      std::to_string(count) + " values");
        lg::copyDense(*volume->volume, name == "emission", index_min, dims, out);
    });
}

lg_status lg_vdb_inspect(lg_context* context, const char* path, lg_vdb_info** out) {
    return guard(__func__, [&] {
        require(context, "context");
        require(path, "path");
        require(out, "out");
        auto info = std::make_unique<lg_vdb_info>();
        info->grids = lg::inspectVdb(path);
        *out = info.release();
    });
}

lg_status lg_vdb_info_release(lg_vdb_info* info) {
    return guard(__func__, [&] { delete info; });
}

lg_status lg_vdb_info_grid_count(const lg_vdb_info* info, size_t* out) {
    return guard(__func__, [&] {
        require(info, "info");
        require(out, "out");
        *out = info->grids.size();
    });
}

lg_status lg_vdb_info_grid(const lg_vdb_info* info, size_t index, const char** name, const char** value_type,
                           uint64_t* active_voxels, double* voxel_size, double bounds_min[3],
                           double bounds_max[3], double* value_min, double* value_max) {
    return guard(__func__, [&] {
        require(info, "info");
        if (index >= info->grids.size())
            lg::fail(Status::InvalidArgument, "grid index " + std::to_string(index) + " is out of range (count " +
                                                  std::to_string(info->grids.size()) + ")");
        const lg::VdbGridInfo& g = info->grids[index];
        if (name) *name = g.name.c_str();
        if (value_type) *value_type = g.valueType.c_str();
        if (active_voxels) *active_voxels = g.activeVoxels;
        if (voxel_size) *voxel_size = g.voxelSize;
        for (int i = 0; i < 3; ++i) {
            if (bounds_min) bounds_min[i] = g.boundsMin[i];
            if (bounds_max) bounds_max[i] = g.boundsMax[i];
        }
        if (value_min) *value_min = g.valueMin;
        if (value_max) *value_max = g.valueMax;
    });
}

lg_status lg_light_create(lg_context* context, const char* type, const lg_params* params, lg_light** out) {
    return guard(__func__, [&] {
        require(context, "context");
        require(type, "type");
        require(out, "out");
        const lg::ParamReader reader(dictOf(params), LG_SCOPE_LIGHT);
        const auto color = context->color();
        auto handle = std::make_unique<lg_light>();
        handle->light = makeLight(context->context, *color, type, reader);
        handle->workingSpace = color->workingSpace();
        *out = handle.release();
    });
}

lg_status lg_light_retain(lg_light* light) { return lg::api::retain(__func__, light); }
lg_status lg_light_release(lg_light* light) { return lg::api::release(__func__, light); }

lg_status lg_scene_create(lg_context* context, lg_volume* volume, lg_light* const* lights, size_t light_count,
                          const lg_params* params, lg_scene** out) {
    return guard(__func__, [&] {
        require(context, "context");
        require(volume, "volume");
        require(out, "out");
        if (light_count > 0) require(lights, "lights");
        if (light_count > 100000) lg::fail(Status::InvalidArgument, "light_count is absurd");
        const lg::ParamReader reader(dictOf(params), LG_SCOPE_SHADING);
        auto scene = std::make_shared<lg::Scene>();
        scene->volume = volume->volume;
        scene->shading = lg::Shading::fromParams(reader);
        const auto color = context->color();
        convertShadingColours(context->context, *color, reader, scene->shading);
        scene->workingSpace = color->workingSpace();
        scene->lightCaches = std::make_shared<lg::LightCacheStore>();
        for (size_t i = 0; i < light_count; ++i) {
            if (!lights[i]) lg::fail(Status::InvalidArgument, "lights[" + std::to_string(i) + "] is NULL");
            if (lights[i]->workingSpace != scene->workingSpace)
                lg::fail(Status::InvalidArgument, "lights[" + std::to_string(i) + "] was made in working space '" +
                                                      lights[i]->workingSpace + "', the scene is in '" +
                                                      scene->workingSpace + "' (the context's colour config changed)");
            if (!lights[i]->light->isBlack()) scene->lights.push_back(lights[i]->light);
        }
        auto handle = std::make_unique<lg_scene>();
        handle->scene = scene;
        *out = handle.release();
    });
}

lg_status lg_scene_retain(lg_scene* scene) { return lg::api::retain(__func__, scene); }
lg_status lg_scene_release(lg_scene* scene) { return lg::api::release(__func__, scene); }

lg_status lg_camera_create(lg_context* context, const lg_params* params, lg_camera** out) {
    return guard(__func__, [&] {
        require(context, "context");
        require(out, "out");
        const lg::ParamReader reader(dictOf(params), LG_SCOPE_CAMERA);
        auto handle = std::make_unique<lg_camera>();
        handle->camera = std::make_shared<lg::Camera>(lg::Camera::fromParams(reader));
        *out = handle.release();
    });
}

lg_status lg_camera_retain(lg_camera* camera) { return lg::api::retain(__func__, camera); }
lg_status lg_camera_release(lg_camera* camera) { return lg::api::release(__func__, camera); }

}  // extern "C"
