#include "demo.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <vector>

#include "lightgraph.h"

namespace {

// Thrown by check() with the library's message; caught once in runDemo.
struct Failure {
    std::string message;
};

void check(lg_status status) {
    if (status != LG_OK) throw Failure{std::string(lg_status_string(status)) + ": " + lg_last_error()};
}

// Owning wrappers so every exit path releases its handles.
struct Params {
    lg_params* p = nullptr;
    Params() { check(lg_params_create(&p)); }
    ~Params() { lg_params_destroy(p); }
    Params& f(const char* name, double v) { check(lg_params_set_float(p, name, v)); return *this; }
    Params& i(const char* name, int64_t v) { check(lg_params_set_int(p, name, v)); return *this; }
    Params& f3(const char* name, double x, double y, double z) { check(lg_params_set_float3(p, name, x, y, z)); return *this; }
};

template <typename T, lg_status (*Release)(T*)>
struct Handle {
    T* h = nullptr;
    ~Handle() { Release(h); }
};

int32_t printProgress(void* user, const char* stage, double fraction) {
    if (!*static_cast<bool*>(user)) std::fprintf(stderr, "\r%s %3.0f%%%s", stage, fraction * 100, fraction >= 1 ? "\n" : "");
    return 0;
}

}  // namespace

int runDemo(const DemoOptions& options) {
    try {
        Handle<lg_context, lg_context_release> ctx;
        check(lg_context_create(&ctx.h));
        check(lg_context_set_threads(ctx.h, options.threads));
        bool quiet = options.quiet;
        if (isatty(STDERR_FILENO)) check(lg_context_set_progress_callback(ctx.h, printProgress, &quiet));

        Handle<lg_volume, lg_volume_release> cloud;
        check(lg_volume_create_procedural(ctx.h, "cloud", Params().i("resolution", options.resolution).p, &cloud.h));

        Handle<lg_light, lg_light_release> sun, sky;
        check(lg_light_create(ctx.h, "distant",
                              Params().f3("direction", 0.6, -0.55, -0.45).f3("color", 1.0, 0.9, 0.78).f("intensity", 7.0).p,
                              &sun.h));
        check(lg_light_create(ctx.h, "environment",
                              Params().f3("color", 0.35, 0.5, 0.8).f("intensity", 0.35).p, &sky.h));
        lg_light* lights[] = {sun.h, sky.h};

        Handle<lg_scene, lg_scene_release> scene;
        check(lg_scene_create(ctx.h, cloud.h, lights, 2, Params().f("density_scale", 8.0).p, &scene.h));
        Handle<lg_camera, lg_camera_release> camera;
        check(lg_camera_create(ctx.h, Params().f3("position", 0.0, 0.35, 4.6).f3("look_at", 0.0, 0.0, 0.0).f("fov", 40).p,
                               &camera.h));

        // Multiple scattering: graphs through the cloud, light diffused along them, baked into a
        // coarse grid the renderer reads as an in-scattering source.
        Handle<lg_graph, lg_graph_release> graph;
        Handle<lg_msg, lg_msg_release> msg;
        const auto bakeStart = std::chrono::steady_clock::now();
        if (options.iterations > 0) {
            check(lg_graph_create(ctx.h, scene.h, Params().i("iterations", options.iterations).p, &graph.h));
            check(lg_msg_bake(ctx.h, graph.h, nullptr, nullptr, &msg.h));
            if (!options.msgPath.empty()) check(lg_msg_write(msg.h, options.msgPath.c_str()));
        }
        const double bakeSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - bakeStart).count();

        const int w = options.width, h = options.height;
        std::vector<float> beauty(size_t(w) * h * 4), single(size_t(w) * h * 3), multiple(single.size()),
            emission(single.size());
        const lg_aov_buffer buffers[] = {
            {LG_AOV_BEAUTY, 0, beauty.data(), 4, 4 * int64_t(w)},
            {LG_AOV_SINGLE, 0, single.data(), 3, 3 * int64_t(w)},
            {LG_AOV_MULTIPLE, 0, multiple.data(), 3, 3 * int64_t(w)},
            {LG_AOV_EMISSION, 0, emission.data(), 3, 3 * int64_t(w)},
        };
        const auto start = std::chrono::steady_clock::now();
        check(lg_render_tile(ctx.h, scene.h, camera.h, msg.h, Params().i("samples", options.samples).p, w, h, 0, 0,
                             w, h, buffers, 4));
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        check(lg_image_write(ctx.h, options.exrPath.c_str(), w, h, buffers, 4, nullptr));
        if (!options.previewPath.empty())
            check(lg_image_write(ctx.h, options.previewPath.c_str(), w, h, buffers, 1, nullptr));
        if (!options.quiet)
            std::printf("multiple scattering: %d iterations in %.2f s; rendered %dx%d at %d spp in %.2f s -> %s%s%s\n",
                        options.iterations, bakeSeconds, w, h, options.samples, seconds, options.exrPath.c_str(),
                        options.previewPath.empty() ? "" : ", ", options.previewPath.c_str());
        return 0;
    } catch (const Failure& f) {
        std::fprintf(stderr, "lightgraph demo: %s\n", f.message.c_str());
        return 1;
    }
}
