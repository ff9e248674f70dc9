/* Times the demo cloud in the configuration bench/render_vs_vdb_render.sh gives vdb_render: one
 * directional light, absorption 0.1 and scattering 1.5 per voxel (density_scale = 1 / voxel
 * size turns our per-world-length units into vdb_render's per-voxel ones), primary step 1
 * voxel, shadow step 3 voxels, 1 sample per pixel. MODE:
 *   exact  - lg_render_tile of single scattering as vdb_render computes it: shadow rays marched
 *            at every step (shadow_cache = off), fixed steps (primary_step_max = 1);
 *   cached - the same render with the defaults: light caches (built before timing), adaptive steps;
 *   frame  - a whole frame with the defaults: create-graph + bake-MSG + render (caches included).
 * RESOLUTION is the procedural cloud's (128 by default). It also writes the cloud to a VDB file
 * for vdb_render. Prints the best of N runs in seconds.
 * Usage: bench_render VDB WIDTH HEIGHT RUNS [exact|cached|frame] [RESOLUTION] */
#include <string.h>

#include "bench_util.h"

static void log_to_stderr(void* user, int32_t level, const char* message) {
    (void)user;
    (void)level;
    fprintf(stderr, "%s\n", message);
}

int main(int argc, char** argv) {
    const char* vdb_path = argc > 1 ? argv[1] : "cloud.vdb";
    const int width = argc > 2 ? atoi(argv[2]) : 480, height = argc > 3 ? atoi(argv[3]) : 270;
    const int runs = argc > 4 ? atoi(argv[4]) : 3;
    const char* mode = argc > 5 ? argv[5] : "exact";
    const int resolution = argc > 6 ? atoi(argv[6]) : 128;
    const int exact = strcmp(mode, "exact") == 0, frame = strcmp(mode, "frame") == 0;
    lg_context* ctx;
    lg_volume* cloud;
    lg_light* sun;
    lg_scene* scene;
    lg_camera* camera;
    lg_params* p;
    double h, best = 1e30;
    float* beauty = malloc(sizeof(float) * 4 * (size_t)width * (size_t)height);
    int r;
    if (!beauty) return 1;

    CHECK(lg_context_create(&ctx));
    if (getenv("LG_BENCH_LOG")) CHECK(lg_context_set_log_callback(ctx, log_to_stderr, NULL, LG_LOG_INFO));
    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_int(p, "resolution", resolution));
    CHECK(lg_volume_create_procedural(ctx, "cloud", p, &cloud));
    CHECK(lg_params_destroy(p));
    CHECK(lg_volume_write(cloud, vdb_path));
    CHECK(lg_volume_voxel_size(cloud, &h));

    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_float3(p, "direction", -0.3, -0.3, 0.0)); /* vdb_render's default -light 0.3,0.3,0 */
    CHECK(lg_params_set_float3(p, "color", 0.7, 0.7, 0.7));
    CHECK(lg_light_create(ctx, "distant", p, &sun));
    CHECK(lg_params_destroy(p));

    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_float(p, "density_scale", 1.0 / h));
    CHECK(lg_scene_create(ctx, cloud, &sun, 1, p, &scene));
    CHECK(lg_params_destroy(p));

    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_float3(p, "position", 0, 0.35, 4.6));
    CHECK(lg_params_set_float3(p, "look_at", 0, 0, 0));
    CHECK(lg_params_set_float(p, "fov", 40));
    CHECK(lg_camera_create(ctx, p, &camera));
    CHECK(lg_params_destroy(p));

    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_float(p, "primary_step", 1));
    CHECK(lg_params_set_float(p, "shadow_step", 3));
    if (exact) {
        CHECK(lg_params_set_string(p, "shadow_cache", "off"));
        CHECK(lg_params_set_float(p, "primary_step_max", 1));
    }
    for (r = 0; r < runs; ++r) {
        lg_aov_buffer b = {LG_AOV_BEAUTY, 0, beauty, 4, 4 * (int64_t)width};
        lg_scene* fresh = NULL; /* a frame builds its scene's light caches; a render finds them */
        lg_graph* graph = NULL;
        lg_msg* msg = NULL;
        double t0, t1 = 0, t2 = 0, dt;
        if (!frame && r == 0) CHECK(lg_render_tile(ctx, scene, camera, NULL, p, 1, 1, 0, 0, 1, 1, &b, 1));
        t0 = now();
        if (frame) {
            lg_params* q;
            CHECK(lg_params_create(&q));
            CHECK(lg_params_set_float(q, "density_scale", 1.0 / h));
            CHECK(lg_scene_create(ctx, cloud, &sun, 1, q, &fresh));
            CHECK(lg_params_destroy(q));
            CHECK(lg_graph_create(ctx, fresh, NULL, &graph));
            t1 = now();
            CHECK(lg_msg_bake(ctx, graph, NULL, NULL, &msg));
            t2 = now();
        }
        CHECK(lg_render_tile(ctx, frame ? fresh : scene, camera, msg, p, width, height, 0, 0, width, height, &b, 1));
        dt = now() - t0;
        if (frame) /* where a frame's time goes, on stderr so the scripts read only the total */
            fprintf(stderr, "frame %.3f s: scene + create-graph %.3f, bake %.3f, render %.3f\n", dt, t1 - t0,
                    t2 - t1, t0 + dt - t2);
        if (dt < best) best = dt;
        lg_msg_release(msg);
        lg_graph_release(graph);
        lg_scene_release(fresh);
    }
    CHECK(lg_params_destroy(p));
    printf("%.6f\n", best);

    free(beauty);
    lg_camera_release(camera);
    lg_scene_release(scene);
    lg_light_release(sun);
    lg_volume_release(cloud);
    lg_context_release(ctx);
    return 0;
}
