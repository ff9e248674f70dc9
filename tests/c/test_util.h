/* Shared helpers of the C API tests: handle set-up, whole-image renders, simple statistics.
 * Everything goes through the public API only (black-box tests). */
#ifndef LG_TEST_UTIL_H
#define LG_TEST_UTIL_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "lightgraph.h"

/* Fails the test with the library's message when a call does not return LG_OK. */
#define LG_CHECK(call)                                                                       \
    do {                                                                                     \
        lg_status status_ = (call);                                                          \
        if (status_ != LG_OK) fail_msg("%s -> %s: %s", #call, lg_status_string(status_), lg_last_error()); \
    } while (0)

/* Asserts that a call fails with `expected` and that its message contains `fragment`. */
#define LG_EXPECT_ERROR(call, expected, fragment)                                            \
    do {                                                                                     \
        lg_status status_ = (call);                                                          \
        if (status_ != (expected))                                                           \
            fail_msg("%s -> %s, expected %s (%s)", #call, lg_status_string(status_),         \
                     lg_status_string(expected), lg_last_error());                           \
        if (strstr(lg_last_error(), (fragment)) == NULL)                                     \
            fail_msg("%s: message '%s' does not mention '%s'", #call, lg_last_error(), (fragment)); \
    } while (0)

static inline lg_params* test_params(void) {
    lg_params* p = NULL;
    LG_CHECK(lg_params_create(&p));
    return p;
}

static inline const char* test_data_dir(void) {
    const char* dir = getenv("LG_TEST_DATA");
    return dir ? dir : "";
}

static inline const char* test_tmp_dir(void) {
    const char* dir = getenv("LG_TEST_TMP");
    return dir ? dir : "/tmp";
}

/* A dense nx*ny*nz box of constant density, voxel size h, with its first voxel centre at origin. */
static inline lg_volume* test_box(lg_context* ctx, int nx, int ny, int nz, double h, const double origin[3],
                                  float density) {
    size_t n = (size_t)nx * ny * nz, i;
    float* data = (float*)malloc(n * sizeof(float));
    lg_volume* volume = NULL;
    assert_non_null(data);
    for (i = 0; i < n; ++i) data[i] = density;
    LG_CHECK(lg_volume_create_dense(ctx, data, NULL, nx, ny, nz, h, origin, &volume));
    free(data);
    return volume;
}

/* Whole-image AOV buffers. */
typedef struct test_image {
    int width, height;
    float* beauty;   /* RGBA */
    float* single;   /* RGB */
    float* emission; /* RGB */
} test_image;

static inline test_image test_image_alloc(int width, int height) {
    test_image img;
    img.width = width;
    img.height = height;
    img.beauty = (float*)calloc((size_t)width * height * 4, sizeof(float));
    img.single = (float*)calloc((size_t)width * height * 3, sizeof(float));
    img.emission = (float*)calloc((size_t)width * height * 3, sizeof(float));
    assert_non_null(img.beauty);
    assert_non_null(img.single);
    assert_non_null(img.emission);
    return img;
}

static inline void test_image_free(test_image* img) {
    free(img->beauty);
    free(img->single);
    free(img->emission);
}

/* Renders the tile (x0, y0, w, h) of `img` (strides of the whole image). */
static inline lg_status test_render_tile(lg_context* ctx, const lg_scene* scene, const lg_camera* camera,
                                         const lg_params* params, test_image* img, int x0, int y0, int w, int h) {
    const int64_t W = img->width;
    lg_aov_buffer buffers[3];
    buffers[0].aov = LG_AOV_BEAUTY;
    buffers[0].reserved = 0;
    buffers[0].data = img->beauty + (y0 * W + x0) * 4;
    buffers[0].pixel_stride = 4;
    buffers[0].row_stride = 4 * W;
    buffers[1].aov = LG_AOV_SINGLE;
    buffers[1].reserved = 0;
    buffers[1].data = img->single + (y0 * W + x0) * 3;
    buffers[1].pixel_stride = 3;
    buffers[1].row_stride = 3 * W;
    buffers[2].aov = LG_AOV_EMISSION;
    buffers[2].reserved = 0;
    buffers[2].data = img->emission + (y0 * W + x0) * 3;
    buffers[2].pixel_stride = 3;
    buffers[2].row_stride = 3 * W;
    return lg_render_tile(ctx, scene, camera, NULL, params, img->width, img->height, x0, y0, w, h, buffers, 3);
}

static inline void test_render(lg_context* ctx, const lg_scene* scene, const lg_camera* camera,
                               const lg_params* params, test_image* img) {
    LG_CHECK(test_render_tile(ctx, scene, camera, params, img, 0, 0, img->width, img->height));
}

/* Mean of channel `c` (of `channels`) over the centred square of side `side` pixels. */
static inline double test_centre_mean(const float* data, int channels, int c, int width, int height, int side) {
    double sum = 0;
    int x, y, x0 = width / 2 - side / 2, y0 = height / 2 - side / 2;
    for (y = y0; y < y0 + side; ++y)
        for (x = x0; x < x0 + side; ++x) sum += data[((size_t)y * width + x) * channels + c];
    return sum / ((double)side * side);
}

static inline void assert_close(double actual, double expected, double relative, const char* what) {
    double error = fabs(actual - expected) / fabs(expected);
    if (!(error <= relative))
        fail_msg("%s: got %.7g, expected %.7g (relative error %.3g > %.3g)", what, actual, expected, error, relative);
}

#ifdef LG_TEST_SHARED_CONTEXT
/* One context for a whole cmocka group: cmocka_run_group_tests(tests, test_context_setup,
 * test_context_teardown). */
static lg_context* ctx;

static inline int test_context_setup(void** state) {
    (void)state;
    return lg_context_create(&ctx) == LG_OK ? 0 : -1;
}

static inline int test_context_teardown(void** state) {
    (void)state;
    lg_context_release(ctx);
    return 0;
}
#endif

#endif
