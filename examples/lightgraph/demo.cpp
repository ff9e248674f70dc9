#include "demo.h"

#include <chrono>
#include <cstdio>
#include <memory>
#include <vector>

#include "cli_support.h"
#include "progress.h"

int runDemo(const DemoOptions& options) {
    try {
        Context ctx;
        check(lg_context_create(ctx.out()));
        check(lg_context_set_threads(ctx.get(), options.threads));
        ProgressPrinter progress(options.quiet);
        progress.attach(ctx.get());

        Volume cloud;
        check(lg_volume_create_procedural(ctx.get(), "cloud", Params().i("resolution", options.resolution).get(), cloud.out()));

        Light sun, sky;
        check(lg_light_create(ctx.get(), "distant",
                              Params().f3("direction", 0.6, -0.55, -0.45).f3("color", 1.0, 0.9, 0.78).f("intensity", 7.0).get(),
                              sun.out()));
        check(lg_light_create(ctx.get(), "environment",
                              Params().f3("color", 0.35, 0.5, 0.8).f("intensity", 0.35).get(), sky.out()));
        lg_light* lights[] = {sun.get(), sky.get()};

        Scene scene;
        check(lg_scene_create(ctx.get(), cloud.get(), lights, 2, Params().f("density_scale", 8.0).get(), scene.out()));
        Camera camera;
        check(lg_camera_create(ctx.get(), Params().f3("position", 0.0, 0.35, 4.6).f3("look_at", 0.0, 0.0, 0.0).f("fov", 40).get(),
                               camera.out()));

        // Multiple scattering: graphs through the cloud, light diffused along them, baked into a
        // coarse grid the renderer reads as an in-scattering source.
        Graph graph;
        Msg msg;
        const auto bakeStart = std::chrono::steady_clock::now();
        if (options.iterations > 0) {
            check(lg_graph_create(ctx.get(), scene.get(), Params().i("iterations", options.iterations).get(), graph.out()));
            check(lg_msg_bake(ctx.get(), graph.get(), nullptr, nullptr, msg.out()));
            if (!options.msgPath.empty()) check(lg_msg_write(msg.get(), options.msgPath.c_str()));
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
        check(lg_render_tile(ctx.get(), scene.get(), camera.get(), msg.get(), Params().i("samples", options.samples).get(), w, h, 0, 0,
                             w, h, buffers, 4));
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        check(lg_image_write(ctx.get(), options.exrPath.c_str(), w, h, buffers, 4, nullptr));
        if (!options.previewPath.empty())
            check(lg_image_write(ctx.get(), options.previewPath.c_str(), w, h, buffers, 1, nullptr));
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
