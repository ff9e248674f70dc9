/* Renders simple homogeneous media and compares with closed forms: transmittance, single
 * scattering under distant, point and environment lights, each with the defaults (light caches,
 * adaptive camera steps) and on the exact path (shadow_cache = off, fixed steps). */
#define LG_TEST_SHARED_CONTEXT
#include "test_util.h"

#define PI 3.14159265358979323846


/* A slab 1 world unit thick (z in [0, 1] after trilinear filtering: 16 voxels of h = 1/16 have
 * centres 0.5h .. 15.5h), `half_width` units wide either side of x = y = 0, density 1. The
 * density integral along z is exactly 1 whatever the filtering at its faces. */
static lg_volume* make_slab(double half_width_x, double half_width_y) {
    const double h = 1.0 / 16;
    const int nx = (int)(2 * half_width_x / h), ny = (int)(2 * half_width_y / h);
    double origin[3];
    origin[0] = -(nx - 1) * h / 2;
    origin[1] = -(ny - 1) * h / 2;
    origin[2] = 0.5 * h;
    return test_box(ctx, nx, ny, 16, h, origin, 1.0f);
}

static lg_scene* make_scene(lg_volume* volume, lg_light* light, double absorption, double scattering,
                            double shadow_scale) {
    lg_params* p = test_params();
    lg_scene* scene = NULL;
    LG_CHECK(lg_params_set_float3(p, "absorption", absorption, absorption, absorption));
    LG_CHECK(lg_params_set_float3(p, "scattering", scattering, scattering, scattering));
    LG_CHECK(lg_params_set_float(p, "shadow_density_scale", shadow_scale));
    LG_CHECK(lg_scene_create(ctx, volume, light ? &light : NULL, light ? 1 : 0, p, &scene));
    lg_params_destroy(p);
    return scene;
}

/* A camera above the slab looking straight down -Z with a narrow field of view. */
static lg_camera* make_top_camera(void) {
    lg_params* p = test_params();
    lg_camera* camera = NULL;
    LG_CHECK(lg_params_set_float3(p, "position", 0, 0, 5));
    LG_CHECK(lg_params_set_float(p, "fov", 2));
    LG_CHECK(lg_camera_create(ctx, p, &camera));
    lg_params_destroy(p);
    return camera;
}

/* Mode 0: the defaults (light caches, adaptive camera steps); mode 1: the exact path (shadow rays
 * marched at every step, fixed camera steps). */
static const char* const shadow_modes[2] = {"defaults", "exact"};

static void set_mode(lg_params* p, int mode) {
    LG_CHECK(lg_params_set_string(p, "shadow_cache", mode == 0 ? "on" : "off"));
    LG_CHECK(lg_params_set_float(p, "primary_step_max", mode == 0 ? 7.0 : 0.25));
}

static lg_params* fine_render_params(int samples) {
    lg_params* p = test_params();
    LG_CHECK(lg_params_set_int(p, "samples", samples));
    LG_CHECK(lg_params_set_float(p, "primary_step", 0.25));
    LG_CHECK(lg_params_set_float(p, "shadow_step", 0.25));
    return p;
}

static lg_light* make_distant(double dx, double dy, double dz, double intensity) {
    lg_params* p = test_params();
    lg_light* light = NULL;
    LG_CHECK(lg_params_set_float3(p, "direction", dx, dy, dz));
    LG_CHECK(lg_params_set_float(p, "intensity", intensity));
    LG_CHECK(lg_light_create(ctx, "distant", p, &light));
    lg_params_destroy(p);
    return light;
}

/* Mean single-scattering red channel and alpha over the image centre. */
static void render_centre(lg_scene* scene, lg_camera* camera, lg_params* params, double* single, double* alpha) {
    test_image img = test_image_alloc(16, 16);
    test_render(ctx, scene, camera, params, &img);
    if (single) *single = test_centre_mean(img.single, 3, 0, 16, 16, 8);
    if (alpha) *alpha = test_centre_mean(img.beauty, 4, 3, 16, 16, 8);
    test_image_free(&img);
}

static void transmittance_of_homogeneous_slab(void** state) {
    (void)state;
    lg_volume* slab = make_slab(1, 1);
    lg_scene* scene = make_scene(slab, NULL, 0.7, 0.3, 1); /* sigma_t = 1 per unit */
    lg_camera* camera = make_top_camera();
    lg_params* params = fine_render_params(4);
    double alpha;
    render_centre(scene, camera, params, NULL, &alpha);
    assert_true(fabs(alpha - (1 - exp(-1.0))) < 1e-4);

    /* Twice the density: alpha = 1 - exp(-2). */
    lg_scene_release(scene);
    {
        lg_params* p = test_params();
        LG_CHECK(lg_params_set_float3(p, "absorption", 0.7, 0.7, 0.7));
        LG_CHECK(lg_params_set_float3(p, "scattering", 0.3, 0.3, 0.3));
        LG_CHECK(lg_params_set_float(p, "density_scale", 2));
        LG_CHECK(lg_scene_create(ctx, slab, NULL, 0, p, &scene));
        lg_params_destroy(p);
    }
    render_centre(scene, camera, params, NULL, &alpha);
    assert_true(fabs(alpha - (1 - exp(-2.0))) < 1e-4);

    lg_params_destroy(params);
    lg_camera_release(camera);
    lg_scene_release(scene);
    lg_volume_release(slab);
}

/* Light travelling along the view axis with cosine mu to the slab normal: single scattering
 * of a laterally infinite layered slab is albedo * E / (4 pi) * (1 - e^{-tau (1 + 1/mu)}) / (1 + 1/mu). */
static double slab_single_scattering(double albedo, double irradiance, double tau, double mu) {
    const double k = 1 + 1 / mu;
    return albedo * irradiance / (4 * PI) * (1 - exp(-tau * k)) / k;
}

static void single_scattering_of_slab_under_distant_light(void** state) {
    (void)state;
    lg_volume* slab = make_slab(4, 0.5);
    lg_camera* camera = make_top_camera();
    lg_params* params = fine_render_params(16);
    lg_light* overhead = make_distant(0, 0, -1, 2.0);
    lg_light* oblique = make_distant(sin(PI / 3), 0, -cos(PI / 3), 2.0);
    int mode;
    for (mode = 0; mode < 2; ++mode) {
        lg_scene* scene = make_scene(slab, overhead, 0.5, 0.5, 1);
        double single;
        set_mode(params, mode);
        render_centre(scene, camera, params, &single, NULL);
        assert_close(single, slab_single_scattering(0.5, 2.0, 1.0, 1.0), 0.005, shadow_modes[mode]);
        lg_scene_release(scene);

        scene = make_scene(slab, oblique, 0.5, 0.5, 1);
        render_centre(scene, camera, params, &single, NULL);
        assert_close(single, slab_single_scattering(0.5, 2.0, 1.0, 0.5), 0.01, shadow_modes[mode]);
        lg_scene_release(scene);
    }

    lg_light_release(oblique);
    lg_light_release(overhead);
    lg_params_destroy(params);
    lg_camera_release(camera);
    lg_volume_release(slab);
}

/* Two such slabs (z in [0, 1] and [3, 4], empty space between), the sun overhead, seen from
 * below: every path from the sun to the camera crosses both, so single scattering is
 * albedo * E / (4 pi) * (tau1 + tau2) e^{-(tau1 + tau2)}. The light cache's sweep skips the
 * marches in the gap and must carry the upper slab's depth across it (without, the lower slab
 * would be lit as if unshadowed: x1.9). */
static void slab_shadowed_across_empty_space(void** state) {
    const double h = 1.0 / 16;
    const int nx = 128, ny = 16, nz = 64;
    float* data = (float*)calloc((size_t)nx * ny * nz, sizeof(float));
    double origin[3], single;
    lg_volume* slabs = NULL;
    lg_camera* camera = NULL;
    lg_params* p = test_params();
    lg_params* params = fine_render_params(16);
    lg_light* overhead = make_distant(0, 0, -1, 2.0);
    int i, j, k, mode;
    (void)state;
    assert_non_null(data);
    for (k = 0; k < nz; ++k)
        if (k < 16 || k >= 48)
            for (j = 0; j < ny; ++j)
                for (i = 0; i < nx; ++i) data[((size_t)k * ny + j) * nx + i] = 1.0f;
    origin[0] = -(nx - 1) * h / 2;
    origin[1] = -(ny - 1) * h / 2;
    origin[2] = 0.5 * h;
    LG_CHECK(lg_volume_create_dense(ctx, data, NULL, nx, ny, nz, h, origin, &slabs));
    free(data);
    LG_CHECK(lg_params_set_float3(p, "position", 0, 0, -5));
    LG_CHECK(lg_params_set_float3(p, "look_at", 0, 0, 0));
    LG_CHECK(lg_params_set_float(p, "fov", 2));
    LG_CHECK(lg_camera_create(ctx, p, &camera));
    lg_params_destroy(p);
    for (mode = 0; mode < 2; ++mode) {
        lg_scene* scene = make_scene(slabs, overhead, 0.5, 0.5, 1);
        set_mode(params, mode);
        render_centre(scene, camera, params, &single, NULL);
        assert_close(single, 0.5 * 2.0 / (4 * PI) * 2 * exp(-2.0), 0.01, shadow_modes[mode]);
        lg_scene_release(scene);
    }
    lg_light_release(overhead);
    lg_params_destroy(params);
    lg_camera_release(camera);
    lg_volume_release(slabs);
}

/* Henyey-Greenstein p(cos theta) for the angle between the light's travel and the scattered light's. */
static double henyey_greenstein(double g, double cos_theta) {
    const double d = 1 + g * g - 2 * g * cos_theta;
    return (1 - g * g) / (4 * PI * d * sqrt(d));
}

/* The same slab seen from above under a sun overhead and at 60 degrees, with anisotropic phases:
 * single scattering is the isotropic closed form times 4 pi p(cos theta) — light travelling
 * down (-z) scatters back up towards the camera (+z), cos theta = -mu. A second lobe mixes
 * linearly. */
static void anisotropic_single_scattering_of_slab(void** state) {
    static const struct {
        double forward, back, weight;
    } phases[] = {{0.85, 0, 0}, {-0.5, 0, 0}, {0.3, 0, 0}, {0.8, -0.4, 0.3}};
    static const double mus[2] = {1.0, 0.5};
    (void)state;
    lg_volume* slab = make_slab(4, 0.5);
    lg_camera* camera = make_top_camera();
    lg_params* params = fine_render_params(16);
    size_t k;
    int mode, m;
    for (m = 0; m < 2; ++m) {
        const double mu = mus[m];
        lg_light* sun = make_distant(sqrt(1 - mu * mu), 0, -mu, 2.0);
        for (k = 0; k < sizeof phases / sizeof phases[0]; ++k) {
            lg_params* p = test_params();
            lg_scene* scene = NULL;
            const double phase = (1 - phases[k].weight) * henyey_greenstein(phases[k].forward, -mu) +
                                 phases[k].weight * henyey_greenstein(phases[k].back, -mu);
            char what[96];
            LG_CHECK(lg_params_set_float3(p, "absorption", 0.5, 0.5, 0.5));
            LG_CHECK(lg_params_set_float3(p, "scattering", 0.5, 0.5, 0.5));
            LG_CHECK(lg_params_set_float(p, "anisotropy", phases[k].forward));
            LG_CHECK(lg_params_set_float(p, "anisotropy_back", phases[k].back));
            LG_CHECK(lg_params_set_float(p, "anisotropy_back_weight", phases[k].weight));
            LG_CHECK(lg_scene_create(ctx, slab, &sun, 1, p, &scene));
            lg_params_destroy(p);
            for (mode = 0; mode < 2; ++mode) {
                double single;
                set_mode(params, mode);
                render_centre(scene, camera, params, &single, NULL);
                snprintf(what, sizeof what, "%s, mu %.1f, g %.2f / %.2f (weight %.1f)", shadow_modes[mode], mu,
                         phases[k].forward, phases[k].back, phases[k].weight);
                assert_close(single, slab_single_scattering(0.5, 2.0, 1.0, mu) * 4 * PI * phase,
                             mode == 1 ? 0.005 : 0.01, what);
            }
            lg_scene_release(scene);
        }
        lg_light_release(sun);
    }
    lg_params_destroy(params);
    lg_camera_release(camera);
    lg_volume_release(slab);
}

/* |g| < 1 and a weight in [0, 1]: the boundary and beyond are refused, naming the parameter. */
static void anisotropy_is_validated(void** state) {
    static const double bad[] = {1.0, -1.0, 1.5, -7.0};
    lg_volume* slab = make_slab(1, 1);
    size_t k;
    (void)state;
    for (k = 0; k < sizeof bad / sizeof bad[0]; ++k) {
        const char* names[2] = {"anisotropy", "anisotropy_back"};
        int n;
        for (n = 0; n < 2; ++n) {
            lg_params* p = test_params();
            lg_scene* scene = NULL;
            LG_CHECK(lg_params_set_float(p, names[n], bad[k]));
            assert_int_equal(lg_scene_create(ctx, slab, NULL, 0, p, &scene), LG_ERROR_INVALID_ARGUMENT);
            assert_non_null(strstr(lg_last_error(), names[n]));
            assert_null(scene);
            lg_params_destroy(p);
        }
    }
    {
        lg_params* p = test_params();
        lg_scene* scene = NULL;
        assert_int_equal(lg_params_set_float(p, "anisotropy", NAN), LG_ERROR_INVALID_ARGUMENT);  /* refused on entry */
        LG_CHECK(lg_params_set_float(p, "anisotropy_back_weight", 1.5));
        assert_int_equal(lg_scene_create(ctx, slab, NULL, 0, p, &scene), LG_ERROR_INVALID_ARGUMENT);
        assert_non_null(strstr(lg_last_error(), "anisotropy_back_weight"));
        lg_params_destroy(p);
    }
    lg_volume_release(slab);
}

/* A thin slab (1/16 unit, tau = 0.2) lit by a point light on the axis: single scattering
 * follows the irradiance I / d^2 (the slab's thickness changes d by under 1%). */
static void point_light_falls_off_with_inverse_square(void** state) {
    (void)state;
    const double h = 1.0 / 64;
    double origin[3] = {-(64 - 1) * h / 2, -(64 - 1) * h / 2, 0.5 * h};
    lg_volume* slab = test_box(ctx, 64, 64, 4, h, origin, 1.0f); /* z in [0, 1/16] */
    lg_camera* camera = make_top_camera();
    lg_params* params = fine_render_params(8);
    double near_value, far_value, d;
    int i, mode;
    for (mode = 0; mode < 2; ++mode) {
        set_mode(params, mode);
        for (i = 0; i < 2; ++i) {
            lg_params* p = test_params();
            lg_light* light = NULL;
            lg_scene* scene;
            d = i == 0 ? 4.0 : 8.0;
            LG_CHECK(lg_params_set_float3(p, "position", 0, 0, 1.0 / 32 + d));
            LG_CHECK(lg_params_set_float(p, "intensity", 50));
            LG_CHECK(lg_light_create(ctx, "point", p, &light));
            lg_params_destroy(p);
            scene = make_scene(slab, light, 1.6, 1.6, 1); /* tau = 3.2 * 1/16 = 0.2 */
            render_centre(scene, camera, params, i == 0 ? &near_value : &far_value, NULL);
            lg_scene_release(scene);
            lg_light_release(light);
        }
        assert_close(near_value / far_value, 4.0, 0.01, "ratio for distances 4 and 8");
        assert_close(near_value, slab_single_scattering(0.5, 50 / 16.0, 0.2, 1.0), 0.01, "absolute value at d = 4");
    }
    lg_params_destroy(params);
    lg_camera_release(camera);
    lg_volume_release(slab);
}

/* Without shadowing (shadow_density_scale 0), an environment of radiance L(w) gives single
 * scattering albedo * (1 - e^{-tau}) * (1 / 4 pi) * integral of L over the sphere. */
/* The tests' lat-long sky map (ENVMAP_W x ENVMAP_H): a gradient down the rows and a hot spot
 * (40) at texel (5, 4). */
enum { ENVMAP_W = 32, ENVMAP_H = 16 };
static float envmap_texel(int x, int y) { return 0.2f + 0.05f * (float)y + (x == 5 && y == 4 ? 40.0f : 0.0f); }

/* Writes the map as an EXR in the test directory; its path in `path`. */
static void write_envmap(char* path, size_t size) {
    float* map = (float*)calloc((size_t)ENVMAP_W * ENVMAP_H * 4, sizeof(float));
    lg_aov_buffer buffer;
    int x, y;
    assert_non_null(map);
    for (y = 0; y < ENVMAP_H; ++y)
        for (x = 0; x < ENVMAP_W; ++x) {
            float* px = &map[((size_t)y * ENVMAP_W + x) * 4];
            px[0] = px[1] = px[2] = envmap_texel(x, y);
            px[3] = 1;
        }
    buffer.aov = LG_AOV_BEAUTY;
    buffer.reserved = 0;
    buffer.data = map;
    buffer.pixel_stride = 4;
    buffer.row_stride = 4 * ENVMAP_W;
    snprintf(path, size, "%s/lg_test_envmap.exr", test_tmp_dir());
    LG_CHECK(lg_image_write(ctx, path, ENVMAP_W, ENVMAP_H, &buffer, 1, NULL));
    free(map);
}

/* ∫ L(w) weight(w) dw over the map (w towards the sky, world axes: row 0 at +Y, u = 0 towards +X,
 * u = 0.25 towards +Z): exact per texel without a weight, else by 16 x 16 points per texel. */
static double envmap_integral(double (*weight)(const double w[3], const void* data), const void* data) {
    const int n = 16;
    double sum = 0;
    int x, y, i, j;
    for (y = 0; y < ENVMAP_H; ++y)
        for (x = 0; x < ENVMAP_W; ++x) {
            double texel = 0;
            if (!weight) {
                texel = (2 * PI / ENVMAP_W) * (cos(PI * y / ENVMAP_H) - cos(PI * (y + 1) / ENVMAP_H));
            } else {
                for (j = 0; j < n; ++j)
                    for (i = 0; i < n; ++i) {
                        const double u = (x + (i + 0.5) / n) / ENVMAP_W, v = (y + (j + 0.5) / n) / ENVMAP_H;
                        const double phi = 2 * PI * u, theta = PI * v;
                        const double w[3] = {cos(phi) * sin(theta), cos(theta), sin(phi) * sin(theta)};
                        texel += weight(w, data) * (2 * PI / ENVMAP_W / n) * (PI / ENVMAP_H / n) * sin(theta);
                    }
            }
            sum += envmap_texel(x, y) * texel;
        }
    return sum;
}

/* Two HG lobes (0.8 forward, -0.6 back, weight 0.3) of light arriving from w and scattered up
 * towards a camera looking down -Z: cos = w . (0, 0, -1). */
static double two_lobe_towards_top_camera(const double w[3], const void* data) {
    (void)data;
    return 0.7 * henyey_greenstein(0.8, -w[2]) + 0.3 * henyey_greenstein(-0.6, -w[2]);
}

static void environment_light_without_shadows(void** state) {
    (void)state;
    lg_volume* slab = make_slab(1, 1);
    lg_camera* camera = make_top_camera();
    lg_params* params = fine_render_params(8);
    lg_params* p = test_params();
    lg_light* sky = NULL;
    lg_scene* scene;
    double single;

    /* Constant radiance 0.8. */
    LG_CHECK(lg_params_set_float(p, "intensity", 0.8));
    LG_CHECK(lg_light_create(ctx, "environment", p, &sky));
    scene = make_scene(slab, sky, 0.5, 0.5, 0);
    render_centre(scene, camera, params, &single, NULL);
    assert_close(single, 0.5 * (1 - exp(-1.0)) * 0.8, 1e-4, "constant environment");
    lg_scene_release(scene);
    lg_light_release(sky);
    lg_params_destroy(p);

    /* A lat-long map with a gradient and a hot spot, importance-sampled with its pdf. */
    {
        char path[512];
        const double integral = envmap_integral(NULL, NULL);
        write_envmap(path, sizeof path);

        p = test_params();
        LG_CHECK(lg_params_set_string(p, "map", path));
        LG_CHECK(lg_params_set_int(p, "samples", 16));
        LG_CHECK(lg_light_create(ctx, "environment", p, &sky));
        lg_params_destroy(p);
        scene = make_scene(slab, sky, 0.5, 0.5, 0);
        render_centre(scene, camera, params, &single, NULL);
        assert_close(single, 0.5 * (1 - exp(-1.0)) * integral / (4 * PI), 0.02, "environment map");
        lg_scene_release(scene);
        lg_light_release(sky);
    }
    lg_params_destroy(params);
    lg_camera_release(camera);
    lg_volume_release(slab);
}

/* The slab lit by `sky` alone, without shadows (T = 1 towards the sky), albedo 0.5 and σ_t 1,
 * under the phase of lobes g1 and g2 (g2's weight w2). */
static lg_scene* make_unshadowed_sky_scene(lg_volume* slab, lg_light* sky, double g1, double g2, double w2) {
    lg_params* p = test_params();
    lg_scene* scene = NULL;
    LG_CHECK(lg_params_set_float3(p, "absorption", 0.5, 0.5, 0.5));
    LG_CHECK(lg_params_set_float3(p, "scattering", 0.5, 0.5, 0.5));
    LG_CHECK(lg_params_set_float(p, "shadow_density_scale", 0));
    LG_CHECK(lg_params_set_float(p, "anisotropy", g1));
    LG_CHECK(lg_params_set_float(p, "anisotropy_back", g2));
    LG_CHECK(lg_params_set_float(p, "anisotropy_back_weight", w2));
    LG_CHECK(lg_scene_create(ctx, slab, &sky, 1, p, &scene));
    lg_params_destroy(p);
    return scene;
}

/* An environment light of `samples` samples: the map at `path`, or without one a constant
 * radiance 0.8. */
static lg_light* make_sky(const char* path, int samples) {
    lg_params* p = test_params();
    lg_light* sky = NULL;
    if (path) LG_CHECK(lg_params_set_string(p, "map", path));
    else LG_CHECK(lg_params_set_float(p, "intensity", 0.8));
    LG_CHECK(lg_params_set_int(p, "samples", samples));
    LG_CHECK(lg_light_create(ctx, "environment", p, &sky));
    lg_params_destroy(p);
    return sky;
}

/* A constant sky seen through a slab without shadows, under a forward phase (g = 0.9): the phase
 * integrates to 1 against it, so single scattering is the isotropic value 0.5 (1 - e^-1) 0.8 in
 * every pixel. The sky's own samples alone (uniform here) meet the phase's lobe by chance and
 * leave the pixels scattered by about half the mean; sampled with the phase as well, by ~7%. */
static void anisotropic_sky_single_scattering_is_smooth(void** state) {
    const double expected = 0.5 * (1 - exp(-1.0)) * 0.8;
    const int side = 8;
    lg_volume* slab = make_slab(1, 1);
    lg_camera* camera = make_top_camera();
    lg_params* params = fine_render_params(16);
    lg_light* sky = make_sky(NULL, 2);
    lg_scene* scene = make_unshadowed_sky_scene(slab, sky, 0.9, 0, 0);
    test_image img = test_image_alloc(16, 16);
    double sum = 0, squares = 0;
    int x, y;
    (void)state;
    test_render(ctx, scene, camera, params, &img);
    for (y = 8 - side / 2; y < 8 + side / 2; ++y)
        for (x = 8 - side / 2; x < 8 + side / 2; ++x) {
            const double v = img.single[((size_t)y * 16 + x) * 3];
            sum += v;
            squares += (v - expected) * (v - expected);
        }
    assert_close(sum / (side * side), expected, 0.02, "mean single scattering of the sky at g = 0.9");
    if (!(sqrt(squares / (side * side)) / expected < 0.15))
        fail_msg("pixels scattered by %.3f of the mean about it", sqrt(squares / (side * side)) / expected);
    test_image_free(&img);
    lg_scene_release(scene);
    lg_light_release(sky);
    lg_params_destroy(params);
    lg_camera_release(camera);
    lg_volume_release(slab);
}

/* The map above, seen through a slab without shadows under a two-lobe phase: single scattering
 * is 0.5 (1 - e^-1) ∫ L p dw, by quadrature of the map; the sky's samples and the phase's
 * (multiple importance sampling) must add up to it whichever draws which direction. */
static void anisotropic_sky_map_single_scattering(void** state) {
    lg_volume* slab = make_slab(1, 1);
    lg_camera* camera = make_top_camera();
    lg_params* params = fine_render_params(16);
    char path[512];
    lg_light* sky;
    lg_scene* scene;
    double single;
    (void)state;
    write_envmap(path, sizeof path);
    sky = make_sky(path, 16);
    scene = make_unshadowed_sky_scene(slab, sky, 0.8, -0.6, 0.3);
    render_centre(scene, camera, params, &single, NULL);
    assert_close(single, 0.5 * (1 - exp(-1.0)) * envmap_integral(two_lobe_towards_top_camera, NULL), 0.02,
                 "sky map under a two-lobe phase");
    lg_scene_release(scene);
    lg_light_release(sky);
    lg_params_destroy(params);
    lg_camera_release(camera);
    lg_volume_release(slab);
}

/* Single scattering at the centre of `volume` under a constant sky (radiance 0.8, 16 samples),
 * seen from above: values[0] through the environment cache, values[1] by exact shadow rays of
 * `shadow_step` voxels and fixed camera steps of at most `exact_step_max`. */
static void sky_cached_and_exact(lg_volume* volume, double absorption, double scattering, double shadow_step,
                                 double exact_step_max, double values[2]) {
    lg_camera* camera = make_top_camera();
    lg_params* p = test_params();
    lg_light* sky = NULL;
    lg_scene* scene;
    int mode;
    LG_CHECK(lg_params_set_float(p, "intensity", 0.8));
    LG_CHECK(lg_params_set_int(p, "samples", 16));
    LG_CHECK(lg_light_create(ctx, "environment", p, &sky));
    lg_params_destroy(p);
    scene = make_scene(volume, sky, absorption, scattering, 1);
    for (mode = 0; mode < 2; ++mode) {
        lg_params* params = test_params();
        LG_CHECK(lg_params_set_int(params, "samples", 16));
        LG_CHECK(lg_params_set_float(params, "shadow_step", shadow_step));
        set_mode(params, mode);
        LG_CHECK(lg_params_set_float(params, "primary_step_max", mode == 0 ? 7.0 : exact_step_max));
        render_centre(scene, camera, params, &values[mode], NULL);
        lg_params_destroy(params);
    }
    lg_scene_release(scene);
    lg_light_release(sky);
    lg_camera_release(camera);
}

/* A constant sky over the shadowed slab seen from above: single scattering through the
 * environment cache against exact shadow rays with many samples (no closed form: the slab is
 * finite), and both against the unshadowed value they must stay below. */
static void shadowed_environment_cache_matches_exact_shadow_rays(void** state) {
    lg_volume* slab = make_slab(1, 1);
    double values[2];
    (void)state;
    /* 1-voxel steps: the exact path's sky rays at every step are costly */
    sky_cached_and_exact(slab, 0.5, 0.5, 1.0, 1.0, values);
    print_message("shadowed sky: cached %.5f, exact %.5f (unshadowed %.5f)\n", values[0], values[1],
                  0.5 * (1 - exp(-1.0)) * 0.8);
    assert_true(values[1] < 0.8 * 0.5 * (1 - exp(-1.0)));
    assert_close(values[0], values[1], 0.01, "cached against exact");
    lg_volume_release(slab);
}

/* A sheet eight voxels thin and 16 times as wide under a constant sky, seen from above: thin
 * smoke, where the sky's light falls steeply across a few voxels. A lattice coarser than the
 * sheet reads it by interpolating towards the unshadowed sky outside (the 32-node cache of
 * 0.5.0 measured +3.8% here, 64 nodes swept +0.6%); the cache must stay within 1% of exact
 * shadow rays. */
static void environment_cache_resolves_a_thin_sheet(void** state) {
    const double h = 1.0 / 16;
    const int n = 128;
    const double origin[3] = {-(n - 1) * h / 2, -(n - 1) * h / 2, 0.5 * h};
    lg_volume* sheet = test_box(ctx, n, n, 8, h, origin, 1.0f);
    double values[2];
    (void)state;
    sky_cached_and_exact(sheet, 0.5, 1.5, 0.5, 0.25, values); /* tau 1 across the sheet */
    print_message("thin sheet under the sky: cached %.5f, exact %.5f\n", values[0], values[1]);
    assert_close(values[0], values[1], 0.01, "cached against exact");
    lg_volume_release(sheet);
}

/* The single-scattering image of `scene` (16x16, from above and aside, so the sky's shadowing
 * varies across it) with environment_cache_samples `directions` (0: auto). */
static test_image render_with_sky_directions(lg_scene* scene, int directions) {
    lg_params* p = test_params();
    lg_params* params = fine_render_params(2);
    lg_camera* camera = NULL;
    test_image img = test_image_alloc(16, 16);
    LG_CHECK(lg_params_set_float3(p, "position", 3, 1, 4));
    LG_CHECK(lg_params_set_float3(p, "look_at", 0, 0, 0.5));
    LG_CHECK(lg_params_set_float(p, "fov", 40));
    LG_CHECK(lg_camera_create(ctx, p, &camera));
    LG_CHECK(lg_params_set_int(params, "environment_cache_samples", directions));
    test_render(ctx, scene, camera, params, &img);
    lg_camera_release(camera);
    lg_params_destroy(params);
    lg_params_destroy(p);
    return img;
}

static int same_single(const test_image* a, const test_image* b) {
    return memcmp(a->single, b->single, 16 * 16 * 3 * sizeof(float)) == 0;
}

/* Under auto (the default) the environment cache gathers as many directions as the sky's share
 * of the light needs: 32 for a sky alone, 16 beside a sun of over twice its fluence (the sky's
 * quadrature error is then that share of the image's), and in between for a sun of about the
 * sky's own fluence (0.8 x 4 pi ~ 10 here). Each count gives its own image, bit for bit. */
static void environment_cache_directions_follow_the_sky_share(void** state) {
    const double suns[3] = {0, 40, 10}; /* sky alone, a strong sun, a sun like the sky */
    const int expected[3] = {32, 16, 0}; /* 0: neither 16 nor 32 */
    lg_volume* slab = make_slab(1, 1);
    int i;
    (void)state;
    for (i = 0; i < 3; ++i) {
        lg_light* lights[2];
        lg_params* p = test_params();
        lg_scene* scene = NULL;
        test_image automatic, sixteen, thirtytwo;
        lights[0] = make_sky(NULL, 2);
        lights[1] = suns[i] > 0 ? make_distant(0.3, 0.2, -1, suns[i]) : NULL;
        LG_CHECK(lg_params_set_float3(p, "absorption", 0.5, 0.5, 0.5));
        LG_CHECK(lg_params_set_float3(p, "scattering", 1.5, 1.5, 1.5));
        LG_CHECK(lg_scene_create(ctx, slab, lights, lights[1] ? 2 : 1, p, &scene));
        automatic = render_with_sky_directions(scene, 0);
        sixteen = render_with_sky_directions(scene, 16);
        thirtytwo = render_with_sky_directions(scene, 32);
        assert_false(same_single(&sixteen, &thirtytwo)); /* the count shows in the image */
        if (expected[i] == 32) assert_true(same_single(&automatic, &thirtytwo));
        else if (expected[i] == 16) assert_true(same_single(&automatic, &sixteen));
        else assert_true(!same_single(&automatic, &sixteen) && !same_single(&automatic, &thirtytwo));
        test_image_free(&automatic);
        test_image_free(&sixteen);
        test_image_free(&thirtytwo);
        lg_scene_release(scene);
        lg_light_release(lights[0]);
        if (lights[1]) lg_light_release(lights[1]);
        lg_params_destroy(p);
    }
    lg_volume_release(slab);
}

/* Scattering colour acts per channel; a zero channel of scattering scatters nothing. */
static void channels_are_independent(void** state) {
    (void)state;
    lg_volume* slab = make_slab(1, 1);
    lg_camera* camera = make_top_camera();
    lg_params* params = fine_render_params(4);
    lg_light* sun = make_distant(0, 0, -1, 1.0);
    lg_params* p = test_params();
    lg_scene* scene = NULL;
    test_image img = test_image_alloc(16, 16);
    LG_CHECK(lg_params_set_float3(p, "absorption", 0.5, 0.5, 1.0));
    LG_CHECK(lg_params_set_float3(p, "scattering", 0.5, 0.0, 1.0));
    LG_CHECK(lg_scene_create(ctx, slab, &sun, 1, p, &scene));
    test_render(ctx, scene, camera, params, &img);
    assert_close(test_centre_mean(img.single, 3, 0, 16, 16, 8), slab_single_scattering(0.5, 1, 1, 1), 0.005, "red");
    assert_true(test_centre_mean(img.single, 3, 1, 16, 16, 8) == 0.0);
    assert_close(test_centre_mean(img.single, 3, 2, 16, 16, 8), slab_single_scattering(0.5, 1, 2, 1), 0.005, "blue");
    test_image_free(&img);
    lg_params_destroy(p);
    lg_scene_release(scene);
    lg_light_release(sun);
    lg_params_destroy(params);
    lg_camera_release(camera);
    lg_volume_release(slab);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(transmittance_of_homogeneous_slab),
        cmocka_unit_test(single_scattering_of_slab_under_distant_light),
        cmocka_unit_test(slab_shadowed_across_empty_space),
        cmocka_unit_test(anisotropic_single_scattering_of_slab),
        cmocka_unit_test(anisotropy_is_validated),
        cmocka_unit_test(point_light_falls_off_with_inverse_square),
        cmocka_unit_test(environment_light_without_shadows),
        cmocka_unit_test(anisotropic_sky_single_scattering_is_smooth),
        cmocka_unit_test(anisotropic_sky_map_single_scattering),
        cmocka_unit_test(shadowed_environment_cache_matches_exact_shadow_rays),
        cmocka_unit_test(environment_cache_resolves_a_thin_sheet),
        cmocka_unit_test(environment_cache_directions_follow_the_sky_share),
        cmocka_unit_test(channels_are_independent),
    };
    return cmocka_run_group_tests(tests, test_context_setup, test_context_teardown);
}
