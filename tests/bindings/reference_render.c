/* The C side of the binding tests: renders one fixed scene through the public C API and writes
 * the raw float32 results, which the Python and Rust tests must reproduce bit for bit through
 * their bindings. The scene (keep bindings/python/tests/conftest.py and
 * bindings/rust/lightgraph/tests/common/mod.rs in step with it):
 *   procedural cloud, resolution 32; distant light direction (0.3, -1, 0.2), colour (1, 0.9, 0.8),
 *   intensity 3; default shading; camera at (0, 0.3, 4) looking at the origin, fov 35;
 *   graph iterations 3, seed 7; default bake; render 40 x 24, samples 2, seed 5, AOVs beauty,
 *   single and multiple; then the MSG radiance (batched lookup) at the 5^3 lattice points
 *   (float)(-0.8 + 0.4 (i, j, k)), i fastest.
 * Output file: beauty (RGBA), single (RGB), multiple (RGB) row-major, then the 125 RGB samples.
 * Usage: reference_render OUTPUT */
#include <stdio.h>
#include <stdlib.h>

#include "lightgraph.h"

#define W 40
#define H 24

static void check(lg_status status, const char* what) {
    if (status != LG_OK) {
        fprintf(stderr, "reference_render: %s: %s (%s)\n", what, lg_status_string(status), lg_last_error());
        exit(1);
    }
}

static lg_params* params(void) {
    lg_params* p = NULL;
    check(lg_params_create(&p), "lg_params_create");
    return p;
}

int main(int argc, char** argv) {
    static float beauty[W * H * 4], single[W * H * 3], multiple[W * H * 3], samples[125 * 3], points[125 * 3];
    lg_context* ctx = NULL;
    lg_volume* volume = NULL;
    lg_light* light = NULL;
    lg_scene* scene = NULL;
    lg_camera* camera = NULL;
    lg_graph* graph = NULL;
    lg_msg* msg = NULL;
    lg_params* p;
    lg_aov_buffer buffers[3] = {
        {LG_AOV_BEAUTY, 0, beauty, 4, 4 * W},
        {LG_AOV_SINGLE, 0, single, 3, 3 * W},
        {LG_AOV_MULTIPLE, 0, multiple, 3, 3 * W},
    };
    int i, j, k;
    FILE* out;
    if (argc != 2) {
        fprintf(stderr, "usage: reference_render OUTPUT\n");
        return 2;
    }
    check(lg_context_create(&ctx), "lg_context_create");

    p = params();
    check(lg_params_set_int(p, "resolution", 32), "resolution");
    check(lg_volume_create_procedural(ctx, "cloud", p, &volume), "lg_volume_create_procedural");
    lg_params_destroy(p);

    p = params();
    check(lg_params_set_float3(p, "direction", 0.3, -1, 0.2), "direction");
    check(lg_params_set_float3(p, "color", 1, 0.9, 0.8), "color");
    check(lg_params_set_float(p, "intensity", 3), "intensity");
    check(lg_light_create(ctx, "distant", p, &light), "lg_light_create");
    lg_params_destroy(p);

    check(lg_scene_create(ctx, volume, &light, 1, NULL, &scene), "lg_scene_create");

    p = params();
    check(lg_params_set_float3(p, "position", 0, 0.3, 4), "position");
    check(lg_params_set_float3(p, "look_at", 0, 0, 0), "look_at");
    check(lg_params_set_float(p, "fov", 35), "fov");
    check(lg_camera_create(ctx, p, &camera), "lg_camera_create");
    lg_params_destroy(p);

    p = params();
    check(lg_params_set_int(p, "iterations", 3), "iterations");
    check(lg_params_set_int(p, "seed", 7), "seed");
    check(lg_graph_create(ctx, scene, p, &graph), "lg_graph_create");
    lg_params_destroy(p);
    check(lg_msg_bake(ctx, graph, NULL, NULL, &msg), "lg_msg_bake");

    p = params();
    check(lg_params_set_int(p, "samples", 2), "samples");
    check(lg_params_set_int(p, "seed", 5), "seed");
    check(lg_render_tile(ctx, scene, camera, msg, p, W, H, 0, 0, W, H, buffers, 3), "lg_render_tile");
    lg_params_destroy(p);

    for (k = 0; k < 5; ++k)
        for (j = 0; j < 5; ++j)
            for (i = 0; i < 5; ++i) {
                float* point = points + 3 * (i + 5 * (j + 5 * k));
                point[0] = (float)(-0.8 + 0.4 * i);
                point[1] = (float)(-0.8 + 0.4 * j);
                point[2] = (float)(-0.8 + 0.4 * k);
            }
    check(lg_msg_sample_batch(msg, LG_MSG_RADIANCE, 125, points, 3, samples, 3), "lg_msg_sample_batch");

    out = fopen(argv[1], "wb");
    if (!out || fwrite(beauty, sizeof beauty, 1, out) != 1 || fwrite(single, sizeof single, 1, out) != 1 ||
        fwrite(multiple, sizeof multiple, 1, out) != 1 || fwrite(samples, sizeof samples, 1, out) != 1 ||
        fclose(out) != 0) {
        fprintf(stderr, "reference_render: cannot write %s\n", argv[1]);
        return 1;
    }
    lg_msg_release(msg);
    lg_graph_release(graph);
    lg_camera_release(camera);
    lg_scene_release(scene);
    lg_light_release(light);
    lg_volume_release(volume);
    lg_context_release(ctx);
    return 0;
}
