/* Colour management through the C API: the context's OpenColorIO config and its working space,
 * colours converted into it by lights and scenes, the names a config lists, and every refusal
 * (unreadable or invalid configs, unknown spaces, mixed working spaces, MSG files of another).
 * A small config written by the test defines a working space "Wide" by a known matrix from
 * linear Rec.709, so the expected conversions are exact without any external config. */
#include <pthread.h>

#include "test_util.h"

/* Linear Rec.709 -> Wide. Rows sum to 1 (grey is invariant); green gets a negative red. */
static const double kToWide[3][3] = {{1.2, -0.2, 0.0}, {0.0, 1.0, 0.0}, {0.1, 0.0, 0.9}};

static const char* kWideConfig =
    "ocio_profile_version: 2.1\n"
    "roles:\n"
    "  default: Linear Rec.709\n"
    "  reference: Linear Rec.709\n"
    "  scene_linear: Wide\n"
    "file_rules:\n"
    "  - !<Rule> {name: Default, colorspace: default}\n"
    "displays:\n"
    "  Screen:\n"
    "    - !<View> {name: Raw, colorspace: Raw}\n"
    "colorspaces:\n"
    "  - !<ColorSpace>\n"
    "    name: Linear Rec.709\n"
    "    aliases: [lin_srgb]\n"
    "  - !<ColorSpace>\n"
    "    name: Wide\n"
    "    from_scene_reference: !<MatrixTransform> {matrix: [1.2, -0.2, 0, 0, 0, 1, 0, 0, 0.1, 0, 0.9, 0, 0, 0, 0, 1]}\n"
    "  - !<ColorSpace>\n"
    "    name: Raw\n"
    "    isdata: true\n";

static char* write_file(const char* name, const char* text) {
    static char paths[4][512];
    static int next = 0;
    char* path = paths[next++ % 4];
    FILE* f;
    snprintf(path, 512, "%s/%s", test_tmp_dir(), name);
    f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    return path;
}

static lg_context* context_with(const char* config) {
    lg_context* c = NULL;
    LG_CHECK(lg_context_create(&c));
    LG_CHECK(lg_context_set_threads(c, 2));
    if (config) LG_CHECK(lg_context_set_color_config(c, config));
    return c;
}

static lg_light* sun(lg_context* c, double r, double g, double b, const char* space) {
    lg_params* p = test_params();
    lg_light* light = NULL;
    LG_CHECK(lg_params_set_float3(p, "direction", 0.3, -1, 0.2));
    LG_CHECK(lg_params_set_float3(p, "color", r, g, b));
    LG_CHECK(lg_params_set_float(p, "intensity", 3));
    if (space) LG_CHECK(lg_params_set_string(p, "color_space", space));
    LG_CHECK(lg_light_create(c, "distant", p, &light));
    lg_params_destroy(p);
    return light;
}

/* A 12^3 box of density 2 under `light`, volume colour (r, g, b) in `space` (NULL: working space). */
static lg_scene* box_scene(lg_context* c, lg_light* light, double r, double g, double b, const char* space) {
    const double origin[3] = {-0.55, -0.55, -0.55};
    lg_volume* volume = test_box(c, 12, 12, 12, 0.1, origin, 2.0f);
    lg_params* p = test_params();
    lg_scene* scene = NULL;
    LG_CHECK(lg_params_set_float3(p, "volume_color", r, g, b));
    if (space) LG_CHECK(lg_params_set_string(p, "color_space", space));
    LG_CHECK(lg_scene_create(c, volume, &light, 1, p, &scene));
    lg_params_destroy(p);
    lg_volume_release(volume);
    return scene;
}

static void render_box(lg_context* c, lg_scene* scene, test_image* img) {
    lg_params* p = test_params();
    lg_camera* camera = NULL;
    LG_CHECK(lg_params_set_float3(p, "position", 0, 0, 3));
    LG_CHECK(lg_params_set_float3(p, "look_at", 0, 0, 0));
    LG_CHECK(lg_camera_create(c, p, &camera));
    LG_CHECK(lg_params_set_int(p, "samples", 1));
    lg_params_unset(p, "position");
    lg_params_unset(p, "look_at");
    test_render(c, scene, camera, p, img);
    lg_camera_release(camera);
    lg_params_destroy(p);
}

static void wide(const double in[3], double out[3]) {
    int i;
    for (i = 0; i < 3; ++i) out[i] = kToWide[i][0] * in[0] + kToWide[i][1] * in[1] + kToWide[i][2] * in[2];
}

static void builtin_config_is_linear_rec709(void** state) {
    lg_context* c = context_with(NULL);
    const char *source = NULL, *space = NULL, *name = NULL;
    size_t count = 0;
    (void)state;
    LG_CHECK(lg_context_color_config(c, &source, &space));
    assert_string_equal(source, "built-in");
    assert_string_equal(space, "Linear Rec.709");
    LG_CHECK(lg_color_name_count(c, LG_COLOR_SPACES, NULL, &count));
    assert_int_equal(count, 3);
    LG_CHECK(lg_color_name(c, LG_COLOR_DISPLAYS, NULL, 0, &name));
    assert_string_equal(name, "sRGB");
    LG_CHECK(lg_color_name_count(c, LG_COLOR_VIEWS, "sRGB", &count));
    assert_int_equal(count, 2);
    LG_CHECK(lg_color_name(c, LG_COLOR_VIEWS, NULL, 1, &name));
    assert_string_equal(name, "Raw");
    LG_CHECK(lg_color_name_count(c, LG_COLOR_LOOKS, NULL, &count));
    assert_int_equal(count, 0);
    LG_EXPECT_ERROR(lg_color_name(c, LG_COLOR_SPACES, NULL, 3, &name), LG_ERROR_INVALID_ARGUMENT, "out of range");
    LG_EXPECT_ERROR(lg_color_name_count(c, 7, NULL, &count), LG_ERROR_INVALID_ARGUMENT, "kind is 7");
    LG_EXPECT_ERROR(lg_color_name_count(c, LG_COLOR_VIEWS, "P3", &count), LG_ERROR_INVALID_ARGUMENT,
                    "displays are 'sRGB'");
    LG_EXPECT_ERROR(lg_color_name_count(c, LG_COLOR_SPACES, NULL, NULL), LG_ERROR_INVALID_ARGUMENT, "'count'");
    lg_context_release(c);
}

static void bad_configs_are_refused(void** state) {
    lg_context* c = context_with(NULL);
    const char* space = NULL;
    const char* garbage = write_file("garbage.ocio", "this: [is not, an OCIO config\n");
    const char* linearless = write_file("linearless.ocio",
                                        "ocio_profile_version: 2\nroles:\n  default: raw\n"
                                        "displays:\n  d:\n    - !<View> {name: v, colorspace: raw}\n"
                                        "colorspaces:\n  - !<ColorSpace>\n    name: raw\n");
    (void)state;
    LG_EXPECT_ERROR(lg_context_set_color_config(c, "/nonexistent/config.ocio"), LG_ERROR_IO, "cannot open");
    LG_EXPECT_ERROR(lg_context_set_color_config(c, garbage), LG_ERROR_FORMAT, "is not valid");
    LG_EXPECT_ERROR(lg_context_set_color_config(c, "/dev/zero"), LG_ERROR_IO, "not a regular file");
    LG_EXPECT_ERROR(lg_context_set_color_config(c, test_tmp_dir()), LG_ERROR_IO, "not a regular file");
    LG_EXPECT_ERROR(lg_context_set_color_config(c, linearless), LG_ERROR_INVALID_ARGUMENT, "no scene_linear role");
    LG_EXPECT_ERROR(lg_context_set_color_config(NULL, NULL), LG_ERROR_INVALID_ARGUMENT, "'context'");
    /* A refused config leaves the context as it was. */
    LG_CHECK(lg_context_color_config(c, NULL, &space));
    assert_string_equal(space, "Linear Rec.709");
    lg_context_release(c);
}

static void unknown_colour_spaces_list_the_config_s(void** state) {
    lg_context* c = context_with(write_file("wide.ocio", kWideConfig));
    lg_params* p = test_params();
    lg_light* light = NULL;
    (void)state;
    LG_CHECK(lg_params_set_string(p, "color_space", "ACEScg"));
    LG_EXPECT_ERROR(lg_light_create(c, "distant", p, &light), LG_ERROR_INVALID_ARGUMENT,
                    "its spaces are 'Linear Rec.709', 'Wide', 'Raw'");
    LG_CHECK(lg_params_set_string(p, "color_space", ""));
    LG_CHECK(lg_params_set_string(p, "map_color_space", "Wide"));
    LG_EXPECT_ERROR(lg_light_create(c, "environment", p, &light), LG_ERROR_INVALID_ARGUMENT, "has no 'map'");
    lg_params_destroy(p);
    lg_context_release(c);
}

/* Colours given in linear Rec.709 render under "Wide" exactly as the same scene given in Wide's
 * own values (M c) renders under the built-in config, where nothing is converted. */
static void colours_convert_by_the_config_s_matrix(void** state) {
    const double light[3] = {1.0, 0.5, 0.25}, albedo[3] = {0.6, 0.7, 0.8};
    double lightWide[3], albedoWide[3], peak = 0, worst = 0;
    lg_context* w = context_with(write_file("wide.ocio", kWideConfig));
    lg_context* b = context_with(NULL);
    lg_light *lw = sun(w, light[0], light[1], light[2], "lin_srgb"), *lb;
    lg_scene *sw = box_scene(w, lw, albedo[0], albedo[1], albedo[2], "Linear Rec.709"), *sb;
    test_image iw = test_image_alloc(24, 24), ib = test_image_alloc(24, 24);
    size_t i;
    (void)state;
    wide(light, lightWide);
    wide(albedo, albedoWide);
    lb = sun(b, lightWide[0], lightWide[1], lightWide[2], NULL);
    sb = box_scene(b, lb, albedoWide[0], albedoWide[1], albedoWide[2], NULL);
    render_box(w, sw, &iw);
    render_box(b, sb, &ib);
    for (i = 0; i < (size_t)24 * 24 * 4; ++i) {
        peak = fmax(peak, ib.beauty[i]);
        worst = fmax(worst, fabs(iw.beauty[i] - ib.beauty[i]));
    }
    assert_true(peak > 0.05);
    if (!(worst <= 1e-5 * peak)) fail_msg("Wide render differs by %g (peak %g)", worst, peak);
    test_image_free(&iw);
    test_image_free(&ib);
    lg_scene_release(sw);
    lg_scene_release(sb);
    lg_light_release(lw);
    lg_light_release(lb);
    lg_context_release(w);
    lg_context_release(b);
}

typedef struct {
    int warnings;
    char last[512];
} log_capture;

static void capture(void* user, int32_t level, const char* message) {
    log_capture* log = (log_capture*)user;
    if (level != LG_LOG_WARNING) return;
    ++log->warnings;
    snprintf(log->last, sizeof log->last, "%s", message);
}

/* Green in linear Rec.709 has a negative red in Wide, red a component above 1: the volume colour
 * (an albedo, at most 1) is clamped into [0, 1], with a warning naming it. */
static void out_of_gamut_volume_colours_are_clamped_with_a_warning(void** state) {
    lg_context* c = context_with(write_file("wide.ocio", kWideConfig));
    log_capture log = {0, ""};
    lg_light* light;
    lg_scene* scene;
    (void)state;
    LG_CHECK(lg_context_set_log_callback(c, capture, &log, LG_LOG_WARNING));
    light = sun(c, 1, 1, 1, NULL);
    scene = box_scene(c, light, 1, 1, 1, "lin_srgb");
    assert_int_equal(log.warnings, 0); /* grey is grey in any space */
    lg_scene_release(scene);
    scene = box_scene(c, light, 0.0, 1.0, 0.0, "lin_srgb");
    assert_int_equal(log.warnings, 1);
    assert_non_null(strstr(log.last, "'volume_color'"));
    assert_non_null(strstr(log.last, "clamped"));
    lg_scene_release(scene);
    lg_light_release(light);
    lg_context_release(c);
}

static void scenes_refuse_lights_of_another_working_space(void** state) {
    lg_context* c = context_with(NULL);
    lg_light* light = sun(c, 1, 1, 1, NULL);
    const double origin[3] = {0, 0, 0};
    lg_volume* volume = test_box(c, 4, 4, 4, 0.1, origin, 1.0f);
    lg_scene* scene = NULL;
    (void)state;
    LG_CHECK(lg_context_set_color_config(c, write_file("wide.ocio", kWideConfig)));
    LG_EXPECT_ERROR(lg_scene_create(c, volume, &light, 1, NULL, &scene), LG_ERROR_INVALID_ARGUMENT,
                    "made in working space 'Linear Rec.709', the scene is in 'Wide'");
    LG_CHECK(lg_context_set_color_config(c, NULL)); /* back to the built-in config */
    LG_CHECK(lg_scene_create(c, volume, &light, 1, NULL, &scene));
    lg_scene_release(scene);
    lg_volume_release(volume);
    lg_light_release(light);
    lg_context_release(c);
}

static lg_msg* small_bake(lg_context* c, lg_scene* scene) {
    lg_params* p = test_params();
    lg_graph* graph = NULL;
    lg_msg* msg = NULL;
    LG_CHECK(lg_params_set_int(p, "iterations", 1));
    LG_CHECK(lg_params_set_int(p, "points", 64));
    LG_CHECK(lg_graph_create(c, scene, p, &graph));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_int(p, "probes", 64));
    LG_CHECK(lg_msg_bake(c, graph, scene, p, &msg));
    lg_params_destroy(p);
    lg_graph_release(graph);
    return msg;
}

static void msg_files_record_their_working_space(void** state) {
    lg_context* w = context_with(write_file("wide.ocio", kWideConfig));
    lg_context* b = context_with(NULL);
    lg_light *lw = sun(w, 1, 1, 1, NULL), *lb = sun(b, 1, 1, 1, NULL);
    lg_scene *sw = box_scene(w, lw, 1, 1, 1, NULL), *sb = box_scene(b, lb, 1, 1, 1, NULL);
    lg_msg *msg = small_bake(w, sw), *back = NULL;
    char path[512];
    (void)state;
    snprintf(path, sizeof path, "%s/wide_ms.vdb", test_tmp_dir());
    LG_CHECK(lg_msg_write(msg, path));
    LG_CHECK(lg_msg_read(w, sw, path, &back));
    lg_msg_release(back);
    LG_EXPECT_ERROR(lg_msg_read(b, sb, path, &back), LG_ERROR_INVALID_ARGUMENT,
                    "working space 'Wide', the scene renders in 'Linear Rec.709'");
    lg_msg_release(msg);
    lg_scene_release(sw);
    lg_scene_release(sb);
    lg_light_release(lw);
    lg_light_release(lb);
    lg_context_release(w);
    lg_context_release(b);
}

typedef struct {
    lg_context* context;
    int failures;
} light_maker;

static void* make_lights(void* arg) {
    light_maker* m = (light_maker*)arg;
    int i;
    for (i = 0; i < 20; ++i) {
        lg_light* light = NULL;
        const char* space = NULL;
        size_t count = 0;
        lg_params* p = NULL;
        if (lg_params_create(&p) != LG_OK) ++m->failures;
        if (lg_params_set_string(p, "color_space", "lin_srgb") != LG_OK) ++m->failures;
        if (lg_light_create(m->context, "distant", p, &light) != LG_OK) ++m->failures;
        if (lg_context_color_config(m->context, NULL, &space) != LG_OK || space == NULL) ++m->failures;
        if (lg_color_name_count(m->context, LG_COLOR_SPACES, NULL, &count) != LG_OK || count < 3) ++m->failures;
        lg_light_release(light);
        lg_params_destroy(p);
    }
    return NULL;
}

/* Lights made and names read on several threads while another switches the config: every call
 * sees one whole config (the names handed out stay valid), none fails. */
static void the_config_may_change_while_other_threads_use_it(void** state) {
    lg_context* c = context_with(NULL);
    const char* wideConfig = write_file("wide_threads.ocio", kWideConfig);
    pthread_t threads[3];
    light_maker makers[3];
    int i;
    (void)state;
    for (i = 0; i < 3; ++i) {
        makers[i].context = c;
        makers[i].failures = 0;
        assert_int_equal(pthread_create(&threads[i], NULL, make_lights, &makers[i]), 0);
    }
    for (i = 0; i < 6; ++i) LG_CHECK(lg_context_set_color_config(c, i % 2 ? NULL : wideConfig));
    for (i = 0; i < 3; ++i) {
        pthread_join(threads[i], NULL);
        assert_int_equal(makers[i].failures, 0);
    }
    lg_context_release(c);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(builtin_config_is_linear_rec709),
        cmocka_unit_test(bad_configs_are_refused),
        cmocka_unit_test(unknown_colour_spaces_list_the_config_s),
        cmocka_unit_test(colours_convert_by_the_config_s_matrix),
        cmocka_unit_test(out_of_gamut_volume_colours_are_clamped_with_a_warning),
        cmocka_unit_test(scenes_refuse_lights_of_another_working_space),
        cmocka_unit_test(msg_files_record_their_working_space),
        cmocka_unit_test(the_config_may_change_while_other_threads_use_it),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
