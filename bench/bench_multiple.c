/* Per-stage timings of create-graph and bake-MSG on the demo cloud and the Mantaflow volumes of
 * ../shared/data, for several iteration counts and points per iteration, with the memory the
 * graph retains per iteration. Prints a markdown table; also writes one graph as PLY for
 * bench_paths (Dijkstra against Floyd-Warshall).
 * Usage: bench_multiple DATA_DIR OUT_DIR */
#include "bench_util.h"

static lg_scene* make_scene(lg_context* ctx, lg_volume* volume, double density_scale) {
    lg_params* p;
    lg_light* sun;
    lg_scene* scene;
    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_float3(p, "direction", 0.6, -0.55, -0.45));
    CHECK(lg_params_set_float(p, "intensity", 7));
    CHECK(lg_light_create(ctx, "distant", p, &sun));
    CHECK(lg_params_destroy(p));
    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_float(p, "density_scale", density_scale));
    CHECK(lg_scene_create(ctx, volume, &sun, 1, p, &scene));
    CHECK(lg_params_destroy(p));
    lg_light_release(sun);
    return scene;
}

static void run(lg_context* ctx, const char* name, lg_scene* scene, int iterations, int points, const char* ply) {
    lg_params* p;
    lg_graph* graph;
    lg_msg* msg;
    double t0, t1, t2, sp, se, sa, sl, sd, sr, sq;
    uint64_t bytes;
    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_int(p, "iterations", iterations));
    CHECK(lg_params_set_int(p, "points", points));
    t0 = now();
    CHECK(lg_graph_create(ctx, scene, p, &graph));
    t1 = now();
    CHECK(lg_msg_bake(ctx, graph, NULL, NULL, &msg));
    t2 = now();
    CHECK(lg_params_destroy(p));
    CHECK(lg_graph_stage_seconds(graph, "points", &sp));
    CHECK(lg_graph_stage_seconds(graph, "edges", &se));
    CHECK(lg_graph_stage_seconds(graph, "paths", &sa));
    CHECK(lg_msg_stage_seconds(msg, "lighting", &sl));
    CHECK(lg_msg_stage_seconds(msg, "diffusion", &sd));
    CHECK(lg_msg_stage_seconds(msg, "rasterization", &sr));
    CHECK(lg_msg_quality(msg, "seconds", &sq));
    CHECK(lg_graph_retained_bytes(graph, &bytes));
    printf("| %s | %d | %d | %.2f | %.2f / %.2f / %.2f | %.2f | %.2f / %.2f / %.2f | %.2f | %.2f | %.2f |\n", name,
           iterations, points, t1 - t0, sp, se, sa, t2 - t1, sl, sd, sr, sq, t2 - t0, (double)bytes / iterations / 1e6);
    fflush(stdout);
    if (ply) CHECK(lg_graph_write_ply(graph, NULL, 0, ply));
    lg_msg_release(msg);
    lg_graph_release(graph);
}

int main(int argc, char** argv) {
    const char* data = argc > 1 ? argv[1] : "../shared/data";
    const char* out = argc > 2 ? argv[2] : ".";
    char path[1024], ply[1024];
    lg_context* ctx;
    lg_volume *cloud, *plume, *fire;
    lg_scene *cloud_scene, *plume_scene, *fire_scene;
    lg_params* p;
    CHECK(lg_context_create(&ctx));
    CHECK(lg_volume_create_procedural(ctx, "cloud", NULL, &cloud));
    snprintf(path, sizeof path, "%s/plume_f050.vdb", data);
    CHECK(lg_volume_open(ctx, path, NULL, &plume));
    snprintf(path, sizeof path, "%s/fire_f040.vdb", data);
    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_string(p, "emission_grid", "flame"));
    CHECK(lg_volume_open(ctx, path, p, &fire));
    CHECK(lg_params_destroy(p));
    cloud_scene = make_scene(ctx, cloud, 8);
    plume_scene = make_scene(ctx, plume, 20);
    fire_scene = make_scene(ctx, fire, 20);
    snprintf(ply, sizeof ply, "%s/cloud_graph.ply", out);

    printf("| volume | iterations | points | create-graph s | CPU s: points / edges / paths | bake s | "
           "CPU s: lighting / diffusion / raster | probes s | total s | retained MB per iteration |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|\n");
    run(ctx, "procedural cloud 128^3", cloud_scene, 25, 750, ply);
    run(ctx, "procedural cloud 128^3", cloud_scene, 100, 750, NULL);
    run(ctx, "procedural cloud 128^3", cloud_scene, 10, 3000, NULL);
    run(ctx, "procedural cloud 128^3", cloud_scene, 5, 6000, NULL);
    run(ctx, "Mantaflow plume", plume_scene, 25, 750, NULL);
    run(ctx, "Mantaflow plume", plume_scene, 100, 750, NULL);
    run(ctx, "Mantaflow fire", fire_scene, 25, 750, NULL);
    run(ctx, "Mantaflow fire", fire_scene, 100, 750, NULL);

    lg_scene_release(cloud_scene);
    lg_scene_release(plume_scene);
    lg_scene_release(fire_scene);
    lg_volume_release(cloud);
    lg_volume_release(plume);
    lg_volume_release(fire);
    lg_context_release(ctx);
    return 0;
}
