// Entry points for rendering tiles and writing images.
#include <algorithm>
#include <cctype>

#include "api/handles.h"
#include "image/image_io.h"
#include "render/settings.h"
#include "scene/light_cache.h"
#include "scene/scene.h"
#include "render/tile.h"

using lg::Status;
using lg::api::dictOf;
using lg::api::guard;
using lg::api::require;

namespace {

constexpr int32_t kMaxImageSide = 65536;

void checkImageSize(int32_t width, int32_t height) {
    if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide)
        lg::fail(Status::InvalidArgument, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                                              " is invalid; each side must be 1 to " + std::to_string(kMaxImageSide));
}

// Validates caller buffers for a region of width x height pixels and maps them by AOV.
lg::AovTargets collectTargets(const lg_aov_buffer* buffers, size_t count, int32_t width, int32_t height) {
    if (count == 0) lg::fail(Status::InvalidArgument, "no AOV buffers given");
    require(buffers, "buffers");
    lg::AovTargets targets;
    for (size_t i = 0; i < count; ++i) {
        const lg_aov_buffer& b = buffers[i];
        const std::string which = "buffers[" + std::to_string(i) + "]";
        if (b.aov < 0 || b.aov >= LG_AOV_COUNT)
            lg::fail(Status::InvalidArgument, which + " has unknown AOV " + std::to_string(b.aov));
        if (b.reserved != 0) lg::fail(Status::InvalidArgument, which + ".reserved must be 0");
        if (!b.data) lg::fail(Status::InvalidArgument, which + ".data is NULL");
        const int channels = lg::aovChannels(lg::Aov(b.aov));
        if (b.pixel_stride < channels)
            lg::fail(Status::InvalidArgument, which + ".pixel_stride " + std::to_string(b.pixel_stride) +
                                                  " is below the AOV's " + std::to_string(channels) + " channels");
        if (height > 1 && b.row_stride < b.pixel_stride * (width - 1) + channels)
            lg::fail(Status::InvalidArgument, which + ".row_stride " + std::to_string(b.row_stride) +
                                                  " is too small for " + std::to_string(width) + " pixels");
        lg::AovTarget& t = targets[lg::Aov(b.aov)];
        if (t.data) lg::fail(Status::InvalidArgument, which + " repeats AOV " + lg_aov_name(b.aov));
        t = {b.data, b.pixel_stride, b.row_stride};
    }
    return targets;
}

std::string lowerExtension(const std::string& path) {
    const size_t dot = path.find_last_of('.');
    const size_t slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string ext = path.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

}  // namespace

extern "C" {

int32_t lg_aov_channels(lg_aov aov) {
    return aov >= 0 && aov < LG_AOV_COUNT ? lg::aovChannels(lg::Aov(aov)) : 0;
}

const char* lg_aov_name(lg_aov aov) {
    switch (aov) {
        case LG_AOV_BEAUTY: return "beauty";
        case LG_AOV_SINGLE: return "single";
        case LG_AOV_MULTIPLE: return "multiple";
        case LG_AOV_EMISSION: return "emission";
        default: return "";
    }
}

lg_status lg_render_tile(lg_context* context, const lg_scene* scene, const lg_camera* camera, const lg_msg* msg,
                         const lg_params* params, int32_t width, int32_t height, int32_t x0, int32_t y0,
                         int32_t tile_width, int32_t tile_height, const lg_aov_buffer* buffers,
                         size_t buffer_count) {
    return guard(__func__, [&] {
        require(context, "context");
        require(scene, "scene");
        require(camera, "camera");
        checkImageSize(width, height);
        if (tile_width <= 0 || tile_height <= 0 || x0 < 0 || y0 < 0 || x0 > width - tile_width ||
            y0 > height - tile_height)
            lg::fail(Status::InvalidArgument, "tile [" + std::to_string(x0) + ", " + std::to_string(y0) + "] + " +
                                                  std::to_string(tile_width) + "x" + std::to_string(tile_height) +
                                                  " is empty or outside the " + std::to_string(width) + "x" +
                                                  std::to_string(height) + " image");
        const lg::AovTargets targets = collectTargets(buffers, buffer_count, tile_width, tile_height);
        const lg::RenderSettings settings = lg::RenderSettings::fromParams(lg::ParamReader(dictOf(params), LG_SCOPE_RENDER));
        const lg::TileRegion region{width, height, x0, y0, tile_width, tile_height};
        lg::renderTile(context->context, *scene->scene, *camera->camera, msg ? msg->msg.get() : nullptr, settings,
                       region, targets);
    });
}

lg_status lg_scene_write_light_caches(lg_context* context, const lg_scene* scene, const lg_params* params,
                                     const char* path) {
    return guard(__func__, [&] {
        require(context, "context");
        require(scene, "scene");
        require(path, "path");
        const lg::RenderSettings settings = lg::RenderSettings::fromParams(lg::ParamReader(dictOf(params), LG_SCOPE_RENDER));
        if (!settings.lightCache.enabled)
            lg::fail(Status::InvalidArgument, "the parameters ask for no light caches (shadow_cache = off)");
        const lg::Scene& s = *scene->scene;
        s.lightCaches->get(context->context, s, settings.lightCache)->write(path, s, settings.lightCache);
    });
}

lg_status lg_scene_read_light_caches(lg_context* context, const lg_scene* scene, const char* path) {
    return guard(__func__, [&] {
        require(context, "context");
        require(scene, "scene");
        require(path, "path");
        const lg::Scene& s = *scene->scene;
        lg::LightCacheSettings settings;
        auto caches = lg::LightCaches::read(context->context, s, path, settings);
        s.lightCaches->adopt(settings, std::move(caches));
    });
}

lg_status lg_image_check_path(const char* path) {
    return guard(__func__, [&] {
        require(path, "path");
        lg::checkImagePath(path);
    });
}

lg_status lg_image_write(lg_context* context, const char* path, int32_t width, int32_t height,
                         const lg_aov_buffer* buffers, size_t buffer_count, const lg_params* params) {
    return guard(__func__, [&] {
        require(context, "context");
        require(path, "path");
        checkImageSize(width, height);
        const lg::AovTargets targets = collectTargets(buffers, buffer_count, width, height);
        const lg::ParamReader reader(dictOf(params), LG_SCOPE_IMAGE);
        const std::string naming = reader.getString("aov_naming");
        if (naming != "default" && naming != "legacy")
            lg::fail(Status::InvalidArgument, "parameter 'aov_naming' is '" + naming + "'; expected default or legacy");
        const bool legacy = naming == "legacy";
        lg::checkImagePath(path);
        const std::string ext = lowerExtension(path);

        std::vector<lg::ImageLayer> layers;
        for (int a = 0; a < LG_AOV_COUNT; ++a) {
            const lg::AovTarget& t = targets[lg::Aov(a)];
            if (!t.data) continue;
            lg::ImageLayer layer;
            layer.data = t.data;
            layer.pixelStride = t.pixelStride;
            layer.rowStride = t.rowStride;
            if (a == LG_AOV_BEAUTY) {
                layer.channels = {"R", "G", "B", "A"};
            } else {
                layer.channels = {"R", "G", "B"};
                const char* legacyNames[] = {"", "direct", "scatter", "emission"};
                layer.name = legacy ? legacyNames[a] : lg_aov_name(a);
            }
            layers.push_back(layer);
        }
        const auto color = context->color();
        if (ext == "exr") {
            lg::ExrOptions options;
            options.half = reader.getInt("half") != 0;
            options.compression = reader.getString("compression");
            options.color = color.get();
            const std::string output = reader.getString("output_color_space");
            if (!output.empty()) options.outputSpace = color->resolve(output, "parameter 'output_color_space'");
            lg::writeExr(path, width, height, layers, options);
            return;
        }
        if (!targets.wants(lg::Aov::Beauty))
            lg::fail(Status::InvalidArgument, std::string("a preview ('") + path + "') needs the beauty AOV");
        lg::DisplayOptions options;
        options.display = reader.getString("display");
        options.view = reader.getString("view");
        options.look = reader.getString("look");
        options.exposure = float(reader.getFloat("exposure"));
        lg::writePreview(path, width, height, layers.front(), *color, options);
    });
}

}  // extern "C"
