/* Many host threads on shared immutable objects give exactly the serial result (also while
 * they race to build a scene's light caches); cancellation stops long calls early, the light
 * caches' build among them, and leaves objects usable; the context's memory limit is honoured. */
#include <pthread.h>
#include <time.h>
#include <unistd.h>

#include "test_util.h"

#define THREADS 8
#define W 64
#define H 48

static lg_context* ctx;
static lg_scene* scene;
static lg_camera* camera;
static lg_graph* graph;
static lg_msg* msg;
static lg_volume* cloud;
static lg_light* light;

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int setup(void** state) {
    lg_params* p;
    (void)state;
    if (lg_context_create(&ctx) != LG_OK) return -1;
    p = test_params();
    LG_CHECK(lg_params_set_int(p, "resolution", 48));
    LG_CHECK(lg_volume_create_procedural(ctx, "cloud", p, &cloud));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float3(p, "direction", 0.4, -1, -0.3));
    LG_CHECK(lg_params_set_float(p, "intensity", 3));
    LG_CHECK(lg_light_create(ctx, "distant", p, &light));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float(p, "density_scale", 6));
    LG_CHECK(lg_scene_create(ctx, cloud, &light, 1, p, &scene));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float3(p, "position", 0, 0.3, 4));
    LG_CHECK(lg_params_set_float3(p, "look_at", 0, 0, 0));
    LG_CHECK(lg_params_set_float(p, "fov", 35));
    LG_CHECK(lg_camera_create(ctx, p, &camera));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_int(p, "iterations", 4));
    LG_CHECK(lg_graph_create(ctx, scene, p, &graph));
    lg_params_destroy(p);
    LG_CHECK(lg_msg_bake(ctx, graph, NULL, NULL, &msg));
    return 0;
}

static int teardown(void** state) {
    (void)state;
    lg_msg_release(msg);
    lg_graph_release(graph);
    lg_camera_release(camera);
    lg_scene_release(scene);
    lg_light_release(light);
    lg_volume_release(cloud);
    lg_context_release(ctx);
    return 0;
}

struct worker {
    int index;
    const lg_scene* scene;
    float* image; /* shared RGBA, W x H */
    float* lookups;
    const float* points;
    lg_status status;
};

/* Thread t renders rows t, t+8, ... of the shared image and looks up the shared MSG. */
static void* work(void* arg) {
    struct worker* w = (struct worker*)arg;
    int y;
    w->status = LG_OK;
    for (y = w->index; y < H && w->status == LG_OK; y += THREADS) {
        lg_aov_buffer b = {LG_AOV_BEAUTY, 0, w->image + (size_t)y * W * 4, 4, 4 * W};
        w->status = lg_render_tile(ctx, w->scene, camera, msg, NULL, W, H, 0, y, W, 1, &b, 1);
    }
    if (w->status == LG_OK) w->status = lg_msg_sample_batch(msg, LG_MSG_RADIANCE, 512, w->points, 3, w->lookups, 3);
    return NULL;
}

/* The scene of setup() again, with no light caches built yet. */
static lg_scene* fresh_scene(void) {
    lg_params* p = test_params();
    lg_scene* s = NULL;
    LG_CHECK(lg_params_set_float(p, "density_scale", 6));
    LG_CHECK(lg_scene_create(ctx, cloud, &light, 1, p, &s));
    lg_params_destroy(p);
    return s;
}

static void eight_host_threads_get_the_serial_result(void** state) {
    float* serial = (float*)calloc((size_t)W * H * 4, sizeof(float));
    float* shared = (float*)calloc((size_t)W * H * 4, sizeof(float));
    float points[512 * 3], expected[512 * 3], got[THREADS][512 * 3];
    pthread_t threads[THREADS];
    struct worker workers[THREADS];
    lg_aov_buffer b = {LG_AOV_BEAUTY, 0, serial, 4, 4 * W};
    lg_scene* racing = fresh_scene(); /* its first renders race to build its light caches */
    int i, round;
    (void)state;
    for (i = 0; i < 512 * 3; ++i) points[i] = -0.9f + 1.8f * (float)((i * 7919) % 1000) / 1000.0f;
    LG_CHECK(lg_render_tile(ctx, scene, camera, msg, NULL, W, H, 0, 0, W, H, &b, 1));
    LG_CHECK(lg_msg_sample_batch(msg, LG_MSG_RADIANCE, 512, points, 3, expected, 3));
    for (round = 0; round < 2; ++round) {
        memset(shared, 0, sizeof(float) * W * H * 4);
        for (i = 0; i < THREADS; ++i) {
            workers[i].index = i;
            workers[i].scene = round == 0 ? racing : scene;
            workers[i].image = shared;
            workers[i].lookups = got[i];
            workers[i].points = points;
            assert_int_equal(pthread_create(&threads[i], NULL, work, &workers[i]), 0);
        }
        for (i = 0; i < THREADS; ++i) {
            pthread_join(threads[i], NULL);
            if (workers[i].status != LG_OK) fail_msg("thread %d: %s", i, lg_status_string(workers[i].status));
            assert_memory_equal(got[i], expected, sizeof expected);
        }
        assert_memory_equal(shared, serial, sizeof(float) * W * H * 4);
    }
    lg_scene_release(racing);
    free(serial);
    free(shared);
}

struct canceller {
    double after, cancelled_at;
    int calls;
};

/* Lets the call run for `after` seconds, then cancels. */
static int32_t cancel_later(void* user, const char* stage, double fraction) {
    struct canceller* c = (struct canceller*)user;
    (void)stage;
    (void)fraction;
    ++c->calls;
    if (c->cancelled_at > 0) return 1;
    if (now() < c->after) return 0;
    c->cancelled_at = now();
    return 1;
}

/* Cancels `call` a little into its run and returns how long it took to stop, after checking it
 * stopped with LG_ERROR_CANCELLED well before a full run (timed in the same test) would end. */
typedef lg_status (*long_call)(lg_context* c);

static lg_status long_render(lg_context* c) {
    const int w = 480, h = 270;
    float* image = (float*)malloc(sizeof(float) * w * h * 4);
    lg_aov_buffer b = {LG_AOV_BEAUTY, 0, image, 4, 4 * w};
    lg_params* p = test_params();
    lg_status s;
    LG_CHECK(lg_params_set_int(p, "samples", 2));
    s = lg_render_tile(c, scene, camera, msg, p, w, h, 0, 0, w, h, &b, 1);
    lg_params_destroy(p);
    free(image);
    return s;
}

static lg_status long_graph(lg_context* c) {
    lg_params* p = test_params();
    lg_graph* g = NULL;
    lg_status s;
    LG_CHECK(lg_params_set_int(p, "iterations", 2));
    LG_CHECK(lg_params_set_int(p, "points", 4000));
    s = lg_graph_create(c, scene, p, &g);
    lg_graph_release(g);
    lg_params_destroy(p);
    return s;
}

static lg_status long_bake(lg_context* c) {
    lg_msg* m = NULL;
    lg_status s = lg_msg_bake(c, graph, NULL, NULL, &m);
    lg_msg_release(m);
    return s;
}

static void check_cancellation(long_call call, const char* what) {
    lg_context* c = NULL;
    struct canceller cancel = {0, 0, 0};
    double start, full, stop;
    LG_CHECK(lg_context_create(&c));
    start = now();
    LG_CHECK(call(c));
    full = now() - start;
    LG_CHECK(lg_context_set_progress_callback(c, cancel_later, &cancel));
    cancel.after = now() + 0.1 * full;
    assert_int_equal(call(c), LG_ERROR_CANCELLED);
    stop = now() - cancel.cancelled_at;
    print_message("%s: full run %.3f s, stopped %.1f ms after the cancel\n", what, full, stop * 1e3);
    assert_true(cancel.cancelled_at > 0);
    assert_true(stop < 0.25 * full); /* stops early, not at the end */
    LG_CHECK(lg_context_set_progress_callback(c, NULL, NULL));
    LG_CHECK(call(c)); /* and everything still works */
    lg_context_release(c);
}

/* Cancels a render while it builds the light caches of a fresh scene (stage "light cache"). */
static int32_t cancel_cache_build(void* user, const char* stage, double fraction) {
    int* seen = (int*)user;
    (void)fraction;
    if (strcmp(stage, "light cache") != 0) return 0;
    ++*seen;
    return 1;
}

static void a_cancelled_light_cache_build_leaves_the_scene_usable(void** state) {
    lg_context* c = NULL;
    lg_scene* s = fresh_scene();
    float* image = (float*)calloc((size_t)W * H * 4, sizeof(float));
    float* expected = (float*)calloc((size_t)W * H * 4, sizeof(float));
    lg_aov_buffer b = {LG_AOV_BEAUTY, 0, image, 4, 4 * W};
    lg_aov_buffer e = {LG_AOV_BEAUTY, 0, expected, 4, 4 * W};
    int seen = 0;
    (void)state;
    LG_CHECK(lg_context_create(&c));
    LG_CHECK(lg_context_set_progress_callback(c, cancel_cache_build, &seen));
    assert_int_equal(lg_render_tile(c, s, camera, msg, NULL, W, H, 0, 0, W, H, &b, 1), LG_ERROR_CANCELLED);
    assert_true(seen > 0);
    LG_CHECK(lg_context_set_progress_callback(c, NULL, NULL));
    LG_CHECK(lg_render_tile(c, s, camera, msg, NULL, W, H, 0, 0, W, H, &b, 1)); /* builds them now */
    LG_CHECK(lg_render_tile(c, scene, camera, msg, NULL, W, H, 0, 0, W, H, &e, 1));
    assert_memory_equal(image, expected, sizeof(float) * W * H * 4);
    free(image);
    free(expected);
    lg_scene_release(s);
    lg_context_release(c);
}

static void long_calls_stop_soon_after_a_cancel(void** state) {
    (void)state;
    check_cancellation(long_render, "render 480x270");
    check_cancellation(long_graph, "create-graph 2 x 4000 points");
    check_cancellation(long_bake, "bake-MSG");
}

static void memory_limit_is_honoured(void** state) {
    lg_context* c = NULL;
    lg_params* p = test_params();
    lg_graph* g = NULL;
    lg_msg* m = NULL;
    (void)state;
    LG_CHECK(lg_context_create(&c));
    LG_CHECK(lg_context_set_memory_limit(c, 1000000)); /* 1 MB */
    LG_CHECK(lg_params_set_int(p, "iterations", 10));
    LG_EXPECT_ERROR(lg_graph_create(c, scene, p, &g), LG_ERROR_INVALID_ARGUMENT, "memory limit of 1.0 MB");
    assert_non_null(strstr(lg_last_error(), "would keep about"));
    LG_CHECK(lg_context_set_memory_limit(c, 50000)); /* 50 kB: less than 3000 vertices' light */
    LG_EXPECT_ERROR(lg_msg_bake(c, graph, NULL, NULL, &m), LG_ERROR_INVALID_ARGUMENT, "memory limit");
    LG_CHECK(lg_context_set_memory_limit(c, 0));
    LG_CHECK(lg_msg_bake(c, graph, NULL, NULL, &m));
    lg_msg_release(m);
    { /* the light caches of a fresh scene are planned, and refused by name, before any is built */
        lg_scene* s = fresh_scene();
        lg_params* exact = test_params();
        float pixel[4];
        lg_aov_buffer b = {LG_AOV_BEAUTY, 0, pixel, 4, 4};
        LG_CHECK(lg_context_set_memory_limit(c, 50000));
        LG_EXPECT_ERROR(lg_render_tile(c, s, camera, NULL, NULL, 1, 1, 0, 0, 1, 1, &b, 1), LG_ERROR_INVALID_ARGUMENT,
                        "light caches");
        assert_non_null(strstr(lg_last_error(), "shadow_cache = off"));
        LG_CHECK(lg_params_set_string(exact, "shadow_cache", "off"));
        LG_CHECK(lg_render_tile(c, s, camera, NULL, exact, 1, 1, 0, 0, 1, 1, &b, 1));
        lg_params_destroy(exact);
        LG_CHECK(lg_context_set_memory_limit(c, 0));
        LG_CHECK(lg_render_tile(c, s, camera, NULL, NULL, 1, 1, 0, 0, 1, 1, &b, 1));
        lg_scene_release(s);
    }
    { /* volumes: a file's grids are refused from the nodes it declares, before they are read */
        lg_volume *v = NULL, *big = NULL;
        lg_params* res = test_params();
        char path[512];
        static float dense[64 * 64 * 64];
        const double origin[3] = {0, 0, 0};
        snprintf(path, sizeof path, "%s/lg_memory_limit_%d.vdb", test_tmp_dir(), (int)getpid());
        LG_CHECK(lg_params_set_int(res, "resolution", 64));
        LG_CHECK(lg_volume_create_procedural(c, "cloud", res, &big));
        LG_CHECK(lg_volume_write(big, path));
        lg_volume_release(big);
        for (size_t i = 0; i < sizeof dense / sizeof *dense; ++i) dense[i] = 0.5f;
        LG_CHECK(lg_context_set_memory_limit(c, 100000)); /* 100 kB */
        LG_EXPECT_ERROR(lg_volume_open(c, path, NULL, &v), LG_ERROR_INVALID_ARGUMENT, "the grids of");
        assert_non_null(strstr(lg_last_error(), "memory limit"));
        LG_EXPECT_ERROR(lg_volume_create_procedural(c, "cloud", res, &v), LG_ERROR_INVALID_ARGUMENT,
                        "procedural cloud of resolution 64");
        LG_EXPECT_ERROR(lg_volume_create_dense(c, dense, NULL, 64, 64, 64, 0.1, origin, &v),
                        LG_ERROR_INVALID_ARGUMENT, "memory limit");
        LG_CHECK(lg_volume_create_dense(c, dense, NULL, 16, 16, 16, 0.1, origin, &v)); /* ~20 kB */
        lg_volume_release(v);
        LG_CHECK(lg_context_set_memory_limit(c, 0));
        LG_CHECK(lg_volume_open(c, path, NULL, &v));
        lg_volume_release(v);
        remove(path);
        lg_params_destroy(res);
    }
    lg_params_destroy(p);
    lg_context_release(c);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(eight_host_threads_get_the_serial_result),
        cmocka_unit_test(long_calls_stop_soon_after_a_cancel),
        cmocka_unit_test(a_cancelled_light_cache_build_leaves_the_scene_usable),
        cmocka_unit_test(memory_limit_is_honoured),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
