/* Times lg_render_tile on the demo cloud in the configuration bench/render_vs_vdb_render.sh
 * gives vdb_render: one directional light, absorption 0.1 and scattering 1.5 per voxel
 * (density_scale = 1 / voxel size turns our per-world-length units into vdb_render's
 * per-voxel ones), primary step 1 voxel, shadow step 3 voxels, 1 sample per pixel.
 * It also writes the cloud to a VDB file for vdb_render. Prints the best of N runs. */
#include "bench_util.h"

int main(int argc, char** argv) {
    const char* vdb_path = argc > 1 ? argv[1] : "cloud.vdb";
    const int width = argc > 2 ? atoi(argv[2]) : 480, height = argc > 3 ? atoi(argv[3]) : 270;
    const int runs = argc > 4 ? atoi(argv[4]) : 3;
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
    CHECK(lg_volume_create_procedural(ctx, "cloud", NULL, &cloud));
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
    for (r = 0; r < runs; ++r) {
        lg_aov_buffer b = {LG_AOV_BEAUTY, 0, beauty, 4, 4 * (int64_t)width};
        double t0 = now(), dt;
        CHECK(lg_render_tile(ctx, scene, camera, NULL, p, width, height, 0, 0, width, height, &b, 1));
        dt = now() - t0;
        if (dt < best) best = dt;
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
