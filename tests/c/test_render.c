/* Rendering through the public API: determinism across tiles, order and threads; emission
 * against its closed form; AOV selection; cancellation; and every invalid call. */
#include "test_util.h"

static lg_context* ctx;
static lg_volume* cloud;
static lg_light* lights[2];
static lg_scene* scene;
static lg_camera* camera;

static int setup(void** state) {
    lg_params* p;
    (void)state;
    if (lg_context_create(&ctx) != LG_OK) return -1;
    p = test_params();
    LG_CHECK(lg_params_set_int(p, "resolution", 32));
    LG_CHECK(lg_volume_create_procedural(ctx, "cloud", p, &cloud));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float3(p, "direction", -0.3, -1, -0.2));
    LG_CHECK(lg_params_set_float(p, "intensity", 2));
    LG_CHECK(lg_light_create(ctx, "distant", p, &lights[0]));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float3(p, "color", 0.3, 0.4, 0.6));
    LG_CHECK(lg_params_set_int(p, "samples", 2));
    LG_CHECK(lg_light_create(ctx, "environment", p, &lights[1]));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float(p, "density_scale", 6));
    LG_CHECK(lg_scene_create(ctx, cloud, lights, 2, p, &scene));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float3(p, "position", 0.2, 0.3, 4));
    LG_CHECK(lg_params_set_float3(p, "look_at", 0, 0, 0));
    LG_CHECK(lg_params_set_float(p, "fov", 35));
    LG_CHECK(lg_camera_create(ctx, p, &camera));
    lg_params_destroy(p);
    return 0;
}

static int teardown(void** state) {
    (void)state;
    lg_camera_release(camera);
    lg_scene_release(scene);
    lg_light_release(lights[0]);
    lg_light_release(lights[1]);
    lg_volume_release(cloud);
    lg_context_release(ctx);
    return 0;
}

static int same_image(const test_image* a, const test_image* b) {
    size_t n = (size_t)a->width * a->height;
    return memcmp(a->beauty, b->beauty, n * 4 * sizeof(float)) == 0 &&
           memcmp(a->single, b->single, n * 3 * sizeof(float)) == 0 &&
           memcmp(a->emission, b->emission, n * 3 * sizeof(float)) == 0;
}

static void images_are_bit_identical_for_any_tiling(void** state) {
    const int W = 53, H = 37, T = 16; /* partial tiles at the right and bottom edges */
    lg_params* params = test_params();
    test_image whole = test_image_alloc(W, H), tiled = test_image_alloc(W, H), serial = test_image_alloc(W, H);
    int order[16], n = 0, i, visible = 0;
    (void)state;
    LG_CHECK(lg_params_set_int(params, "samples", 2));
    test_render(ctx, scene, camera, params, &whole);
    for (i = 0; i < W * H; ++i) visible += whole.beauty[i * 4 + 3] > 0.01f;
    assert_true(visible > W * H / 10); /* the cloud is in view, so the comparison means something */

    /* Tiles in a shuffled order (a fixed permutation). */
    for (i = 0; i < 16; ++i) order[i] = (i * 7 + 3) % 16;
    for (i = 0; i < 16; ++i) {
        int tx = order[i] % 4, ty = order[i] / 4;
        int x0 = tx * T, y0 = ty * T;
        if (x0 >= W || y0 >= H) continue;
        LG_CHECK(test_render_tile(ctx, scene, camera, params, &tiled, x0, y0, x0 + T > W ? W - x0 : T,
                                  y0 + T > H ? H - y0 : T));
        ++n;
    }
    assert_int_equal(n, 12);
    assert_true(same_image(&whole, &tiled));

    /* One worker thread, one row at a time. */
    {
        lg_context* single_thread = NULL;
        int y;
        LG_CHECK(lg_context_create(&single_thread));
        LG_CHECK(lg_context_set_threads(single_thread, 1));
        for (y = H - 1; y >= 0; --y) LG_CHECK(test_render_tile(single_thread, scene, camera, params, &serial, 0, y, W, 1));
        lg_context_release(single_thread);
    }
    assert_true(same_image(&whole, &serial));

    /* Another seed gives another image. */
    LG_CHECK(lg_params_set_int(params, "seed", 99));
    test_render(ctx, scene, camera, params, &serial);
    assert_false(same_image(&whole, &serial));
    test_image_free(&whole);
    test_image_free(&tiled);
    test_image_free(&serial);
    lg_params_destroy(params);
}

/* A slab whose emission grid equals its density grid (value 1 in the same voxels), a linear
 * ramp from black: the emission per length is c * rho(x), so the emitted radiance is exactly
 * c / sigma_t * (1 - e^{-sigma_t * integral rho}) whatever the filtering at the faces. */
static void emission_matches_closed_form(void** state) {
    const int n = 32, nz = 16;
    const double h = 1.0 / 16;
    double origin[3] = {-(n - 1) * h / 2, -(n - 1) * h / 2, 0.5 * h};
    float* ones = (float*)malloc(sizeof(float) * n * n * nz);
    lg_volume* slab = NULL;
    lg_scene* hot = NULL;
    lg_camera* top = NULL;
    lg_params* p = test_params();
    test_image img = test_image_alloc(16, 16), only = test_image_alloc(16, 16);
    const double expected = 2.0 / 1.0 * (1 - exp(-1.0));
    int i;
    (void)state;
    assert_non_null(ones);
    for (i = 0; i < n * n * nz; ++i) ones[i] = 1;
    LG_CHECK(lg_volume_create_dense(ctx, ones, ones, n, n, nz, h, origin, &slab));
    free(ones);
    LG_CHECK(lg_params_set_float3(p, "absorption", 1, 1, 1));
    LG_CHECK(lg_params_set_float3(p, "scattering", 0, 0, 0));
    LG_CHECK(lg_params_set_float(p, "emission_scale", 2));
    LG_CHECK(lg_params_set_string(p, "emission_ramp", "0:0,0,0 1:1,0.5,0.25"));
    LG_CHECK(lg_scene_create(ctx, slab, NULL, 0, p, &hot));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float3(p, "position", 0, 0, 5));
    LG_CHECK(lg_params_set_float(p, "fov", 2));
    LG_CHECK(lg_camera_create(ctx, p, &top));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float(p, "primary_step", 0.25));
    LG_CHECK(lg_params_set_int(p, "samples", 4));
    test_render(ctx, hot, top, p, &img);
    assert_close(test_centre_mean(img.emission, 3, 0, 16, 16, 8), expected, 1e-3, "red emission");
    assert_close(test_centre_mean(img.emission, 3, 1, 16, 16, 8), 0.5 * expected, 1e-3, "green emission");
    assert_close(test_centre_mean(img.emission, 3, 2, 16, 16, 8), 0.25 * expected, 1e-3, "blue emission");
    /* Beauty is the sum of the AOVs. */
    assert_close(test_centre_mean(img.beauty, 4, 0, 16, 16, 8), expected, 1e-3, "beauty");

    /* Only the emission AOV requested: the same emission, and nothing else written. */
    {
        lg_aov_buffer b = {LG_AOV_EMISSION, 0, only.emission, 3, 3 * 16};
        LG_CHECK(lg_render_tile(ctx, hot, top, NULL, p, 16, 16, 0, 0, 16, 16, &b, 1));
        assert_memory_equal(only.emission, img.emission, sizeof(float) * 16 * 16 * 3);
        for (i = 0; i < 16 * 16 * 4; ++i) assert_true(only.beauty[i] == 0.0f);
    }
    /* The original LightGraph's quadrature (legacy mode) integrates the same slab: its samples
     * stand for the step after them, so the faces are off by a fraction of a step at most. */
    {
        lg_params* legacy = test_params();
        LG_CHECK(lg_params_set_float(legacy, "primary_step", 0.25));
        LG_CHECK(lg_params_set_int(legacy, "samples", 4));
        LG_CHECK(lg_params_set_string(legacy, "quadrature", "legacy"));
        test_render(ctx, hot, top, legacy, &only);
        assert_close(test_centre_mean(only.emission, 3, 0, 16, 16, 8), expected, 0.02, "legacy red emission");
        assert_close(test_centre_mean(only.emission, 3, 2, 16, 16, 8), 0.25 * expected, 0.02, "legacy blue emission");
        LG_CHECK(lg_params_set_int(legacy, "ms_bounces", 2));
        LG_EXPECT_ERROR(test_render_tile(ctx, hot, top, legacy, &only, 0, 0, 16, 16), LG_ERROR_INVALID_ARGUMENT,
                        "need quadrature 'unbiased'");
        lg_params_destroy(legacy);
    }
    /* The original's model: a radiance weighted by opacity, so a constant colour c gives
     * exactly c (1 - e^{-tau}). */
    {
        lg_params* q = test_params();
        lg_scene* glow = NULL;
        LG_CHECK(lg_params_set_float3(q, "absorption", 1, 1, 1));
        LG_CHECK(lg_params_set_float3(q, "scattering", 0, 0, 0));
        LG_CHECK(lg_params_set_float(q, "emission_scale", 2));
        LG_CHECK(lg_params_set_string(q, "emission_ramp", "0:1,0.5,0.25"));
        LG_CHECK(lg_params_set_string(q, "emission_model", "opacity"));
        LG_CHECK(lg_scene_create(ctx, slab, NULL, 0, q, &glow));
        test_render(ctx, glow, top, p, &img);
        assert_close(test_centre_mean(img.emission, 3, 0, 16, 16, 8), 2 * (1 - exp(-1.0)), 1e-3, "opacity-weighted red");
        assert_close(test_centre_mean(img.emission, 3, 2, 16, 16, 8), 0.5 * (1 - exp(-1.0)), 1e-3, "opacity-weighted blue");
        LG_CHECK(lg_params_set_string(q, "emission_model", "glowing"));
        lg_scene_release(glow);
        LG_EXPECT_ERROR(lg_scene_create(ctx, slab, NULL, 0, q, &glow), LG_ERROR_INVALID_ARGUMENT, "emission_model");
        lg_params_destroy(q);
    }
    test_image_free(&img);
    test_image_free(&only);
    lg_params_destroy(p);
    lg_camera_release(top);
    lg_scene_release(hot);
    lg_volume_release(slab);
}

static int32_t cancel_at_once(void* user, const char* stage, double fraction) {
    (void)fraction;
    assert_string_equal(stage, "render");
    ++*(int*)user;
    return 1;
}

static int32_t count_progress(void* user, const char* stage, double fraction) {
    (void)stage;
    assert_true(fraction >= 0 && fraction <= 1);
    if (fraction == 1.0) ++*(int*)user;
    return 0;
}

static void progress_reports_and_cancels(void** state) {
    lg_context* c = NULL;
    test_image img = test_image_alloc(32, 32);
    int calls = 0, finished = 0;
    (void)state;
    LG_CHECK(lg_context_create(&c));
    LG_CHECK(lg_context_set_progress_callback(c, cancel_at_once, &calls));
    LG_EXPECT_ERROR(test_render_tile(c, scene, camera, NULL, &img, 0, 0, 32, 32), LG_ERROR_CANCELLED, "cancelled");
    assert_true(calls >= 1);
    LG_CHECK(lg_context_set_progress_callback(c, count_progress, &finished));
    LG_CHECK(test_render_tile(c, scene, camera, NULL, &img, 0, 0, 32, 32)); /* the scene is still usable */
    assert_int_equal(finished, 1);
    test_image_free(&img);
    lg_context_release(c);
}

static void log_messages(void* user, int32_t level, const char* message) {
    assert_true(level >= LG_LOG_INFO);
    if (strstr(message, "active voxels")) ++*(int*)user;
}

static void log_callback_receives_messages(void** state) {
    lg_context* c = NULL;
    lg_volume* v = NULL;
    int seen = 0;
    char path[1024];
    (void)state;
    snprintf(path, sizeof path, "%s/plume_f050.vdb", test_data_dir());
    {
        FILE* f = fopen(path, "rb");
        if (!f) skip();
        fclose(f);
    }
    LG_CHECK(lg_context_create(&c));
    LG_CHECK(lg_context_set_log_callback(c, log_messages, &seen, LG_LOG_INFO));
    LG_CHECK(lg_volume_open(c, path, NULL, &v));
    assert_int_equal(seen, 1);
    lg_volume_release(v);
    lg_context_release(c);
}

/* Counts the log lines that say light caches were built, those that say they were read, and the
 * warnings that caches read from a file had other settings than a call's. */
typedef struct cache_log {
    int built, read, mismatched;
} cache_log;

static void count_cache_lines(void* user, int32_t level, const char* message) {
    cache_log* log = (cache_log*)user;
    if (strstr(message, "light caches:") && strstr(message, "built in")) ++log->built;
    if (strstr(message, "light caches:") && strstr(message, "read from")) ++log->read;
    if (level == LG_LOG_WARNING && strstr(message, "read from a file were built with") &&
        strstr(message, "shadow_cache_resolution=48") && strstr(message, "shadow_cache_resolution=40"))
        ++log->mismatched;
}

static lg_scene* scene_with(lg_context* c, lg_volume* volume, lg_light* const* scene_lights, double density_scale) {
    lg_scene* out = NULL;
    lg_params* p = test_params();
    LG_CHECK(lg_params_set_float(p, "density_scale", density_scale));
    LG_CHECK(lg_scene_create(c, volume, scene_lights, 2, p, &out));
    lg_params_destroy(p);
    return out;
}

static void light_caches_round_trip_through_a_file(void** state) {
    /* A distant and an environment light: both kinds of cache. The scene built from scratch in
     * another context renders bit for bit the same from the file, without building any cache. */
    const int W = 40, H = 30;
    char path[1024], other[1024];
    test_image built = test_image_alloc(W, H), read = test_image_alloc(W, H);
    lg_params* params = test_params();
    lg_context* c = NULL;
    lg_scene *fresh, *thicker, *relit, *elsewhere;
    lg_light* moved[2];
    lg_volume* smaller = NULL;
    cache_log log = {0, 0, 0};
    FILE* f;
    (void)state;
    snprintf(path, sizeof path, "%s/light_caches.vdb", test_tmp_dir());
    snprintf(other, sizeof other, "%s/light_caches_cut.vdb", test_tmp_dir());
    LG_CHECK(lg_params_set_int(params, "samples", 2));
    LG_CHECK(lg_params_set_int(params, "shadow_cache_resolution", 48));
    test_render(ctx, scene, camera, params, &built);
    LG_CHECK(lg_scene_write_light_caches(ctx, scene, params, path));

    LG_CHECK(lg_context_create(&c));
    LG_CHECK(lg_context_set_log_callback(c, count_cache_lines, &log, LG_LOG_INFO));
    fresh = scene_with(c, cloud, lights, 6);
    LG_CHECK(lg_scene_read_light_caches(c, fresh, path));
    test_render(c, fresh, camera, params, &read);
    assert_true(same_image(&built, &read));
    assert_int_equal(log.read, 1);
    assert_int_equal(log.built, 0);
    assert_int_equal(log.mismatched, 0);
    /* Other cache settings are not the file's: that render builds its own, with a warning that
     * names both settings (a kept file would otherwise be rebuilt from on every run unawares). */
    LG_CHECK(lg_params_set_int(params, "shadow_cache_resolution", 40));
    test_render(c, fresh, camera, params, &read);
    assert_int_equal(log.built, 1);
    assert_int_equal(log.mismatched, 1);

    /* Another shadow medium, other lights, another density grid: refused, saying which. */
    thicker = scene_with(c, cloud, lights, 7);
    LG_EXPECT_ERROR(lg_scene_read_light_caches(c, thicker, path), LG_ERROR_INVALID_ARGUMENT, "shadow medium");
    {
        lg_params* p = test_params();
        LG_CHECK(lg_params_set_float3(p, "direction", 0.3, -1, -0.2));
        LG_CHECK(lg_light_create(c, "distant", p, &moved[0]));
        lg_params_destroy(p);
        moved[1] = lights[1];
        relit = scene_with(c, cloud, moved, 6);
        LG_EXPECT_ERROR(lg_scene_read_light_caches(c, relit, path), LG_ERROR_INVALID_ARGUMENT, "set of lights");
        p = test_params();
        LG_CHECK(lg_params_set_int(p, "resolution", 24));
        LG_CHECK(lg_volume_create_procedural(c, "cloud", p, &smaller));
        lg_params_destroy(p);
        elsewhere = scene_with(c, smaller, lights, 6);
        LG_EXPECT_ERROR(lg_scene_read_light_caches(c, elsewhere, path), LG_ERROR_INVALID_ARGUMENT, "density grid");
    }

    /* A file cut short, a file that is not caches, none at all; a memory limit below them. */
    {
        char buffer[1 << 16];
        size_t n;
        FILE* in = fopen(path, "rb");
        assert_non_null(in);
        n = fread(buffer, 1, sizeof buffer, in);
        fclose(in);
        f = fopen(other, "wb");
        assert_non_null(f);
        fwrite(buffer, 1, n / 2, f);
        fclose(f);
    }
    LG_EXPECT_ERROR(lg_scene_read_light_caches(c, fresh, other), LG_ERROR_FORMAT, "light_caches_cut.vdb");
    LG_CHECK(lg_volume_write(cloud, other));
    LG_EXPECT_ERROR(lg_scene_read_light_caches(c, fresh, other), LG_ERROR_FORMAT, "not a LightGraph light-cache file");
    LG_EXPECT_ERROR(lg_scene_read_light_caches(c, fresh, "/nonexistent/caches.vdb"), LG_ERROR_IO, "nonexistent");
    LG_CHECK(lg_context_set_memory_limit(c, 1000));
    LG_EXPECT_ERROR(lg_scene_read_light_caches(c, fresh, path), LG_ERROR_INVALID_ARGUMENT, "light caches");

    LG_EXPECT_ERROR(lg_scene_read_light_caches(c, NULL, path), LG_ERROR_INVALID_ARGUMENT, "scene");
    LG_CHECK(lg_params_set_string(params, "shadow_cache", "off"));
    LG_EXPECT_ERROR(lg_scene_write_light_caches(ctx, scene, params, path), LG_ERROR_INVALID_ARGUMENT, "shadow_cache = off");
    LG_CHECK(lg_params_set_string(params, "shadow_cache", "on"));
    LG_EXPECT_ERROR(lg_scene_write_light_caches(ctx, scene, params, "/nonexistent/caches.vdb"), LG_ERROR_IO, "nonexistent");

    lg_scene_release(fresh);
    lg_scene_release(thicker);
    lg_scene_release(relit);
    lg_scene_release(elsewhere);
    lg_light_release(moved[0]);
    lg_volume_release(smaller);
    lg_context_release(c);
    lg_params_destroy(params);
    test_image_free(&built);
    test_image_free(&read);
}

static void invalid_render_calls_are_refused(void** state) {
    test_image img = test_image_alloc(8, 8);
    lg_aov_buffer b[2];
    lg_params* p = test_params();
    (void)state;
    b[0].aov = LG_AOV_BEAUTY;
    b[0].reserved = 0;
    b[0].data = img.beauty;
    b[0].pixel_stride = 4;
    b[0].row_stride = 32;
    b[1] = b[0];
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 0, 8, 0, 0, 1, 1, b, 1), LG_ERROR_INVALID_ARGUMENT, "image size");
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 1000000, 1000000, 0, 0, 8, 8, b, 1),
                    LG_ERROR_INVALID_ARGUMENT, "image size");
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 8, 8, 4, 0, 8, 8, b, 1), LG_ERROR_INVALID_ARGUMENT, "outside");
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 8, 8, -1, 0, 4, 4, b, 1), LG_ERROR_INVALID_ARGUMENT, "outside");
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 8, 8, 0, 0, 0, 4, b, 1), LG_ERROR_INVALID_ARGUMENT, "empty");
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 8, 8, 0, 0, 8, 8, b, 0), LG_ERROR_INVALID_ARGUMENT, "no AOV");
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 8, 8, 0, 0, 8, 8, NULL, 1), LG_ERROR_INVALID_ARGUMENT, "buffers");
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 8, 8, 0, 0, 8, 8, b, 2), LG_ERROR_INVALID_ARGUMENT, "repeats");
    LG_EXPECT_ERROR(lg_render_tile(ctx, NULL, camera, NULL, NULL, 8, 8, 0, 0, 8, 8, b, 1), LG_ERROR_INVALID_ARGUMENT, "'scene'");
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, NULL, NULL, NULL, 8, 8, 0, 0, 8, 8, b, 1), LG_ERROR_INVALID_ARGUMENT, "'camera'");
    LG_EXPECT_ERROR(lg_render_tile(NULL, scene, camera, NULL, NULL, 8, 8, 0, 0, 8, 8, b, 1), LG_ERROR_INVALID_ARGUMENT, "'context'");
    b[1].aov = 17;
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 8, 8, 0, 0, 8, 8, b + 1, 1), LG_ERROR_INVALID_ARGUMENT, "unknown AOV");
    b[1].aov = LG_AOV_SINGLE;
    b[1].pixel_stride = 2;
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 8, 8, 0, 0, 8, 8, b + 1, 1), LG_ERROR_INVALID_ARGUMENT, "pixel_stride");
    b[1].pixel_stride = 4;
    b[1].row_stride = 8;
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 8, 8, 0, 0, 8, 8, b + 1, 1), LG_ERROR_INVALID_ARGUMENT, "row_stride");
    b[1].row_stride = 32;
    b[1].reserved = 1;
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 8, 8, 0, 0, 8, 8, b + 1, 1), LG_ERROR_INVALID_ARGUMENT, "reserved");
    b[1].data = NULL;
    b[1].reserved = 0;
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, NULL, 8, 8, 0, 0, 8, 8, b + 1, 1), LG_ERROR_INVALID_ARGUMENT, "data is NULL");
    LG_CHECK(lg_params_set_int(p, "samples", 0));
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, p, 8, 8, 0, 0, 8, 8, b, 1), LG_ERROR_INVALID_ARGUMENT, "'samples'");
    LG_CHECK(lg_params_set_int(p, "samples", 1));
    LG_CHECK(lg_params_set_string(p, "shadow_cache", "sometimes"));
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, p, 8, 8, 0, 0, 8, 8, b, 1), LG_ERROR_INVALID_ARGUMENT,
                    "'shadow_cache' is 'sometimes'; expected on or off");
    LG_CHECK(lg_params_set_string(p, "shadow_cache", "on"));
    LG_CHECK(lg_params_set_int(p, "shadow_cache_resolution", 2));
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, p, 8, 8, 0, 0, 8, 8, b, 1), LG_ERROR_INVALID_ARGUMENT,
                    "'shadow_cache_resolution'");
    LG_CHECK(lg_params_set_int(p, "shadow_cache_resolution", 256));
    LG_CHECK(lg_params_set_float(p, "primary_step", 0));
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, p, 8, 8, 0, 0, 8, 8, b, 1), LG_ERROR_INVALID_ARGUMENT, "'primary_step'");
    LG_CHECK(lg_params_unset(p, "primary_step"));
    LG_CHECK(lg_params_set_float(p, "density_scale", 1));
    LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, NULL, p, 8, 8, 0, 0, 8, 8, b, 1), LG_ERROR_INVALID_ARGUMENT,
                    "does not apply to render");
    lg_params_destroy(p);
    test_image_free(&img);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(images_are_bit_identical_for_any_tiling),
        cmocka_unit_test(emission_matches_closed_form),
        cmocka_unit_test(progress_reports_and_cancels),
        cmocka_unit_test(log_callback_receives_messages),
        cmocka_unit_test(light_caches_round_trip_through_a_file),
        cmocka_unit_test(invalid_render_calls_are_refused),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
