/* Volumes: opening OpenVDB files (real Mantaflow data and generated fixtures), dense and
 * procedural construction, queries, and every way a file can be wrong. */
#define LG_TEST_SHARED_CONTEXT
#include <sys/resource.h>

#include "test_util.h"


static const char* fixture(const char* name) {
    static char path[1024];
    const char* dir = getenv("LG_FIXTURES");
    snprintf(path, sizeof path, "%s/%s", dir ? dir : ".", name);
    return path;
}

static const char* shared_file(const char* name) {
    static char path[1024];
    snprintf(path, sizeof path, "%s/%s", test_data_dir(), name);
    return path;
}

static int have_shared_data(void) {
    FILE* f = fopen(shared_file("plume_f050.vdb"), "rb");
    if (!f) return 0;
    fclose(f);
    return 1;
}

static void opens_mantaflow_plume(void** state) {
    lg_volume* volume = NULL;
    uint64_t voxels = 0;
    double h = 0, lo[3], hi[3];
    int32_t emits = -1;
    (void)state;
    if (!have_shared_data()) skip();
    LG_CHECK(lg_volume_open(ctx, shared_file("plume_f050.vdb"), NULL, &volume));
    LG_CHECK(lg_volume_active_voxels(volume, &voxels));
    LG_CHECK(lg_volume_voxel_size(volume, &h));
    LG_CHECK(lg_volume_bounds(volume, lo, hi));
    LG_CHECK(lg_volume_has_emission(volume, &emits));
    assert_int_equal(voxels, 100555); /* as documented in shared/data/README.md */
    assert_true(fabs(h - 0.03125) < 1e-9);
    assert_int_equal(emits, 1); /* its temperature grid is the default emission grid */
    /* The 2 x 2 x 3 domain [0, 2] x [0, 2] x [0, 3] (+Z up) holds the plume: the README's active
     * index box [2, 1, 3] -> [61, 62, 94] at voxel size 1/32. */
    assert_true(fabs(lo[0] - 2 * h) < 1e-9 && fabs(lo[1] - 1 * h) < 1e-9 && fabs(lo[2] - 3 * h) < 1e-9);
    assert_true(fabs(hi[0] - 61 * h) < 1e-9 && fabs(hi[1] - 62 * h) < 1e-9 && fabs(hi[2] - 94 * h) < 1e-9);
    assert_true(hi[2] - lo[2] > 1.0);
    lg_volume_release(volume);
}

static void selects_the_emission_grid_by_name(void** state) {
    lg_params* p;
    lg_volume* volume = NULL;
    int32_t emits = 0;
    (void)state;
    if (!have_shared_data()) skip();
    p = test_params();
    LG_CHECK(lg_params_set_string(p, "emission_grid", "flame"));
    LG_CHECK(lg_volume_open(ctx, shared_file("fire_f040.vdb"), p, &volume));
    LG_CHECK(lg_volume_has_emission(volume, &emits));
    assert_int_equal(emits, 1);
    lg_volume_release(volume);

    /* The plume's flame grid is empty: a volume without emission, not an error. */
    LG_CHECK(lg_volume_open(ctx, shared_file("plume_f050.vdb"), p, &volume));
    LG_CHECK(lg_volume_has_emission(volume, &emits));
    assert_int_equal(emits, 0);
    lg_volume_release(volume);

    /* An explicitly named grid must exist... */
    LG_CHECK(lg_params_set_string(p, "emission_grid", "smoke_heat"));
    LG_EXPECT_ERROR(lg_volume_open(ctx, shared_file("fire_f040.vdb"), p, &volume), LG_ERROR_NOT_FOUND, "smoke_heat");
    /* ...and "" disables emission. */
    LG_CHECK(lg_params_set_string(p, "emission_grid", ""));
    LG_CHECK(lg_volume_open(ctx, shared_file("fire_f040.vdb"), p, &volume));
    LG_CHECK(lg_volume_has_emission(volume, &emits));
    assert_int_equal(emits, 0);
    lg_volume_release(volume);
    lg_params_destroy(p);
}

static void inspects_a_file(void** state) {
    lg_vdb_info* info = NULL;
    size_t count = 0, i;
    int found_velocity = 0, found_density = 0;
    (void)state;
    if (!have_shared_data()) skip();
    LG_CHECK(lg_vdb_inspect(ctx, shared_file("fire_f040.vdb"), &info));
    LG_CHECK(lg_vdb_info_grid_count(info, &count));
    assert_true(count >= 4);
    for (i = 0; i < count; ++i) {
        const char *name, *type;
        uint64_t voxels;
        double h, lo[3], hi[3], vmin, vmax;
        LG_CHECK(lg_vdb_info_grid(info, i, &name, &type, &voxels, &h, lo, hi, &vmin, &vmax));
        if (strcmp(name, "density") == 0) {
            found_density = 1;
            assert_string_equal(type, "float");
            assert_int_equal(voxels, 106957);
            assert_true(vmin >= 0 && vmax > 0.9 && vmax <= 1.0);
        }
        if (strcmp(name, "velocity") == 0) {
            found_velocity = 1;
            assert_string_equal(type, "vec3s");
        }
    }
    assert_true(found_density && found_velocity);
    LG_EXPECT_ERROR(lg_vdb_info_grid(info, count, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL),
                    LG_ERROR_INVALID_ARGUMENT, "out of range");
    lg_vdb_info_release(info);
}

static void refuses_bad_files(void** state) {
    lg_volume* volume = NULL;
    lg_params* p = test_params();
    (void)state;
    LG_EXPECT_ERROR(lg_volume_open(ctx, "/nonexistent/cloud.vdb", NULL, &volume), LG_ERROR_IO, "/nonexistent/cloud.vdb");
    LG_EXPECT_ERROR(lg_volume_open(ctx, fixture("not_a_vdb.vdb"), NULL, &volume), LG_ERROR_FORMAT, "not_a_vdb.vdb");
    LG_EXPECT_ERROR(lg_volume_open(ctx, fixture("truncated.vdb"), NULL, &volume), LG_ERROR_FORMAT, "truncated.vdb");
    LG_EXPECT_ERROR(lg_volume_open(ctx, fixture("nonuniform.vdb"), NULL, &volume), LG_ERROR_UNSUPPORTED, "non-uniform");
    LG_EXPECT_ERROR(lg_volume_open(ctx, fixture("nan.vdb"), NULL, &volume), LG_ERROR_FORMAT, "non-finite");
    LG_EXPECT_ERROR(lg_volume_open(ctx, fixture("vec3_density.vdb"), NULL, &volume), LG_ERROR_UNSUPPORTED, "vec3s");
    LG_CHECK(lg_params_set_string(p, "density_grid", "smoke"));
    LG_EXPECT_ERROR(lg_volume_open(ctx, fixture("ball_heat.vdb"), p, &volume), LG_ERROR_NOT_FOUND, "'smoke'");
    /* The message lists the grids that are there. */
    assert_non_null(strstr(lg_last_error(), "heat"));
    LG_CHECK(lg_params_set_float(p, "density_scale", 2));
    LG_EXPECT_ERROR(lg_volume_open(ctx, fixture("ball_heat.vdb"), p, &volume), LG_ERROR_INVALID_ARGUMENT,
                    "does not apply to volume");
    lg_params_destroy(p);
    LG_EXPECT_ERROR(lg_volume_open(ctx, NULL, NULL, &volume), LG_ERROR_INVALID_ARGUMENT, "'path' is NULL");
    LG_EXPECT_ERROR(lg_volume_open(NULL, fixture("ball_heat.vdb"), NULL, &volume), LG_ERROR_INVALID_ARGUMENT, "context");
    LG_EXPECT_ERROR(lg_volume_open(ctx, fixture("ball_heat.vdb"), NULL, NULL), LG_ERROR_INVALID_ARGUMENT, "'out'");
    if (have_shared_data()) {
        p = test_params();
        LG_CHECK(lg_params_set_string(p, "density_grid", "velocity"));
        LG_EXPECT_ERROR(lg_volume_open(ctx, shared_file("plume_f050.vdb"), p, &volume), LG_ERROR_UNSUPPORTED,
                        "float grid is required");
        lg_params_destroy(p);
    }
}

static void opens_a_fixture_with_a_named_emission_grid(void** state) {
    lg_volume* volume = NULL;
    lg_params* p = test_params();
    int32_t emits = 0;
    uint64_t voxels = 0;
    (void)state;
    LG_CHECK(lg_volume_open(ctx, fixture("ball_heat.vdb"), NULL, &volume)); /* no "temperature": fine */
    LG_CHECK(lg_volume_has_emission(volume, &emits));
    assert_int_equal(emits, 0);
    LG_CHECK(lg_volume_active_voxels(volume, &voxels));
    assert_true(voxels > 200 && voxels < 9 * 9 * 9);
    lg_volume_release(volume);
    LG_CHECK(lg_params_set_string(p, "emission_grid", "heat"));
    LG_CHECK(lg_volume_open(ctx, fixture("ball_heat.vdb"), p, &volume));
    LG_CHECK(lg_volume_has_emission(volume, &emits));
    assert_int_equal(emits, 1);
    lg_volume_release(volume);
    lg_params_destroy(p);
}

static void dense_volume_layout_and_bounds(void** state) {
    /* 4 x 3 x 2 voxels, only voxel (3, 0, 1) set: x fastest, so index 3 + 4 * (0 + 3 * 1) = 15. */
    float data[24] = {0};
    double origin[3] = {1.0, 2.0, 3.0}, lo[3], hi[3];
    lg_volume* volume = NULL;
    uint64_t voxels = 0;
    (void)state;
    data[15] = 0.5f;
    LG_CHECK(lg_volume_create_dense(ctx, data, NULL, 4, 3, 2, 0.5, origin, &volume));
    LG_CHECK(lg_volume_active_voxels(volume, &voxels));
    LG_CHECK(lg_volume_bounds(volume, lo, hi));
    assert_int_equal(voxels, 1);
    assert_true(fabs(lo[0] - 2.5) < 1e-12 && fabs(lo[1] - 2.0) < 1e-12 && fabs(lo[2] - 3.5) < 1e-12);
    assert_true(fabs(hi[0] - 2.5) < 1e-12 && fabs(hi[1] - 2.0) < 1e-12 && fabs(hi[2] - 3.5) < 1e-12);
    lg_volume_release(volume);
}

static void dense_volume_refuses_bad_input(void** state) {
    float data[8] = {1, 1, 1, 1, 1, 1, 1, 1};
    double origin[3] = {0, 0, 0};
    lg_volume* volume = NULL;
    (void)state;
    LG_EXPECT_ERROR(lg_volume_create_dense(ctx, data, NULL, 0, 2, 2, 1, origin, &volume), LG_ERROR_INVALID_ARGUMENT, "nx");
    LG_EXPECT_ERROR(lg_volume_create_dense(ctx, data, NULL, 2, -1, 2, 1, origin, &volume), LG_ERROR_INVALID_ARGUMENT, "ny");
    LG_EXPECT_ERROR(lg_volume_create_dense(ctx, data, NULL, 65536, 65536, 65536, 1, origin, &volume),
                    LG_ERROR_INVALID_ARGUMENT, "too large");
    LG_EXPECT_ERROR(lg_volume_create_dense(ctx, data, NULL, 2, 2, 2, 0, origin, &volume), LG_ERROR_INVALID_ARGUMENT,
                    "voxel_size");
    LG_EXPECT_ERROR(lg_volume_create_dense(ctx, data, NULL, 2, 2, 2, NAN, origin, &volume), LG_ERROR_INVALID_ARGUMENT,
                    "voxel_size");
    LG_EXPECT_ERROR(lg_volume_create_dense(ctx, NULL, NULL, 2, 2, 2, 1, origin, &volume), LG_ERROR_INVALID_ARGUMENT,
                    "density");
    data[5] = NAN;
    LG_EXPECT_ERROR(lg_volume_create_dense(ctx, data, NULL, 2, 2, 2, 1, origin, &volume), LG_ERROR_INVALID_ARGUMENT,
                    "(1, 0, 1)");
    data[5] = INFINITY;
    LG_EXPECT_ERROR(lg_volume_create_dense(ctx, data, NULL, 2, 2, 2, 1, origin, &volume), LG_ERROR_INVALID_ARGUMENT,
                    "not finite");
}

static void empty_volume_renders_transparent(void** state) {
    float data[8] = {0};
    double origin[3] = {0, 0, 0};
    lg_volume* volume = NULL;
    lg_scene* scene = NULL;
    lg_camera* camera = NULL;
    test_image img = test_image_alloc(4, 4);
    int i;
    (void)state;
    LG_CHECK(lg_volume_create_dense(ctx, data, NULL, 2, 2, 2, 1, origin, &volume));
    LG_CHECK(lg_scene_create(ctx, volume, NULL, 0, NULL, &scene));
    LG_CHECK(lg_camera_create(ctx, NULL, &camera));
    test_render(ctx, scene, camera, NULL, &img);
    for (i = 0; i < 16 * 4; ++i) assert_true(img.beauty[i] == 0.0f);
    test_image_free(&img);
    lg_camera_release(camera);
    lg_scene_release(scene);
    lg_volume_release(volume);
}

static void procedural_cloud_is_deterministic(void** state) {
    lg_params* p = test_params();
    lg_volume *a = NULL, *b = NULL, *c = NULL;
    uint64_t va, vb, vc;
    double lo[3], hi[3];
    (void)state;
    LG_CHECK(lg_params_set_int(p, "resolution", 32));
    LG_CHECK(lg_volume_create_procedural(ctx, "cloud", p, &a));
    LG_CHECK(lg_volume_create_procedural(ctx, "cloud", p, &b));
    LG_CHECK(lg_params_set_int(p, "seed", 7));
    LG_CHECK(lg_volume_create_procedural(ctx, "cloud", p, &c));
    LG_CHECK(lg_volume_active_voxels(a, &va));
    LG_CHECK(lg_volume_active_voxels(b, &vb));
    LG_CHECK(lg_volume_active_voxels(c, &vc));
    assert_int_equal(va, vb);
    assert_true(va != vc);
    assert_true(va > 1000 && va < 32 * 32 * 32);
    LG_CHECK(lg_volume_bounds(a, lo, hi));
    assert_true(lo[0] > -1 && hi[0] < 1 && lo[1] > -1 && hi[1] < 1);
    {   /* Written to a VDB file and opened again: the same volume. */
        char path[1024];
        lg_volume* reread = NULL;
        uint64_t vr;
        double lo2[3], hi2[3];
        snprintf(path, sizeof path, "%s/cloud32.vdb", test_tmp_dir());
        LG_CHECK(lg_volume_write(a, path));
        LG_CHECK(lg_volume_open(ctx, path, NULL, &reread));
        LG_CHECK(lg_volume_active_voxels(reread, &vr));
        LG_CHECK(lg_volume_bounds(reread, lo2, hi2));
        assert_int_equal(vr, va);
        assert_memory_equal(lo, lo2, sizeof lo);
        assert_memory_equal(hi, hi2, sizeof hi);
        lg_volume_release(reread);
        LG_EXPECT_ERROR(lg_volume_write(a, "/nonexistent/dir/cloud.vdb"), LG_ERROR_IO, "/nonexistent/dir/cloud.vdb");
    }
    LG_EXPECT_ERROR(lg_volume_create_procedural(ctx, "bunny", NULL, &a), LG_ERROR_INVALID_ARGUMENT, "bunny");
    LG_CHECK(lg_params_set_int(p, "resolution", 2));
    LG_EXPECT_ERROR(lg_volume_create_procedural(ctx, "cloud", p, &a), LG_ERROR_INVALID_ARGUMENT, "resolution");
    lg_params_destroy(p);
    lg_volume_release(a);
    lg_volume_release(b);
    lg_volume_release(c);
}

/* The dense export returns exactly what went in, on the documented lattice. */
static void dense_export_round_trips(void** state) {
    enum { NX = 5, NY = 3, NZ = 4 };
    float density[NX * NY * NZ] = {0}, emission[NX * NY * NZ] = {0}, back[NX * NY * NZ];
    const double origin[3] = {1, -2, 0.5};
    int32_t lo[3], dims[3];
    double m[16];
    lg_volume* volume = NULL;
    int n;
    (void)state;
    for (n = 0; n < NX * NY * NZ; ++n) {
        density[n] = (n % 7 == 0) ? 0.0f : 0.25f * (float)n; /* asymmetric, with holes */
        emission[n] = (float)(n % 5);
    }
    density[0] = 0.0f;
    LG_CHECK(lg_volume_create_dense(ctx, density, emission, NX, NY, NZ, 0.5, origin, &volume));
    LG_CHECK(lg_volume_index_box(volume, lo, dims, m));
    /* Voxel 0 is empty, so the active box still starts at index 0 only where another voxel is. */
    assert_int_equal(lo[0], 0);
    assert_int_equal(dims[0], NX);
    assert_int_equal(dims[1], NY);
    assert_int_equal(dims[2], NZ);
    /* index -> world: scale 0.5, translate origin. */
    assert_true(fabs(m[0] - 0.5) < 1e-12 && fabs(m[5] - 0.5) < 1e-12 && fabs(m[10] - 0.5) < 1e-12);
    assert_true(fabs(m[3] - 1) < 1e-12 && fabs(m[7] + 2) < 1e-12 && fabs(m[11] - 0.5) < 1e-12);
    assert_true(m[1] == 0 && m[12] == 0 && m[15] == 1);
    {
        const int32_t zero[3] = {0, 0, 0}, full[3] = {NX, NY, NZ};
        LG_CHECK(lg_volume_copy_dense(volume, "density", zero, full, back, NX * NY * NZ));
        assert_memory_equal(back, density, sizeof density);
        LG_CHECK(lg_volume_copy_dense(volume, "emission", zero, full, back, NX * NY * NZ));
        assert_memory_equal(back, emission, sizeof emission);
    }
    {
        /* A box reaching outside the grid reads the background (0). */
        const int32_t before[3] = {-1, 0, 0}, one[3] = {2, 1, 1};
        float two[2] = {-1, -1};
        LG_CHECK(lg_volume_copy_dense(volume, "density", before, one, two, 2));
        assert_true(two[0] == 0.0f && two[1] == density[0]);
        LG_EXPECT_ERROR(lg_volume_copy_dense(volume, "temperature", before, one, two, 2), LG_ERROR_INVALID_ARGUMENT,
                        "temperature");
        LG_EXPECT_ERROR(lg_volume_copy_dense(volume, "density", before, one, two, 3), LG_ERROR_INVALID_ARGUMENT,
                        "out_count");
    }
    {
        const int32_t at[3] = {0, 0, 0}, bad[3] = {2, 0, 1}, huge[3] = {65536, 65536, 2};
        LG_EXPECT_ERROR(lg_volume_copy_dense(volume, "density", at, bad, back, 0), LG_ERROR_INVALID_ARGUMENT, "dims[1]");
        LG_EXPECT_ERROR(lg_volume_copy_dense(volume, "density", at, huge, back, 0), LG_ERROR_INVALID_ARGUMENT, "2^31");
    }
    lg_volume_release(volume);
}

/* Regression (fuzz_vdb): a VDB whose vec3 grid "ms" claims a 39-petabyte compressed block.
 * OpenVDB allocates what the file claims; the library must turn that into a clear error, and
 * lg_volume_open must not even read a grid it does not need. */
/* Fuzzer findings (tests/fuzz/regressions): corrupt sizes that OpenVDB 10 would act on —
 * allocating 39 PB, filling gigabyte strings, or reading 5 796 bytes into a node buffer that
 * holds none (a heap overflow inside OpenVDB). The layout check refuses them before OpenVDB
 * parses them; `make test-asan` runs this too. */
/* `open_status` / `open_why`: what lg_volume_open says, which reads only its own grids' trees. */
static void expect_readers_refuse(const char* file, const char* why, lg_status open_status, const char* open_why) {
    char path[1024];
    lg_volume* volume = NULL;
    lg_vdb_info* info = NULL;
    lg_msg* msg = NULL;
    lg_scene* scene = NULL;
    const char* source = getenv("LG_REGRESSIONS");
    const double origin[3] = {0, 0, 0};
    const float one = 1.0f;
    snprintf(path, sizeof path, "%s/%s", source ? source : ".", file);
    LG_EXPECT_ERROR(lg_volume_open(ctx, path, NULL, &volume), open_status, open_why);
    LG_EXPECT_ERROR(lg_vdb_inspect(ctx, path, &info), LG_ERROR_FORMAT, why);
    LG_CHECK(lg_volume_create_dense(ctx, &one, NULL, 1, 1, 1, 1.0, origin, &volume));
    LG_CHECK(lg_scene_create(ctx, volume, NULL, 0, NULL, &scene));
    LG_EXPECT_ERROR(lg_msg_read(ctx, scene, path, &msg), LG_ERROR_FORMAT, why);
    lg_scene_release(scene);
    lg_volume_release(volume);
}

static void a_vdb_claiming_petabytes_is_refused(void** state) {
    (void)state;
    expect_readers_refuse("vdb_blosc_claims_39PB.vdb", "lies outside the file", LG_ERROR_FORMAT,
                          "lies outside the file");
}

static void a_vdb_whose_grid_name_claims_a_gigabyte_is_refused(void** state) {
    (void)state;
    expect_readers_refuse("vdb_descriptor_claims_gigabyte_name.vdb", "a grid name runs past the end of the file",
                          LG_ERROR_FORMAT, "a grid name runs past the end of the file");
}

static void a_vdb_whose_chunk_would_overflow_openvdb_is_refused(void** state) {
    (void)state;
    /* Only its "ms" grid is corrupt: opening it as a volume never touches that tree. */
    expect_readers_refuse("openvdb10_blosc_raw_chunk_overflow.vdb", "a raw chunk claims 65520 bytes",
                          LG_ERROR_NOT_FOUND, "no grid named 'density'");
}

/* A metadata type name claiming 858 MB in an 80 KB file: the layout check allocated and zeroed
 * the claimed length before comparing it with the file (1.8 s, 858 MB for a file it refuses;
 * fuzz_vdb's "slow unit"). The peak resident size must not move by anything like it. Runs first,
 * while the process's peak is still small. */
static void a_vdb_whose_metadata_type_claims_858MB_is_refused_without_allocating_it(void** state) {
    struct rusage before, after;
    (void)state;
    getrusage(RUSAGE_SELF, &before);
    expect_readers_refuse("vdb_metadata_type_claims_858MB.vdb", "a metadata type runs past the end of the file",
                          LG_ERROR_FORMAT, "a metadata type runs past the end of the file");
    getrusage(RUSAGE_SELF, &after);
    assert_true(after.ru_maxrss - before.ru_maxrss < 300 * 1024); /* KB */
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_vdb_whose_metadata_type_claims_858MB_is_refused_without_allocating_it),
        cmocka_unit_test(opens_mantaflow_plume),
        cmocka_unit_test(selects_the_emission_grid_by_name),
        cmocka_unit_test(inspects_a_file),
        cmocka_unit_test(refuses_bad_files),
        cmocka_unit_test(opens_a_fixture_with_a_named_emission_grid),
        cmocka_unit_test(dense_volume_layout_and_bounds),
        cmocka_unit_test(dense_volume_refuses_bad_input),
        cmocka_unit_test(empty_volume_renders_transparent),
        cmocka_unit_test(procedural_cloud_is_deterministic),
        cmocka_unit_test(dense_export_round_trips),
        cmocka_unit_test(a_vdb_claiming_petabytes_is_refused),
        cmocka_unit_test(a_vdb_whose_chunk_would_overflow_openvdb_is_refused),
        cmocka_unit_test(a_vdb_whose_grid_name_claims_a_gigabyte_is_refused),
    };
    return cmocka_run_group_tests(tests, test_context_setup, test_context_teardown);
}
