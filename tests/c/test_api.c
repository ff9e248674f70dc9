/* The API's plumbing: version, status strings, per-thread errors, contexts, the parameter
 * dictionary and the queryable registry. */
#include "test_util.h"

static void version_matches_header(void** state) {
    char expected[32];
    (void)state;
    assert_int_equal(lg_version(), LG_VERSION_NUMBER);
    snprintf(expected, sizeof expected, "%d.%d.%d", LG_VERSION_MAJOR, LG_VERSION_MINOR, LG_VERSION_PATCH);
    assert_string_equal(lg_version_string(), expected);
}

static void status_strings_are_distinct(void** state) {
    lg_status s, t;
    (void)state;
    assert_string_equal(lg_status_string(LG_OK), "LG_OK");
    assert_string_equal(lg_status_string(LG_ERROR_CANCELLED), "LG_ERROR_CANCELLED");
    assert_string_equal(lg_status_string(12345), "LG_ERROR_UNKNOWN");
    for (s = LG_OK; s <= LG_ERROR_INTERNAL; ++s)
        for (t = s + 1; t <= LG_ERROR_INTERNAL; ++t) assert_true(strcmp(lg_status_string(s), lg_status_string(t)) != 0);
}

static void last_error_is_set_and_cleared(void** state) {
    lg_context* ctx = NULL;
    (void)state;
    assert_int_equal(lg_context_create(NULL), LG_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(lg_last_error(), "lg_context_create"));
    LG_CHECK(lg_context_create(&ctx));
    assert_string_equal(lg_last_error(), "");
    LG_EXPECT_ERROR(lg_context_set_threads(ctx, -1), LG_ERROR_INVALID_ARGUMENT, "threads");
    LG_CHECK(lg_context_set_threads(ctx, 1));
    LG_EXPECT_ERROR(lg_context_set_log_callback(ctx, NULL, NULL, 9), LG_ERROR_INVALID_ARGUMENT, "min_level");
    LG_CHECK(lg_context_retain(ctx));
    LG_CHECK(lg_context_release(ctx));
    LG_CHECK(lg_context_release(ctx));
    /* Releasing NULL is a no-op for every handle type. */
    LG_CHECK(lg_context_release(NULL));
    LG_CHECK(lg_volume_release(NULL));
    LG_CHECK(lg_light_release(NULL));
    LG_CHECK(lg_scene_release(NULL));
    LG_CHECK(lg_camera_release(NULL));
    LG_CHECK(lg_params_destroy(NULL));
    LG_CHECK(lg_vdb_info_release(NULL));
    assert_int_equal(lg_volume_retain(NULL), LG_ERROR_INVALID_ARGUMENT);
}

static void params_check_names_and_types(void** state) {
    lg_params* p = test_params();
    (void)state;
    LG_EXPECT_ERROR(lg_params_set_float(p, "densty_scale", 1), LG_ERROR_INVALID_ARGUMENT, "did you mean 'density_scale'");
    LG_EXPECT_ERROR(lg_params_set_float(p, "zzzzzzzzzz", 1), LG_ERROR_INVALID_ARGUMENT, "unknown parameter 'zzzzzzzzzz'");
    LG_EXPECT_ERROR(lg_params_set_float(p, "density_scale", NAN), LG_ERROR_INVALID_ARGUMENT, "finite");
    LG_EXPECT_ERROR(lg_params_set_float(p, "density_scale", INFINITY), LG_ERROR_INVALID_ARGUMENT, "finite");
    LG_EXPECT_ERROR(lg_params_set_float3(p, "absorption", 1, NAN, 1), LG_ERROR_INVALID_ARGUMENT, "component 1");
    LG_EXPECT_ERROR(lg_params_set_string(p, "density_scale", "x"), LG_ERROR_INVALID_ARGUMENT, "is a float");
    LG_EXPECT_ERROR(lg_params_set_float(p, "samples", 2.5), LG_ERROR_INVALID_ARGUMENT, "is an int");
    LG_EXPECT_ERROR(lg_params_set_float(p, "absorption", 1), LG_ERROR_INVALID_ARGUMENT, "float3");
    LG_EXPECT_ERROR(lg_params_set_string(p, "map", NULL), LG_ERROR_INVALID_ARGUMENT, "'value' is NULL");
    LG_EXPECT_ERROR(lg_params_set_int(NULL, "samples", 1), LG_ERROR_INVALID_ARGUMENT, "'params' is NULL");
    LG_CHECK(lg_params_set_int(p, "density_scale", 2)); /* an int is a valid float */
    LG_CHECK(lg_params_unset(p, "density_scale"));
    LG_CHECK(lg_params_unset(p, "density_scale"));
    lg_params_destroy(p);
}

static void ranges_are_checked_by_the_receiver(void** state) {
    lg_context* ctx = NULL;
    lg_params* p = test_params();
    lg_volume* volume = NULL;
    lg_scene* scene = NULL;
    float one = 1;
    double origin[3] = {0, 0, 0};
    (void)state;
    LG_CHECK(lg_context_create(&ctx));
    LG_CHECK(lg_volume_create_dense(ctx, &one, NULL, 1, 1, 1, 1, origin, &volume));
    LG_CHECK(lg_params_set_float3(p, "absorption", -0.1, 0, 0));
    LG_EXPECT_ERROR(lg_scene_create(ctx, volume, NULL, 0, p, &scene), LG_ERROR_INVALID_ARGUMENT, "'absorption'");
    assert_non_null(strstr(lg_last_error(), "-0.1"));
    assert_non_null(strstr(lg_last_error(), "range"));
    LG_CHECK(lg_params_unset(p, "absorption"));
    LG_CHECK(lg_params_set_float3(p, "volume_color", 1.5, 1, 1));
    LG_EXPECT_ERROR(lg_scene_create(ctx, volume, NULL, 0, p, &scene), LG_ERROR_INVALID_ARGUMENT, "volume_color");
    LG_CHECK(lg_params_unset(p, "volume_color"));
    LG_CHECK(lg_params_set_float(p, "density_max", 0));
    LG_EXPECT_ERROR(lg_scene_create(ctx, volume, NULL, 0, p, &scene), LG_ERROR_INVALID_ARGUMENT, "(0,");
    LG_CHECK(lg_params_unset(p, "density_max"));
    /* A parameter of another object is refused, naming its owner. */
    LG_CHECK(lg_params_set_int(p, "samples", 4));
    LG_EXPECT_ERROR(lg_scene_create(ctx, volume, NULL, 0, p, &scene), LG_ERROR_INVALID_ARGUMENT, "light, render");
    LG_CHECK(lg_params_unset(p, "samples"));
    /* Colour ramps: malformed or unsorted entries are errors, not undefined behaviour. */
    LG_CHECK(lg_params_set_string(p, "emission_ramp", "0:1,0,0 0.5:1,1"));
    LG_EXPECT_ERROR(lg_scene_create(ctx, volume, NULL, 0, p, &scene), LG_ERROR_INVALID_ARGUMENT, "three colour");
    LG_CHECK(lg_params_set_string(p, "emission_ramp", "0:1,0,0 0.7:1,1,1 0.5:0,0,0"));
    LG_EXPECT_ERROR(lg_scene_create(ctx, volume, NULL, 0, p, &scene), LG_ERROR_INVALID_ARGUMENT, "increase");
    LG_CHECK(lg_params_set_string(p, "emission_ramp", ""));
    LG_EXPECT_ERROR(lg_scene_create(ctx, volume, NULL, 0, p, &scene), LG_ERROR_INVALID_ARGUMENT, "empty");
    LG_CHECK(lg_params_set_string(p, "emission_ramp", "0:0,0,0 1:1,1,1"));
    LG_CHECK(lg_params_set_float(p, "emission_temperature_min", 2));
    LG_EXPECT_ERROR(lg_scene_create(ctx, volume, NULL, 0, p, &scene), LG_ERROR_INVALID_ARGUMENT,
                    "emission_temperature_max");
    LG_CHECK(lg_params_unset(p, "emission_temperature_min"));
    LG_CHECK(lg_scene_create(ctx, volume, NULL, 0, p, &scene));
    lg_scene_release(scene);
    {
        lg_light* lights[1] = {NULL};
        LG_EXPECT_ERROR(lg_scene_create(ctx, volume, lights, 1, NULL, &scene), LG_ERROR_INVALID_ARGUMENT, "lights[0]");
        LG_EXPECT_ERROR(lg_scene_create(ctx, NULL, NULL, 0, NULL, &scene), LG_ERROR_INVALID_ARGUMENT, "'volume'");
    }
    lg_params_destroy(p);
    lg_volume_release(volume);
    lg_context_release(ctx);
}

static void lights_and_cameras_validate(void** state) {
    lg_context* ctx = NULL;
    lg_params* p = test_params();
    lg_light* light = NULL;
    lg_camera* camera = NULL;
    (void)state;
    LG_CHECK(lg_context_create(&ctx));
    LG_EXPECT_ERROR(lg_light_create(ctx, "spot", NULL, &light), LG_ERROR_INVALID_ARGUMENT, "'spot'");
    LG_CHECK(lg_params_set_float3(p, "direction", 0, 0, 0));
    LG_EXPECT_ERROR(lg_light_create(ctx, "distant", p, &light), LG_ERROR_INVALID_ARGUMENT, "non-zero");
    LG_EXPECT_ERROR(lg_light_create(ctx, "point", p, &light), LG_ERROR_INVALID_ARGUMENT, "does not apply to a point light");
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_string(p, "map", "/nonexistent/sky.exr"));
    LG_EXPECT_ERROR(lg_light_create(ctx, "environment", p, &light), LG_ERROR_IO, "sky.exr");
    {
        /* Regression: OpenImageIO reads a .vdb as a 3-D image; reading it as a map overran the
         * pixel buffer (heap corruption, abort). It is now refused as a volume. */
        char vdb[1024];
        const char* dir = getenv("LG_TEST_DATA");
        FILE* f;
        snprintf(vdb, sizeof vdb, "%s/plume_f050.vdb", dir ? dir : ".");
        if ((f = fopen(vdb, "rb")) != NULL) {
            fclose(f);
            LG_CHECK(lg_params_set_string(p, "map", vdb));
            LG_EXPECT_ERROR(lg_light_create(ctx, "environment", p, &light), LG_ERROR_FORMAT, "is a volume");
        }
    }
    LG_CHECK(lg_params_set_int(p, "samples", 0));
    LG_CHECK(lg_params_set_string(p, "map", ""));
    LG_EXPECT_ERROR(lg_light_create(ctx, "environment", p, &light), LG_ERROR_INVALID_ARGUMENT, "'samples'");
    lg_params_destroy(p);

    p = test_params();
    LG_CHECK(lg_params_set_float3(p, "look_at", 0, 0, 0));
    LG_EXPECT_ERROR(lg_camera_create(ctx, p, &camera), LG_ERROR_INVALID_ARGUMENT, "equals 'position'");
    LG_CHECK(lg_params_set_float3(p, "position", 0, 5, 0));
    LG_EXPECT_ERROR(lg_camera_create(ctx, p, &camera), LG_ERROR_INVALID_ARGUMENT, "parallel");
    LG_CHECK(lg_params_set_float3(p, "up", 0, 0, 1));
    LG_CHECK(lg_camera_create(ctx, p, &camera));
    lg_camera_release(camera);
    LG_CHECK(lg_params_set_float3(p, "rotation", 10, 0, 0));
    LG_EXPECT_ERROR(lg_camera_create(ctx, p, &camera), LG_ERROR_INVALID_ARGUMENT, "not both");
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float(p, "fov", 30));
    LG_CHECK(lg_params_set_float(p, "focal_length", 35));
    LG_EXPECT_ERROR(lg_camera_create(ctx, p, &camera), LG_ERROR_INVALID_ARGUMENT, "'fov' or 'focal_length'");
    LG_CHECK(lg_params_unset(p, "focal_length"));
    LG_CHECK(lg_params_set_float(p, "fov", 180));
    LG_EXPECT_ERROR(lg_camera_create(ctx, p, &camera), LG_ERROR_INVALID_ARGUMENT, "'fov'");
    lg_params_destroy(p);
    lg_context_release(ctx);
}

static void registry_is_queryable(void** state) {
    size_t count = 0, i, j;
    int saw_density_scale = 0;
    (void)state;
    LG_CHECK(lg_param_count(&count));
    assert_true(count > 20);
    for (i = 0; i < count; ++i) {
        const char *scope, *name, *doc, *def_string;
        lg_param_type type;
        double lo, hi, def[3];
        LG_CHECK(lg_param_describe(i, &scope, &name, &type, &doc));
        LG_CHECK(lg_param_bounds(i, &lo, &hi));
        LG_CHECK(lg_param_default(i, def, &def_string));
        assert_true(strlen(name) > 0 && strlen(doc) > 10);
        assert_true(type >= LG_PARAM_INT && type <= LG_PARAM_STRING);
        if (type != LG_PARAM_STRING) {
            int k, n = type == LG_PARAM_FLOAT3 ? 3 : 1;
            assert_true(lo <= hi);
            for (k = 0; k < n; ++k) assert_true(def[k] >= lo && def[k] <= hi); /* defaults are valid */
        }
        for (j = 0; j < i; ++j) { /* unique within a scope; one type per name across scopes */
            const char *scope2, *name2;
            lg_param_type type2;
            LG_CHECK(lg_param_describe(j, &scope2, &name2, &type2, NULL));
            if (strcmp(name, name2) == 0) {
                assert_true(strcmp(scope, scope2) != 0);
                assert_int_equal(type, type2);
            }
        }
        if (strcmp(scope, LG_SCOPE_SHADING) == 0 && strcmp(name, "density_scale") == 0) {
            saw_density_scale = 1;
            assert_int_equal(type, LG_PARAM_FLOAT);
            assert_true(def[0] == 1.0);
        }
    }
    assert_true(saw_density_scale);
    LG_EXPECT_ERROR(lg_param_describe(count, NULL, NULL, NULL, NULL), LG_ERROR_INVALID_ARGUMENT, "out of range");
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(version_matches_header),
        cmocka_unit_test(status_strings_are_distinct),
        cmocka_unit_test(last_error_is_set_and_cleared),
        cmocka_unit_test(params_check_names_and_types),
        cmocka_unit_test(ranges_are_checked_by_the_receiver),
        cmocka_unit_test(lights_and_cameras_validate),
        cmocka_unit_test(registry_is_queryable),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
