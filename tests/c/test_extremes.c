/* Numerical extremes: finite output (or a clear error) at the edges of every range, and the
 * physical invariance of the renderer under scaling the world by s and the density by 1/s. */
#define LG_TEST_SHARED_CONTEXT
#include "test_util.h"


/* A soft ball of n^3 voxels of size h, first voxel centre at origin. */
static lg_volume* ball(int n, double h, const double origin[3]) {
    float* d = (float*)malloc(sizeof(float) * (size_t)n * n * n);
    lg_volume* v = NULL;
    int i, j, k;
    assert_non_null(d);
    for (k = 0; k < n; ++k)
        for (j = 0; j < n; ++j)
            for (i = 0; i < n; ++i) {
                double x = (i - (n - 1) / 2.0) / (n / 2.0), y = (j - (n - 1) / 2.0) / (n / 2.0),
                       z = (k - (n - 1) / 2.0) / (n / 2.0);
                double r = sqrt(x * x + y * y + z * z);
                d[i + n * (j + n * k)] = r < 1 ? (float)(1 - r) : 0.0f;
            }
    LG_CHECK(lg_volume_create_dense(ctx, d, NULL, n, n, n, h, origin, &v));
    free(d);
    return v;
}

static lg_light* sun(double intensity) {
    lg_params* p = test_params();
    lg_light* l = NULL;
    LG_CHECK(lg_params_set_float3(p, "direction", -0.4, -1, -0.2));
    LG_CHECK(lg_params_set_float(p, "intensity", intensity));
    LG_CHECK(lg_light_create(ctx, "distant", p, &l));
    lg_params_destroy(p);
    return l;
}

static lg_camera* camera_at(double x, double y, double z, double tx, double ty, double tz) {
    lg_params* p = test_params();
    lg_camera* c = NULL;
    LG_CHECK(lg_params_set_float3(p, "position", x, y, z));
    LG_CHECK(lg_params_set_float3(p, "look_at", tx, ty, tz));
    LG_CHECK(lg_params_set_float(p, "fov", 40));
    LG_CHECK(lg_camera_create(ctx, p, &c));
    lg_params_destroy(p);
    return c;
}

/* Renders 24x16 (with an MSG when given) and checks every value is finite, alpha in [0, 1]. */
static void render_is_finite(const lg_scene* scene, const lg_camera* camera, const lg_msg* msg, double* mean_alpha) {
    const int W = 24, H = 16;
    test_image img = test_image_alloc(W, H);
    lg_aov_buffer b = {LG_AOV_BEAUTY, 0, img.beauty, 4, 4 * W};
    double alpha = 0;
    int i;
    LG_CHECK(lg_render_tile(ctx, scene, camera, msg, NULL, W, H, 0, 0, W, H, &b, 1));
    for (i = 0; i < W * H * 4; ++i) assert_true(isfinite(img.beauty[i]) && img.beauty[i] >= 0);
    for (i = 0; i < W * H; ++i) {
        assert_true(img.beauty[i * 4 + 3] <= 1.0f);
        alpha += img.beauty[i * 4 + 3];
    }
    if (mean_alpha) *mean_alpha = alpha / (W * H);
    test_image_free(&img);
}

static lg_scene* scene_of(lg_volume* v, lg_light* l, double density_scale, double absorption, double scattering) {
    lg_params* p = test_params();
    lg_scene* s = NULL;
    LG_CHECK(lg_params_set_float(p, "density_scale", density_scale));
    LG_CHECK(lg_params_set_float(p, "density_max", 1e30));
    LG_CHECK(lg_params_set_float3(p, "absorption", absorption, absorption, absorption));
    LG_CHECK(lg_params_set_float3(p, "scattering", scattering, scattering, scattering));
    LG_CHECK(lg_scene_create(ctx, v, l ? &l : NULL, l ? 1 : 0, p, &s));
    lg_params_destroy(p);
    return s;
}

/* Renders, builds a small graph, bakes and renders with it: everything finite. */
static void all_stages_finite(lg_scene* s, const lg_camera* c, int iterations, int points, int per_kernel) {
    lg_params* p = test_params();
    lg_graph* g = NULL;
    lg_msg* m = NULL;
    render_is_finite(s, c, NULL, NULL);
    LG_CHECK(lg_params_set_int(p, "iterations", iterations));
    LG_CHECK(lg_params_set_int(p, "points", points));
    LG_CHECK(lg_graph_create(ctx, s, p, &g));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_int(p, "points_per_kernel", per_kernel));
    LG_CHECK(lg_params_set_int(p, "probes", 1024)); /* the calibration runs at every extreme, cheaply */
    LG_CHECK(lg_msg_bake(ctx, g, NULL, p, &m));
    lg_params_destroy(p);
    render_is_finite(s, c, m, NULL);
    lg_msg_release(m);
    lg_graph_release(g);
}

static void densities_from_1e_6_to_1e6(void** state) {
    double origin[3] = {-1, -1, -1}, scales[] = {1e-6, 1e-3, 1, 1e3, 1e6};
    lg_volume* v = ball(24, 2.0 / 24, origin);
    lg_light* l = sun(3);
    lg_camera* c = camera_at(0, 0, 4, 0, 0, 0);
    double previous = -1, alpha;
    size_t i;
    (void)state;
    for (i = 0; i < sizeof scales / sizeof *scales; ++i) {
        lg_scene* s = scene_of(v, l, scales[i], 0.1, 1.5);
        all_stages_finite(s, c, 2, 60, 3);
        render_is_finite(s, c, NULL, &alpha);
        assert_true(alpha >= previous); /* transmittance is monotone in density */
        previous = alpha;
        lg_scene_release(s);
    }
    assert_true(previous > 0.25); /* the dense ball is opaque where it is seen */
    lg_camera_release(c);
    lg_light_release(l);
    lg_volume_release(v);
}

/* Scaling the world by s and the density by 1/s leaves every optical depth, and so the image,
 * unchanged (steps are in voxels, so the sample lattice scales along). Voxel sizes 1e-4 .. 1e4. */
static void images_are_invariant_under_world_scale(void** state) {
    const double scales[] = {1.2e-3, 1e-1, 1, 1e2, 1.2e5};
    const int W = 24, H = 16;
    float* reference = NULL;
    double peak = 0;
    size_t k;
    (void)state;
    for (k = 0; k < sizeof scales / sizeof *scales; ++k) {
        const double s = scales[k];
        double origin[3];
        lg_volume* v;
        lg_light* l = sun(3);
        lg_scene* scene;
        lg_camera* c;
        test_image img = test_image_alloc(W, H);
        lg_aov_buffer b = {LG_AOV_BEAUTY, 0, img.beauty, 4, 4 * W};
        int i;
        origin[0] = origin[1] = origin[2] = -1 * s;
        v = ball(24, 2.0 / 24 * s, origin);
        scene = scene_of(v, l, 4.0 / s, 0.1, 1.5);
        c = camera_at(0.3 * s, 0.2 * s, 4 * s, 0, 0, 0);
        LG_CHECK(lg_render_tile(ctx, scene, c, NULL, NULL, W, H, 0, 0, W, H, &b, 1));
        if (!reference) {
            reference = img.beauty;
            img.beauty = NULL;
            for (i = 0; i < W * H * 4; ++i) peak = fmax(peak, reference[i]);
            assert_true(peak > 0.01);
        } else {
            for (i = 0; i < W * H * 4; ++i)
                if (fabs(img.beauty[i] - reference[i]) > 2e-3 * peak)
                    fail_msg("scale %g: value %d is %g, at the first scale %g", s, i, img.beauty[i], reference[i]);
        }
        test_image_free(&img);
        lg_camera_release(c);
        lg_scene_release(scene);
        lg_light_release(l);
        lg_volume_release(v);
    }
    free(reference);
}

static void one_voxel_and_degenerate_volumes(void** state) {
    float one = 1;
    double origin[3] = {0, 0, 0};
    lg_volume* v = NULL;
    lg_light* l = sun(1);
    lg_scene* s;
    lg_camera* c = camera_at(0, 0, 3, 0, 0, 0);
    (void)state;
    /* Voxels too small for OpenVDB's transforms are a clear error. */
    LG_EXPECT_ERROR(lg_volume_create_dense(ctx, &one, NULL, 1, 1, 1, 1e-7, origin, &v), LG_ERROR_INVALID_ARGUMENT,
                    "voxel size");
    LG_CHECK(lg_volume_create_dense(ctx, &one, NULL, 1, 1, 1, 0.1, origin, &v));
    s = scene_of(v, l, 10, 0.1, 1.5);
    all_stages_finite(s, c, 3, 20, 1);
    lg_scene_release(s);
    lg_volume_release(v);
    lg_camera_release(c);
    lg_light_release(l);
}

static void cameras_inside_and_grazing(void** state) {
    const double h = 1.0 / 16;
    double origin[3] = {-1, -1, -1}, alpha;
    lg_volume* box = test_box(ctx, 32, 32, 32, h, origin, 1.0f); /* centres -1 .. ~0.94 */
    lg_light* l = sun(2);
    lg_scene* s = scene_of(box, l, 1, 0.5, 0.5);
    lg_camera* inside = camera_at(-0.03, -0.03, -0.03, 1, 0.2, 0.1);
    lg_camera* grazing = camera_at(-0.03, 1 - 1.5 * h, 5, -0.03, 1 - 1.5 * h, 0); /* along the top face */
    (void)state;
    render_is_finite(s, inside, NULL, &alpha);
    assert_true(alpha > 0.5); /* surrounded by the medium */
    render_is_finite(s, grazing, NULL, NULL);
    lg_camera_release(grazing);
    lg_camera_release(inside);
    lg_scene_release(s);
    lg_light_release(l);
    lg_volume_release(box);
}

static void light_intensities_and_albedos(void** state) {
    double origin[3] = {-1, -1, -1}, intensities[] = {1e-20, 1, 1e20};
    lg_volume* v = ball(16, 2.0 / 16, origin);
    lg_camera* c = camera_at(0, 0, 4, 0, 0, 0);
    size_t i;
    (void)state;
    for (i = 0; i < 3; ++i) {
        lg_light* l = sun(intensities[i]);
        lg_scene* s = scene_of(v, l, 4, 0.1, 1.5);
        all_stages_finite(s, c, 2, 40, 2);
        lg_scene_release(s);
        lg_scene_release(NULL);
        s = scene_of(v, l, 4, 0.0, 1.5); /* albedo 1 */
        all_stages_finite(s, c, 2, 40, 2);
        lg_scene_release(s);
        s = scene_of(v, l, 4, 1.5, 0.0); /* albedo 0 */
        all_stages_finite(s, c, 2, 40, 2);
        lg_scene_release(s);
        lg_light_release(l);
    }
    {   /* no extinction at all: a transparent volume */
        lg_light* l = sun(1);
        lg_scene* s = scene_of(v, l, 4, 0.0, 0.0);
        double alpha;
        all_stages_finite(s, c, 1, 20, 1);
        render_is_finite(s, c, NULL, &alpha);
        assert_true(alpha == 0);
        lg_scene_release(s);
        lg_light_release(l);
    }
    lg_camera_release(c);
    lg_volume_release(v);
}

static void iteration_and_kernel_extremes(void** state) {
    double origin[3] = {-1, -1, -1};
    lg_volume* v = ball(16, 2.0 / 16, origin);
    lg_light* l = sun(2);
    lg_scene* s = scene_of(v, l, 4, 0.1, 1.5);
    lg_camera* c = camera_at(0, 0, 4, 0, 0, 0);
    (void)state;
    all_stages_finite(s, c, 1, 40, 1);
    all_stages_finite(s, c, 1, 40, 100);
    all_stages_finite(s, c, 10000, 8, 1);
    lg_camera_release(c);
    lg_scene_release(s);
    lg_light_release(l);
    lg_volume_release(v);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(densities_from_1e_6_to_1e6),
        cmocka_unit_test(images_are_invariant_under_world_scale),
        cmocka_unit_test(one_voxel_and_degenerate_volumes),
        cmocka_unit_test(cameras_inside_and_grazing),
        cmocka_unit_test(light_intensities_and_albedos),
        cmocka_unit_test(iteration_and_kernel_extremes),
    };
    return cmocka_run_group_tests(tests, test_context_setup, test_context_teardown);
}
