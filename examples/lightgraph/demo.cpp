#include "demo.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "commands.h"

// The demo is a scene like any other (examples/scenes/cloud.json), built in code.
int runDemo(const DemoOptions& options) {
    nlohmann::json scene = {
        {"volume", {{"procedural", "cloud"}, {"resolution", options.resolution}}},
        {"shading", {{"density_scale", 8.0}}},
        {"lights",
         {{{"type", "distant"}, {"direction", {0.6, -0.55, -0.45}}, {"color", {1.0, 0.9, 0.78}}, {"intensity", 7.0}},
          {{"type", "environment"}, {"color", {0.35, 0.5, 0.8}}, {"intensity", 0.35}}}},
        {"camera", {{"position", {0.0, 0.35, 4.6}}, {"look_at", {0.0, 0.0, 0.0}}, {"fov", 40}}},
        {"render", {{"width", options.width}, {"height", options.height}, {"samples", options.samples}}},
        {"multiple_scattering", {{"enabled", options.iterations > 0}, {"graph", {{"iterations", std::max(1, options.iterations)}}}}},
    };
    if (!options.msgPath.empty()) {
        scene["multiple_scattering"]["cache"] = options.msgPath;
        scene["multiple_scattering"]["rebake"] = true;
    }
    RenderOptions render;
    render.exrPath = options.exrPath;
    render.previewPath = options.previewPath;
    CommonOptions common;
    common.quiet = options.quiet;
    common.threads = options.threads;
    return renderScene(scene, "demo", "", render, common);
}
