/* A minimal host of liblightgraph: a procedural cloud under a sun, rendered in one tile and
 * written to an EXR. Error handling is the same short check after every call. */
#include <stdio.h>
#include <stdlib.h>

#include "lightgraph.h"

#define CHECK(call)                                                              \
    do {                                                                         \
        lg_status status_ = (call);                                              \
        if (status_ != LG_OK) {                                                  \
            fprintf(stderr, "%s: %s\n", lg_status_string(status_), lg_last_error()); \
            return 1;                                                            \
        }                                                                        \
    } while (0)

int main(int argc, char** argv) {
    const char* output = argc > 1 ? argv[1] : "host_example.exr";
    const int width = 320, height = 180;
    lg_context* ctx;
    lg_volume* cloud;
    lg_params* p;
    lg_light* sun;
    lg_scene* scene;
    lg_camera* camera;
    float* pixels;

    CHECK(lg_context_create(&ctx));
    CHECK(lg_volume_create_procedural(ctx, "cloud", NULL, &cloud));

    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_float3(p, "direction", -0.5, -1.0, -0.3));
    CHECK(lg_params_set_float(p, "intensity", 3.0));
    CHECK(lg_light_create(ctx, "distant", p, &sun));
    CHECK(lg_params_destroy(p));

    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_float(p, "density_scale", 8.0));
    CHECK(lg_scene_create(ctx, cloud, &sun, 1, p, &scene));
    CHECK(lg_params_destroy(p));

    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_float3(p, "position", 0.0, 0.3, 4.5));
    CHECK(lg_params_set_float3(p, "look_at", 0.0, 0.0, 0.0));
    CHECK(lg_camera_create(ctx, p, &camera));
    CHECK(lg_params_destroy(p));

    pixels = malloc(sizeof(float) * 4 * width * height);
    if (!pixels) return 1;
    {
        lg_aov_buffer beauty = {LG_AOV_BEAUTY, 0, pixels, 4, 4 * (int64_t)width};
        CHECK(lg_render_tile(ctx, scene, camera, NULL, NULL, width, height, 0, 0, width, height, &beauty, 1));
        CHECK(lg_image_write(ctx, output, width, height, &beauty, 1, NULL));
    }
    printf("wrote %s\n", output);

    free(pixels);
    lg_camera_release(camera);
    lg_scene_release(scene);
    lg_light_release(sun);
    lg_volume_release(cloud);
    lg_context_release(ctx);
    return 0;
}
