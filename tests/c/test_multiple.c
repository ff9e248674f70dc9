/* Multiple scattering through the public API: create-graph, bake-MSG, lookups, the MSG cache,
 * rendering with an MSG, determinism, and the original implementation's bugs (SPEC §8). */
#include "test_util.h"

static lg_context* ctx;
static lg_volume* cloud;
static lg_light* sun;
static lg_scene* scene;
static lg_graph* graph;
static lg_msg* msg;

static lg_light* distant(double intensity) {
    lg_params* p = test_params();
    lg_light* light = NULL;
    LG_CHECK(lg_params_set_float3(p, "direction", 0.5, -1, -0.3));
    LG_CHECK(lg_params_set_float(p, "intensity", intensity));
    LG_CHECK(lg_light_create(ctx, "distant", p, &light));
    lg_params_destroy(p);
    return light;
}

static lg_scene* scene_with(lg_volume* volume, lg_light* light, const char* extra_name, double extra) {
    lg_params* p = test_params();
    lg_scene* s = NULL;
    LG_CHECK(lg_params_set_float(p, "density_scale", 6));
    if (extra_name) LG_CHECK(lg_params_set_float(p, extra_name, extra));
    LG_CHECK(lg_scene_create(ctx, volume, light ? &light : NULL, light ? 1 : 0, p, &s));
    lg_params_destroy(p);
    return s;
}

static lg_graph* graph_of(lg_context* c, const lg_scene* s, int iterations, int points) {
    lg_params* p = test_params();
    lg_graph* g = NULL;
    LG_CHECK(lg_params_set_int(p, "iterations", iterations));
    if (points) LG_CHECK(lg_params_set_int(p, "points", points));
    LG_CHECK(lg_graph_create(c, s, p, &g));
    lg_params_destroy(p);
    return g;
}

static int setup(void** state) {
    lg_params* p;
    (void)state;
    if (lg_context_create(&ctx) != LG_OK) return -1;
    p = test_params();
    LG_CHECK(lg_params_set_int(p, "resolution", 32));
    LG_CHECK(lg_volume_create_procedural(ctx, "cloud", p, &cloud));
    lg_params_destroy(p);
    sun = distant(2.0);
    scene = scene_with(cloud, sun, NULL, 0);
    graph = graph_of(ctx, scene, 4, 0);
    LG_CHECK(lg_msg_bake(ctx, graph, NULL, NULL, &msg));
    return 0;
}

static int teardown(void** state) {
    (void)state;
    lg_msg_release(msg);
    lg_graph_release(graph);
    lg_scene_release(scene);
    lg_light_release(sun);
    lg_volume_release(cloud);
    lg_context_release(ctx);
    return 0;
}

/* A fixed set of lookup points across the cloud's box. */
#define GRID_N 9
static void probe_points(float* xyz) {
    int i, j, k, n = 0;
    for (k = 0; k < GRID_N; ++k)
        for (j = 0; j < GRID_N; ++j)
            for (i = 0; i < GRID_N; ++i) {
                xyz[n++] = -0.9f + 1.8f * (float)i / (GRID_N - 1);
                xyz[n++] = -0.9f + 1.8f * (float)j / (GRID_N - 1);
                xyz[n++] = -0.9f + 1.8f * (float)k / (GRID_N - 1);
            }
}

static void sample_all(const lg_msg* m, lg_msg_quantity q, float* rgb) {
    float xyz[GRID_N * GRID_N * GRID_N * 3];
    probe_points(xyz);
    LG_CHECK(lg_msg_sample_batch(m, q, GRID_N * GRID_N * GRID_N, xyz, 3, rgb, 3));
}

static void graphs_meet_their_contract(void** state) {
    size_t count = 0, i;
    (void)state;
    LG_CHECK(lg_graph_iteration_count(graph, &count));
    assert_int_equal(count, 4);
    for (i = 0; i < count; ++i) {
        uint64_t points, edges, components;
        double spacing;
        LG_CHECK(lg_graph_iteration_stats(graph, i, &points, &edges, &components, &spacing));
        assert_true(points >= 700 && points <= 750); /* target 750, never more */
        assert_true(edges >= points && edges <= points * 12 / 2);
        assert_true(components >= 1 && components < points / 10);
        assert_true(spacing > 0.01 && spacing < 0.5);
    }
    LG_EXPECT_ERROR(lg_graph_iteration_stats(graph, count, NULL, NULL, NULL, NULL), LG_ERROR_INVALID_ARGUMENT, "out of range");
    {   /* a real graph for the Floyd-Warshall oracle of test_shortest_paths */
        char path[1024];
        snprintf(path, sizeof path, "%s/cloud_graph.ply", test_tmp_dir());
        LG_CHECK(lg_graph_write_ply(graph, NULL, 0, path));
        LG_EXPECT_ERROR(lg_graph_write_ply(graph, NULL, 99, path), LG_ERROR_INVALID_ARGUMENT, "out of range");
    }
    {
        uint64_t bytes = 0;
        double seconds = -1;
        LG_CHECK(lg_graph_retained_bytes(graph, &bytes));
        assert_true(bytes > 4 * 700 * 699 / 2); /* the cached path depths */
        LG_CHECK(lg_graph_stage_seconds(graph, "paths", &seconds));
        assert_true(seconds > 0);
        LG_EXPECT_ERROR(lg_graph_stage_seconds(graph, "lunch", &seconds), LG_ERROR_INVALID_ARGUMENT, "lunch");
    }
}

static void diffusion_conserves_energy(void** state) {
    size_t i;
    int c;
    (void)state;
    for (i = 0; i < 4; ++i) {
        double received[3], diffused[3];
        LG_CHECK(lg_msg_vertex_energy(msg, i, received, diffused));
        for (c = 0; c < 3; ++c) {
            assert_true(received[c] > 0);
            assert_true(fabs(diffused[c] - received[c]) <= 1e-5 * received[c]);
        }
    }
}

static void no_light_and_no_emission_give_a_zero_grid(void** state) {
    lg_scene* dark = scene_with(cloud, NULL, NULL, 0);
    lg_msg* m = NULL;
    float rgb[GRID_N * GRID_N * GRID_N * 3];
    uint64_t active = 0;
    int i;
    (void)state;
    LG_CHECK(lg_msg_bake(ctx, graph, dark, NULL, &m));
    LG_CHECK(lg_msg_info(m, NULL, &active));
    assert_true(active > 0);
    sample_all(m, LG_MSG_RAW, rgb);
    for (i = 0; i < GRID_N * GRID_N * GRID_N * 3; ++i) assert_true(rgb[i] == 0.0f);
    lg_msg_release(m);
    lg_scene_release(dark);
}

static void grid_is_linear_in_light_intensity(void** state) {
    lg_light* bright = distant(6.0);
    lg_scene* s = scene_with(cloud, bright, NULL, 0);
    lg_msg* m = NULL;
    float a[GRID_N * GRID_N * GRID_N * 3], b[GRID_N * GRID_N * GRID_N * 3];
    int i, nonzero = 0;
    (void)state;
    LG_CHECK(lg_msg_bake(ctx, graph, s, NULL, &m)); /* the same graph: only the lights changed */
    sample_all(msg, LG_MSG_RAW, a);
    sample_all(m, LG_MSG_RAW, b);
    for (i = 0; i < GRID_N * GRID_N * GRID_N * 3; ++i) {
        if (a[i] == 0) {
            assert_true(b[i] == 0);
            continue;
        }
        ++nonzero;
        /* linear up to rounding: the fit of the bake's responses runs twelve rounds of single-precision
         * kernel sums (measured within 2e-5) */
        assert_true(fabs(b[i] / a[i] - 3.0) < 1e-4);
    }
    assert_true(nonzero > 50);
    lg_msg_release(m);
    lg_scene_release(s);
    lg_light_release(bright);
}

static void bakes_are_bit_identical_across_threads_and_runs(void** state) {
    lg_context* serial = NULL;
    lg_graph* g = NULL;
    lg_msg *m1 = NULL, *m2 = NULL;
    float a[GRID_N * GRID_N * GRID_N * 3], b[GRID_N * GRID_N * GRID_N * 3], c[GRID_N * GRID_N * GRID_N * 3];
    (void)state;
    LG_CHECK(lg_context_create(&serial));
    LG_CHECK(lg_context_set_threads(serial, 1));
    g = graph_of(serial, scene, 4, 0);
    LG_CHECK(lg_msg_bake(serial, g, NULL, NULL, &m1));
    LG_CHECK(lg_msg_bake(ctx, g, NULL, NULL, &m2));
    sample_all(msg, LG_MSG_RAW, a);
    sample_all(m1, LG_MSG_RAW, b);
    sample_all(m2, LG_MSG_RAW, c);
    assert_memory_equal(a, b, sizeof a);
    assert_memory_equal(a, c, sizeof a);
    lg_msg_release(m1);
    lg_msg_release(m2);
    lg_graph_release(g);
    lg_context_release(serial);
}

/* A bake split into pieces (first_iteration) and merged with lg_msg_from_vertices equals the
 * whole bake (the global `msg`: 4 iterations, seed 0) bit for bit. */
static void split_bakes_merge_bit_identically(void** state) {
    const int firsts[2] = {0, 3}, counts[2] = {3, 1};
    uint64_t vertex_counts[4];
    double* positions = NULL;
    float* diffused = NULL;
    size_t total = 0, count = 0;
    int piece, i;
    lg_msg* merged = NULL;
    float a[GRID_N * GRID_N * GRID_N * 3], b[GRID_N * GRID_N * GRID_N * 3];
    (void)state;
    positions = (double*)malloc(4 * 100000 * 3 * sizeof(double));
    diffused = (float*)malloc(4 * 100000 * 3 * sizeof(float));
    assert_non_null(positions);
    assert_non_null(diffused);
    for (piece = 0; piece < 2; ++piece) {
        lg_params* p = test_params();
        lg_graph* g = NULL;
        lg_msg* m = NULL;
        LG_CHECK(lg_params_set_int(p, "iterations", counts[piece]));
        LG_CHECK(lg_params_set_int(p, "first_iteration", firsts[piece]));
        LG_CHECK(lg_graph_create(ctx, scene, p, &g));
        LG_CHECK(lg_msg_bake(ctx, g, NULL, NULL, &m));
        for (i = 0; i < counts[piece]; ++i) {
            double whole_positions[3 * 2000];
            float whole_diffused[3 * 2000];
            size_t whole = 0;
            LG_CHECK(lg_msg_iteration_vertices(m, (size_t)i, &count, NULL, NULL));
            assert_true(count > 0 && count <= 2000);
            LG_CHECK(lg_msg_iteration_vertices(m, (size_t)i, &count, positions + 3 * total, diffused + 3 * total));
            /* The piece's iteration is the whole bake's iteration firsts[piece] + i. */
            LG_CHECK(lg_msg_iteration_vertices(msg, (size_t)(firsts[piece] + i), &whole, whole_positions, whole_diffused));
            assert_int_equal(whole, count);
            assert_memory_equal(whole_positions, positions + 3 * total, 3 * count * sizeof(double));
            assert_memory_equal(whole_diffused, diffused + 3 * total, 3 * count * sizeof(float));
            vertex_counts[firsts[piece] + i] = count;
            total += count;
        }
        LG_EXPECT_ERROR(lg_msg_iteration_vertices(m, (size_t)counts[piece], &count, NULL, NULL),
                        LG_ERROR_INVALID_ARGUMENT, "out of range");
        lg_msg_release(m);
        lg_graph_release(g);
        lg_params_destroy(p);
    }
    LG_CHECK(lg_msg_from_vertices(ctx, scene, 4, vertex_counts, positions, diffused, NULL, &merged));
    sample_all(msg, LG_MSG_RADIANCE, a);
    sample_all(merged, LG_MSG_RADIANCE, b);
    assert_memory_equal(a, b, sizeof a);

    /* Bad input: no iterations, absurd counts, NULL arrays, negative or non-finite values. */
    LG_EXPECT_ERROR(lg_msg_from_vertices(ctx, scene, 0, vertex_counts, positions, diffused, NULL, &merged),
                    LG_ERROR_INVALID_ARGUMENT, "iteration_count");
    {
        const uint64_t huge[1] = {(uint64_t)1 << 40};
        LG_EXPECT_ERROR(lg_msg_from_vertices(ctx, scene, 1, huge, positions, diffused, NULL, &merged),
                        LG_ERROR_INVALID_ARGUMENT, "counts[0]");
    }
    LG_EXPECT_ERROR(lg_msg_from_vertices(ctx, scene, 4, vertex_counts, NULL, diffused, NULL, &merged),
                    LG_ERROR_INVALID_ARGUMENT, "positions");
    diffused[4] = -1.0f;
    LG_EXPECT_ERROR(lg_msg_from_vertices(ctx, scene, 4, vertex_counts, positions, diffused, NULL, &merged),
                    LG_ERROR_INVALID_ARGUMENT, "negative");
    diffused[4] = 0.0f;
    positions[0] = NAN;
    LG_EXPECT_ERROR(lg_msg_from_vertices(ctx, scene, 4, vertex_counts, positions, diffused, NULL, &merged),
                    LG_ERROR_INVALID_ARGUMENT, "non-finite");
    lg_msg_release(merged);
    free(positions);
    free(diffused);
}

static void batched_lookup_equals_scalar(void** state) {
    float xyz[GRID_N * GRID_N * GRID_N * 3], rgb[GRID_N * GRID_N * GRID_N * 3];
    lg_msg_quantity q;
    int i;
    (void)state;
    probe_points(xyz);
    for (q = LG_MSG_RAW; q <= LG_MSG_EMISSION; ++q) {
        int nonzero = 0;
        sample_all(msg, q, rgb);
        for (i = 0; i < GRID_N * GRID_N * GRID_N; ++i) {
            double p[3];
            float one[3];
            p[0] = xyz[i * 3];
            p[1] = xyz[i * 3 + 1];
            p[2] = xyz[i * 3 + 2];
            LG_CHECK(lg_msg_sample(msg, q, p, one));
            assert_memory_equal(one, rgb + i * 3, sizeof one);
            nonzero += one[0] > 0;
        }
        assert_true(nonzero > 20);
    }
    {
        double bad[3] = {0, NAN, 0};
        float out[3];
        LG_EXPECT_ERROR(lg_msg_sample(msg, LG_MSG_RAW, bad, out), LG_ERROR_INVALID_ARGUMENT, "not finite");
        bad[1] = 0;
        LG_EXPECT_ERROR(lg_msg_sample(msg, 7, bad, out), LG_ERROR_INVALID_ARGUMENT, "quantity");
        LG_EXPECT_ERROR(lg_msg_sample_batch(msg, LG_MSG_RAW, 2, xyz, 2, rgb, 3), LG_ERROR_INVALID_ARGUMENT, "strides");
        /* A bad point inside a block of the batched density lookups is named by its index. */
        xyz[3 * 21 + 2] = INFINITY;
        for (q = LG_MSG_RAW; q <= LG_MSG_EMISSION; ++q)
            LG_EXPECT_ERROR(lg_msg_sample_batch(msg, q, 40, xyz, 3, rgb, 3), LG_ERROR_INVALID_ARGUMENT, "positions[21]");
    }
}

static void cache_round_trip_is_exact(void** state) {
    char path[1024], other[1024];
    lg_msg* back = NULL;
    float a[GRID_N * GRID_N * GRID_N * 3], b[GRID_N * GRID_N * GRID_N * 3];
    (void)state;
    snprintf(path, sizeof path, "%s/cloud_ms.vdb", test_tmp_dir());
    LG_CHECK(lg_msg_write(msg, path));
    LG_CHECK(lg_msg_read(ctx, scene, path, &back));
    sample_all(msg, LG_MSG_RADIANCE, a);
    sample_all(back, LG_MSG_RADIANCE, b);
    assert_memory_equal(a, b, sizeof a);
    lg_msg_release(back);

    /* Wrong files are clear errors. */
    LG_EXPECT_ERROR(lg_msg_read(ctx, scene, "/nonexistent/ms.vdb", &back), LG_ERROR_IO, "ms.vdb");
    snprintf(other, sizeof other, "%s/cloud_density_only.vdb", test_tmp_dir());
    LG_CHECK(lg_volume_write(cloud, other));
    LG_EXPECT_ERROR(lg_msg_read(ctx, scene, other, &back), LG_ERROR_NOT_FOUND, "'ms'");
    {   /* a truncated copy */
        FILE* in = fopen(path, "rb");
        FILE* out;
        char buffer[4096];
        size_t n = fread(buffer, 1, sizeof buffer, in);
        fclose(in);
        snprintf(other, sizeof other, "%s/cloud_ms_truncated.vdb", test_tmp_dir());
        out = fopen(other, "wb");
        fwrite(buffer, 1, n / 2, out);
        fclose(out);
        LG_EXPECT_ERROR(lg_msg_read(ctx, scene, other, &back), LG_ERROR_FORMAT, "cloud_ms_truncated.vdb");
    }
    {   /* baked for another volume */
        lg_params* p = test_params();
        lg_volume* big = NULL;
        lg_scene* s = NULL;
        LG_CHECK(lg_params_set_int(p, "resolution", 32));
        LG_CHECK(lg_params_set_int(p, "seed", 3));
        LG_CHECK(lg_volume_create_procedural(ctx, "cloud", p, &big));
        lg_params_destroy(p);
        s = scene_with(big, sun, NULL, 0);
        LG_EXPECT_ERROR(lg_msg_read(ctx, s, path, &back), LG_ERROR_INVALID_ARGUMENT, "other bounds");
        /* and baking a graph with a scene of another volume is refused too */
        LG_EXPECT_ERROR(lg_msg_bake(ctx, graph, s, NULL, &back), LG_ERROR_INVALID_ARGUMENT, "another volume");
        lg_scene_release(s);
        lg_volume_release(big);
    }
    {
        lg_scene* s = scene_with(cloud, sun, "shadow_density_scale", 0.5);
        LG_EXPECT_ERROR(lg_msg_bake(ctx, graph, s, NULL, &back), LG_ERROR_INVALID_ARGUMENT, "absorption");
        lg_scene_release(s);
    }
}

/* Two blobs far apart: disconnected graphs, finite grid (no NaN from empty columns). */
static void disconnected_islands_stay_finite(void** state) {
    const int n = 40;
    float* d = (float*)calloc((size_t)n * n * n, sizeof(float));
    double origin[3] = {-1, -1, -1};
    lg_volume* islands = NULL;
    lg_scene* s;
    lg_graph* g;
    lg_msg* m = NULL;
    uint64_t components = 0;
    float rgb[GRID_N * GRID_N * GRID_N * 3];
    int i, j, k;
    (void)state;
    for (k = 0; k < n; ++k)
        for (j = 0; j < n; ++j)
            for (i = 0; i < n; ++i)
                if ((i < 8 || i >= n - 8) && j >= 16 && j < 24 && k >= 16 && k < 24) d[i + n * (j + n * k)] = 1;
    LG_CHECK(lg_volume_create_dense(ctx, d, NULL, n, n, n, 2.0 / n, origin, &islands));
    free(d);
    s = scene_with(islands, sun, NULL, 0);
    g = graph_of(ctx, s, 2, 200);
    LG_CHECK(lg_graph_iteration_stats(g, 0, NULL, NULL, &components, NULL));
    assert_true(components >= 2);
    LG_CHECK(lg_msg_bake(ctx, g, NULL, NULL, &m));
    sample_all(m, LG_MSG_RADIANCE, rgb);
    for (i = 0; i < GRID_N * GRID_N * GRID_N * 3; ++i) assert_true(isfinite(rgb[i]));
    lg_msg_release(m);
    lg_graph_release(g);
    lg_scene_release(s);
    lg_volume_release(islands);
}

/* SPEC §8 B1: the original kept its point counter across iterations run by one task, so later
 * iterations came out nearly empty (and crashed). Every iteration must come close to its target
 * (the adaptive spacing lands within a few percent of it) and never exceed it. */
static void every_iteration_gets_its_points(void** state) {
    lg_graph* g = graph_of(ctx, scene, 64, 100);
    size_t i;
    (void)state;
    for (i = 0; i < 64; ++i) {
        uint64_t points;
        LG_CHECK(lg_graph_iteration_stats(g, i, &points, NULL, NULL, NULL));
        assert_true(points >= 80 && points <= 100);
    }
    lg_graph_release(g);
}

/* SPEC §8 B10: with no point accepted at a growth check the original set the spacing to 0 for
 * good (a graph without edges). Here darts that mostly miss a small dense core. */
static void spacing_never_collapses(void** state) {
    const int n = 32;
    float* d = (float*)malloc(sizeof(float) * n * n * n);
    double origin[3] = {-1, -1, -1};
    lg_volume* sparse = NULL;
    lg_scene* s;
    lg_graph* g;
    lg_params* p = test_params();
    uint64_t points = 0, edges = 0;
    double spacing = 0;
    int i, j, k;
    (void)state;
    for (k = 0; k < n; ++k)
        for (j = 0; j < n; ++j)
            for (i = 0; i < n; ++i) {
                int core = abs(i - 16) < 3 && abs(j - 16) < 3 && abs(k - 16) < 3;
                d[i + n * (j + n * k)] = core ? 1.0f : 0.0005f; /* below the dart density of 0.001 */
            }
    LG_CHECK(lg_volume_create_dense(ctx, d, NULL, n, n, n, 2.0 / n, origin, &sparse));
    free(d);
    s = scene_with(sparse, sun, NULL, 0);
    LG_CHECK(lg_params_set_int(p, "iterations", 1));
    LG_CHECK(lg_params_set_int(p, "points", 50));
    LG_CHECK(lg_params_set_int(p, "darts_per_point", 400)); /* 1 dart in 250 passes the density */
    LG_CHECK(lg_graph_create(ctx, s, p, &g));
    LG_CHECK(lg_graph_iteration_stats(g, 0, &points, &edges, NULL, &spacing));
    assert_true(points > 10);
    assert_true(spacing > 0);
    assert_true(edges > 0);
    lg_graph_release(g);
    lg_params_destroy(p);
    lg_scene_release(s);
    lg_volume_release(sparse);
}

/* SPEC §8 B6 and U10: shadow rays leaving the volume see the light (every vertex of a thin
 * slab under an overhead sun receives light), and a channel with no extinction or scattering
 * gives finite, not NaN, values. */
static void boundary_vertices_are_lit_and_zero_channels_are_finite(void** state) {
    const double h = 1.0 / 16;
    double origin[3] = {-1, -1, 0};
    lg_volume* slab = test_box(ctx, 32, 32, 3, h, origin, 1.0f);
    lg_params* p = test_params();
    lg_scene* s = NULL;
    lg_graph* g;
    lg_msg* m = NULL;
    char path[1024];
    float rgb[GRID_N * GRID_N * GRID_N * 3];
    double received[3], diffused[3];
    int i;
    (void)state;
    LG_CHECK(lg_params_set_float3(p, "absorption", 0.1, 0.0, 0.1));
    LG_CHECK(lg_params_set_float3(p, "scattering", 1.5, 0.0, 0.0));
    LG_CHECK(lg_scene_create(ctx, slab, &sun, 1, p, &s));
    lg_params_destroy(p);
    g = graph_of(ctx, s, 1, 60);
    LG_CHECK(lg_msg_bake(ctx, g, NULL, NULL, &m));
    LG_CHECK(lg_msg_vertex_energy(m, 0, received, diffused));
    assert_true(received[0] > 0 && received[1] == 0 && received[2] == 0);
    sample_all(m, LG_MSG_EMISSION, rgb);
    for (i = 0; i < GRID_N * GRID_N * GRID_N * 3; ++i) assert_true(isfinite(rgb[i]));
    /* Every vertex received light: read them back from the PLY debug output. */
    snprintf(path, sizeof path, "%s/slab_graph.ply", test_tmp_dir());
    LG_CHECK(lg_graph_write_ply(g, m, 0, path));
    {
        FILE* f = fopen(path, "r");
        char line[512];
        int in_body = 0, vertices = 0, lit = 0;
        uint64_t points;
        assert_non_null(f);
        LG_CHECK(lg_graph_iteration_stats(g, 0, &points, NULL, NULL, NULL));
        while (fgets(line, sizeof line, f) && vertices < (int)points) {
            float x, y, z, r, gg, b;
            if (!in_body) {
                in_body = strncmp(line, "end_header", 10) == 0;
                continue;
            }
            assert_int_equal(sscanf(line, "%f %f %f %f %f %f", &x, &y, &z, &r, &gg, &b), 6);
            ++vertices;
            lit += r > 0;
        }
        fclose(f);
        assert_int_equal(vertices, (int)points);
        assert_int_equal(lit, vertices);
    }
    lg_msg_release(m);
    lg_graph_release(g);
    lg_scene_release(s);
    lg_volume_release(slab);
}

static void one_and_a_thousand_iterations_work(void** state) {
    lg_graph* g;
    lg_msg* m = NULL;
    size_t count = 0;
    float rgb[GRID_N * GRID_N * GRID_N * 3];
    int i;
    (void)state;
    g = graph_of(ctx, scene, 1, 0);
    LG_CHECK(lg_msg_bake(ctx, g, NULL, NULL, &m));
    lg_msg_release(m);
    lg_graph_release(g);
    g = graph_of(ctx, scene, 1000, 40);
    LG_CHECK(lg_graph_iteration_count(g, &count));
    assert_int_equal(count, 1000);
    LG_CHECK(lg_msg_bake(ctx, g, NULL, NULL, &m));
    sample_all(m, LG_MSG_RAW, rgb);
    for (i = 0; i < GRID_N * GRID_N * GRID_N * 3; ++i) assert_true(isfinite(rgb[i]) && rgb[i] >= 0);
    lg_msg_release(m);
    lg_graph_release(g);
}

static void rendering_adds_multiple_scattering(void** state) {
    const int W = 40, H = 30;
    lg_params* p = test_params();
    lg_camera* camera = NULL;
    float* beauty = (float*)calloc((size_t)W * H * 4, sizeof(float));
    float* single = (float*)calloc((size_t)W * H * 3, sizeof(float));
    float* multiple = (float*)calloc((size_t)W * H * 3, sizeof(float));
    float* tiled = (float*)calloc((size_t)W * H * 3, sizeof(float));
    lg_aov_buffer b[3];
    double sum_single = 0, sum_multiple = 0;
    int i, y;
    (void)state;
    LG_CHECK(lg_params_set_float3(p, "position", 0, 0.2, 4));
    LG_CHECK(lg_params_set_float3(p, "look_at", 0, 0, 0));
    LG_CHECK(lg_params_set_float(p, "fov", 35));
    LG_CHECK(lg_camera_create(ctx, p, &camera));
    lg_params_destroy(p);
    b[0].aov = LG_AOV_BEAUTY; b[0].reserved = 0; b[0].data = beauty; b[0].pixel_stride = 4; b[0].row_stride = 4 * W;
    b[1].aov = LG_AOV_SINGLE; b[1].reserved = 0; b[1].data = single; b[1].pixel_stride = 3; b[1].row_stride = 3 * W;
    b[2].aov = LG_AOV_MULTIPLE; b[2].reserved = 0; b[2].data = multiple; b[2].pixel_stride = 3; b[2].row_stride = 3 * W;
    LG_CHECK(lg_render_tile(ctx, scene, camera, msg, NULL, W, H, 0, 0, W, H, b, 3));
    for (i = 0; i < W * H; ++i) {
        sum_single += single[i * 3];
        sum_multiple += multiple[i * 3];
        assert_true(multiple[i * 3] >= 0 && isfinite(multiple[i * 3]));
        assert_true(fabsf(beauty[i * 4] - (single[i * 3] + multiple[i * 3])) <= 1e-5f * (1 + beauty[i * 4]));
    }
    assert_true(sum_multiple > 0.05 * sum_single);
    /* Row by row, only the multiple AOV: the same values. */
    for (y = 0; y < H; ++y) {
        lg_aov_buffer one = {LG_AOV_MULTIPLE, 0, tiled + (size_t)y * W * 3, 3, 3 * W};
        LG_CHECK(lg_render_tile(ctx, scene, camera, msg, NULL, W, H, 0, y, W, 1, &one, 1));
    }
    assert_memory_equal(tiled, multiple, sizeof(float) * W * H * 3);
    free(beauty);
    free(single);
    free(multiple);
    free(tiled);
    lg_camera_release(camera);
}

static int32_t cancel(void* user, const char* stage, double fraction) {
    (void)fraction;
    (void)user;
    return strcmp(stage, "render") != 0;
}

static void graph_and_bake_can_be_cancelled(void** state) {
    lg_context* c = NULL;
    lg_params* p = test_params();
    lg_graph* g = NULL;
    lg_msg* m = NULL;
    (void)state;
    LG_CHECK(lg_context_create(&c));
    LG_CHECK(lg_context_set_progress_callback(c, cancel, NULL));
    LG_CHECK(lg_params_set_int(p, "iterations", 8));
    LG_EXPECT_ERROR(lg_graph_create(c, scene, p, &g), LG_ERROR_CANCELLED, "cancelled");
    LG_EXPECT_ERROR(lg_msg_bake(c, graph, NULL, NULL, &m), LG_ERROR_CANCELLED, "cancelled");
    LG_CHECK(lg_params_set_int(p, "iterations", 0));
    LG_EXPECT_ERROR(lg_graph_create(ctx, scene, p, &g), LG_ERROR_INVALID_ARGUMENT, "'iterations'");
    LG_CHECK(lg_params_set_int(p, "iterations", 1000000000));
    LG_EXPECT_ERROR(lg_graph_create(ctx, scene, p, &g), LG_ERROR_INVALID_ARGUMENT, "'iterations'");
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_int(p, "grid_factor", -1));
    LG_EXPECT_ERROR(lg_msg_bake(ctx, graph, NULL, p, &m), LG_ERROR_INVALID_ARGUMENT, "'grid_factor'");
    lg_params_destroy(p);
    lg_context_release(c);
}

/* The probes calibrate every default bake and say how good it is; an MSG read back from its
 * cache reports the same figures. */
static void probes_report_the_bake_quality(void** state) {
    static const char* const figures[] = {"probes", "estimated_error", "energy_error", "graph_ratio",
                                          "graph_error", "ms_to_single", "skipped", "seconds"};
    double value[8], back_value[8];
    char path[1024];
    lg_msg* back = NULL;
    size_t i;
    (void)state;
    for (i = 0; i < 8; ++i) {
        LG_CHECK(lg_msg_quality(msg, figures[i], &value[i]));
        assert_true(isfinite(value[i]) && value[i] >= 0);
    }
    assert_true(value[0] == 32768);               /* the default probe count: all placed */
    assert_true(value[1] > 0 && value[1] < 1);   /* estimated_error */
    assert_true(value[2] > 0 && value[2] < 0.2); /* energy_error */
    assert_true(value[3] > 0);                   /* graph_ratio */
    assert_true(value[5] > 0.01);                /* ms_to_single: a lit cloud scatters */
    assert_true(value[6] == 0);                  /* not skipped */
    snprintf(path, sizeof path, "%s/cloud_quality_ms.vdb", test_tmp_dir());
    LG_CHECK(lg_msg_write(msg, path));
    LG_CHECK(lg_msg_read(ctx, scene, path, &back));
    for (i = 0; i < 8; ++i) {
        LG_CHECK(lg_msg_quality(back, figures[i], &back_value[i]));
        assert_true(back_value[i] == value[i]);
    }
    lg_msg_release(back);
    LG_EXPECT_ERROR(lg_msg_quality(msg, "accuracy", &value[0]), LG_ERROR_INVALID_ARGUMENT, "'accuracy'");
    LG_EXPECT_ERROR(lg_msg_quality(msg, NULL, &value[0]), LG_ERROR_INVALID_ARGUMENT, "figure");
    LG_EXPECT_ERROR(lg_msg_quality(msg, "probes", NULL), LG_ERROR_INVALID_ARGUMENT, "value");
    LG_EXPECT_ERROR(lg_msg_quality(NULL, "probes", &value[0]), LG_ERROR_INVALID_ARGUMENT, "msg");
}

/* Fetches one probe field into a new array (freed by the caller): count probes x components. */
static float* probe_field(const lg_msg* m, const char* field, size_t* count, size_t* components) {
    float* out;
    LG_CHECK(lg_msg_probes(m, field, count, components, NULL));
    out = (float*)calloc(*count * *components + 1, sizeof(float));
    LG_CHECK(lg_msg_probes(m, field, count, components, out));
    return out;
}

/* keep_probes "on" keeps the bake's probes as traced, and changes nothing of the MSG: their
 * fluence and direct light give the ms_to_single the bake reported, they lie in the volume's
 * box, their openness is a transmittance; with a forward phase their flux, and the MSG's flux
 * grid at them, point along the sun's light. Without them, or for a field that is not there,
 * lg_msg_probes says so. */
static void kept_probes_are_the_bakes_own(void** state) {
    lg_params* p = test_params();
    lg_msg *kept = NULL, *plain = NULL;
    lg_scene* forward = scene_with(cloud, sun, "anisotropy", 0.85);
    lg_graph* g = graph_of(ctx, forward, 2, 0);
    float points[GRID_N * GRID_N * GRID_N * 3], a[GRID_N * GRID_N * GRID_N * 3], b[GRID_N * GRID_N * GRID_N * 3];
    const double sun_direction[3] = {0.5, -1, -0.3};
    double lo[3], hi[3], voxel = 0, ms_to_single, fluence = 0, direct = 0, measured_along = 0, lookup_along = 0;
    size_t count = 0, components = 0, n, i, c, lights;
    float *position, *phi, *single, *openness, *flux, *lookup_flux, *share;
    (void)state;
    LG_CHECK(lg_params_set_int(p, "probes", 2048));
    LG_CHECK(lg_params_set_string(p, "keep_probes", "on"));
    LG_CHECK(lg_msg_bake(ctx, graph, NULL, p, &kept));
    LG_CHECK(lg_params_set_string(p, "keep_probes", "off"));
    LG_CHECK(lg_msg_bake(ctx, graph, NULL, p, &plain));
    probe_points(points);
    LG_CHECK(lg_msg_sample_batch(kept, LG_MSG_RADIANCE, GRID_N * GRID_N * GRID_N, points, 3, a, 3));
    LG_CHECK(lg_msg_sample_batch(plain, LG_MSG_RADIANCE, GRID_N * GRID_N * GRID_N, points, 3, b, 3));
    assert_memory_equal(a, b, sizeof a);

    position = probe_field(kept, "position", &n, &components);
    assert_true(n == 2048 && components == 3);
    phi = probe_field(kept, "fluence", &count, &components);
    single = probe_field(kept, "direct", &count, &components);
    openness = probe_field(kept, "openness", &count, &components);
    assert_true(count == n && components == 1);
    LG_CHECK(lg_volume_bounds(cloud, lo, hi));
    LG_CHECK(lg_volume_voxel_size(cloud, &voxel));
    for (i = 0; i < n; ++i) {
        for (c = 0; c < 3; ++c) {
            /* within the trilinear density's support: a voxel beyond the active centres */
            assert_true(position[i * 3 + c] >= lo[c] - voxel && position[i * 3 + c] <= hi[c] + voxel);
            assert_true(isfinite(phi[i * 3 + c]) && phi[i * 3 + c] >= 0);
        }
        fluence += 0.2126 * phi[i * 3] + 0.7152 * phi[i * 3 + 1] + 0.0722 * phi[i * 3 + 2];
        direct += 0.2126 * single[i * 3] + 0.7152 * single[i * 3 + 1] + 0.0722 * single[i * 3 + 2];
        assert_true(openness[i] >= 0 && openness[i] <= 1);
    }
    LG_CHECK(lg_msg_quality(kept, "ms_to_single", &ms_to_single));
    assert_true(fabs(fluence / direct / ms_to_single - 1) < 1e-4);
    LG_EXPECT_ERROR(lg_msg_probes(kept, "flux", &count, &components, NULL), LG_ERROR_NOT_FOUND, "anisotropic");
    LG_EXPECT_ERROR(lg_msg_probes(kept, "radiance", &count, &components, NULL), LG_ERROR_INVALID_ARGUMENT,
                    "'radiance'");
    count = n + 1;
    components = 3;
    LG_EXPECT_ERROR(lg_msg_probes(kept, "position", &count, &components, position), LG_ERROR_INVALID_ARGUMENT,
                    "2048 x 3");
    LG_EXPECT_ERROR(lg_msg_probes(kept, NULL, &count, &components, NULL), LG_ERROR_INVALID_ARGUMENT, "field");
    LG_EXPECT_ERROR(lg_msg_probes(plain, "position", &count, &components, NULL), LG_ERROR_NOT_FOUND,
                    "keep_probes");
    free(position);
    free(phi);
    free(single);
    free(openness);
    lg_msg_release(kept);
    lg_msg_release(plain);
    kept = NULL;

    /* A forward phase: the directional fields, one light's low orders. */
    LG_CHECK(lg_params_set_int(p, "probes", 512));
    LG_CHECK(lg_params_set_string(p, "keep_probes", "on"));
    LG_CHECK(lg_msg_bake(ctx, g, NULL, p, &kept));
    flux = probe_field(kept, "flux", &n, &components);
    assert_true(n == 4 * 512 && components == 3);
    lookup_flux = probe_field(kept, "lookup_flux", &count, &components);
    share = probe_field(kept, "lookup_low_share", &count, &lights);
    assert_true(lights == 1);
    free(probe_field(kept, "low_flux", &count, &components));
    assert_true(components == 3 * lights);
    for (i = 0; i < n; ++i) {
        double ratio = 0;
        for (c = 0; c < 3; ++c) {
            measured_along += flux[i * 3 + c] * sun_direction[c];
            lookup_along += lookup_flux[i * 3 + c] * sun_direction[c];
            ratio += lookup_flux[i * 3 + c] * lookup_flux[i * 3 + c];
        }
        assert_true(ratio <= 1 + 1e-5);
        assert_true(share[i] >= 0 && share[i] <= 1);
    }
    print_message("probes' flux along the sun %.4f, the MSG's flux ratio along it %.4f (sums)\n", measured_along,
                  lookup_along);
    assert_true(measured_along > 0 && lookup_along > 0);
    free(flux);
    free(lookup_flux);
    free(share);
    LG_CHECK(lg_params_set_string(p, "keep_probes", "yes"));
    LG_EXPECT_ERROR(lg_msg_bake(ctx, g, NULL, p, &plain), LG_ERROR_INVALID_ARGUMENT, "'keep_probes'");
    lg_params_destroy(p);
    lg_msg_release(kept);
    lg_graph_release(g);
    lg_scene_release(forward);
}

/* Mean red multiple scattering of `s` with `m` seen from `distance` along unit `from` (towards the origin). */
static double mean_multiple(const lg_scene* s, const lg_msg* m, const double from[3], double distance, float* out) {
    const int W = 24, H = 18;
    lg_params* p = test_params();
    lg_camera* camera = NULL;
    lg_aov_buffer b = {LG_AOV_MULTIPLE, 0, out, 3, 3 * W};
    double sum = 0;
    int i;
    LG_CHECK(lg_params_set_float3(p, "position", from[0] * distance, from[1] * distance, from[2] * distance));
    LG_CHECK(lg_params_set_float3(p, "look_at", 0, 0, 0));
    LG_CHECK(lg_params_set_float(p, "fov", 35));
    LG_CHECK(lg_camera_create(ctx, p, &camera));
    lg_params_destroy(p);
    LG_CHECK(lg_render_tile(ctx, s, camera, m, NULL, W, H, 0, 0, W, H, &b, 1));
    for (i = 0; i < W * H; ++i) sum += out[i * 3];
    lg_camera_release(camera);
    return sum / (W * H);
}

/* With a forward-scattering phase the bake records the light's angular moments: seen looking
 * into the light (the camera downstream of the sun) the cloud's multiple scattering gains on
 * the view from the sun's side by far more than with the isotropic phase; the moments survive
 * the MSG cache bit for bit. Such a bake traces directional_probes (4) times the probes. */
static void anisotropic_multiple_scattering_follows_the_view(void** state) {
    const double n = sqrt(0.25 + 1 + 0.09);
    const double downstream[3] = {0.5 / n, -1 / n, -0.3 / n}, upstream[3] = {-0.5 / n, 1 / n, 0.3 / n};
    float* a = (float*)calloc(24 * 18 * 3, sizeof(float));
    float* b = (float*)calloc(24 * 18 * 3, sizeof(float));
    lg_scene* forward = scene_with(cloud, sun, "anisotropy", 0.85);
    lg_graph* g = graph_of(ctx, forward, 4, 0);
    lg_msg *m = NULL, *back = NULL;
    char path[1024];
    double isotropic_gain, forward_gain, probes = 0;
    lg_params* p = test_params();
    (void)state;
    /* A quarter of the default probes (the bake traces directional_probes times them): enough
     * for the view's gain, and the sanitizer builds' time stays bounded. */
    LG_CHECK(lg_params_set_int(p, "probes", 8192));
    LG_CHECK(lg_msg_bake(ctx, g, NULL, p, &m));
    LG_CHECK(lg_msg_quality(m, "probes", &probes));
    assert_true(probes == 4 * 8192);
    LG_CHECK(lg_params_set_int(p, "directional_probes", 1));
    LG_CHECK(lg_params_set_int(p, "probes", 1000));
    LG_CHECK(lg_msg_bake(ctx, g, NULL, p, &back));
    LG_CHECK(lg_msg_quality(back, "probes", &probes));
    assert_true(probes == 1000);
    lg_msg_release(back);
    back = NULL;
    LG_CHECK(lg_params_set_int(p, "directional_probes", 0));
    LG_EXPECT_ERROR(lg_msg_bake(ctx, g, NULL, p, &back), LG_ERROR_INVALID_ARGUMENT, "'directional_probes'");
    lg_params_destroy(p);
    isotropic_gain = mean_multiple(scene, msg, downstream, 4, a) / mean_multiple(scene, msg, upstream, 4, a);
    forward_gain = mean_multiple(forward, m, downstream, 4, a) / mean_multiple(forward, m, upstream, 4, a);
    print_message("downstream / upstream multiple scattering: isotropic %.3f, g = 0.85 %.3f\n", isotropic_gain,
                  forward_gain);
    assert_true(forward_gain > 2 * isotropic_gain);
    snprintf(path, sizeof path, "%s/cloud_forward_ms.vdb", test_tmp_dir());
    LG_CHECK(lg_msg_write(m, path));
    LG_CHECK(lg_msg_read(ctx, forward, path, &back));
    mean_multiple(forward, m, downstream, 4, a);
    mean_multiple(forward, back, downstream, 4, b);
    assert_memory_equal(a, b, sizeof(float) * 24 * 18 * 3);
    lg_msg_release(back);
    lg_msg_release(m);
    lg_graph_release(g);
    lg_scene_release(forward);
    free(a);
    free(b);
}

/* Calibration off gives the graph's own estimate: the same active voxels, values that differ
 * from the calibrated ones by a positive, finite factor; bad calibration parameters are errors. */
static void calibration_corrects_the_graph_estimate(void** state) {
    lg_params* p = test_params();
    lg_msg* raw = NULL;
    float a[GRID_N * GRID_N * GRID_N * 3], b[GRID_N * GRID_N * GRID_N * 3];
    double probes = -1;
    int i, differ = 0;
    double calibrated_voxel = 0, volume_voxel = 0;
    (void)state;
    /* Without probes the default grid is the original's 4 voxels; compare on the calibrated grid. */
    LG_CHECK(lg_msg_info(msg, &calibrated_voxel, NULL));
    LG_CHECK(lg_volume_voxel_size(cloud, &volume_voxel));
    LG_CHECK(lg_params_set_int(p, "grid_factor", (int)lround(calibrated_voxel / volume_voxel)));
    LG_CHECK(lg_params_set_string(p, "calibration", "off"));
    LG_CHECK(lg_msg_bake(ctx, graph, NULL, p, &raw));
    LG_CHECK(lg_msg_quality(raw, "probes", &probes));
    assert_true(probes == 0);
    sample_all(msg, LG_MSG_RAW, a);
    sample_all(raw, LG_MSG_RAW, b);
    for (i = 0; i < GRID_N * GRID_N * GRID_N * 3; ++i) {
        assert_true((a[i] == 0) == (b[i] == 0));
        if (b[i] == 0) continue;
        assert_true(isfinite(a[i] / b[i]) && a[i] / b[i] > 0);
        differ += a[i] != b[i];
    }
    assert_true(differ > 50);
    lg_msg_release(raw);
    LG_CHECK(lg_params_set_string(p, "calibration", "maybe"));
    LG_EXPECT_ERROR(lg_msg_bake(ctx, graph, NULL, p, &raw), LG_ERROR_INVALID_ARGUMENT, "'calibration'");
    LG_CHECK(lg_params_set_string(p, "calibration", "probes"));
    LG_CHECK(lg_params_set_string(p, "probe_weighting", "everywhere"));
    LG_EXPECT_ERROR(lg_msg_bake(ctx, graph, NULL, p, &raw), LG_ERROR_INVALID_ARGUMENT, "'probe_weighting'");
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_int(p, "probes", 4));
    LG_EXPECT_ERROR(lg_msg_bake(ctx, graph, NULL, p, &raw), LG_ERROR_INVALID_ARGUMENT, "'probes'");
    lg_params_destroy(p);
}

/* The default grid is as fine as the probes' correction: its voxel follows the probes' kernel in
 * world units, not the density's voxels (the same cloud at 64^3 and 128^3 gets about the same
 * grid, where a fixed factor would halve it), coarsens with fewer probes, and is 4 density voxels
 * without probes or as given. */
static double msg_voxel(const lg_scene* s, const char* name, int value, const char* choice) {
    lg_params* p = test_params();
    lg_graph* g = graph_of(ctx, s, 1, 200);
    lg_msg* m = NULL;
    double voxel = 0;
    if (name) LG_CHECK(lg_params_set_int(p, name, value));
    if (choice) LG_CHECK(lg_params_set_string(p, "calibration", choice));
    LG_CHECK(lg_msg_bake(ctx, g, NULL, p, &m));
    LG_CHECK(lg_msg_info(m, &voxel, NULL));
    lg_params_destroy(p);
    lg_msg_release(m);
    lg_graph_release(g);
    return voxel;
}

static void the_grid_follows_the_probes_kernel(void** state) {
    lg_volume* volumes[2] = {NULL, NULL};
    lg_scene* scenes[2] = {NULL, NULL};
    double h[2], coarse[2], fine, fixed, uncalibrated;
    int i;
    (void)state;
    for (i = 0; i < 2; ++i) {
        lg_params* p = test_params();
        LG_CHECK(lg_params_set_int(p, "resolution", 64 << i));
        LG_CHECK(lg_volume_create_procedural(ctx, "cloud", p, &volumes[i]));
        lg_params_destroy(p);
        LG_CHECK(lg_volume_voxel_size(volumes[i], &h[i]));
        scenes[i] = scene_with(volumes[i], sun, NULL, 0);
        coarse[i] = msg_voxel(scenes[i], "probes", 2048, NULL);
    }
    /* 2048 probes: a kernel radius near 0.36 world units, a grid of about 0.1 (3 and 7 voxels). */
    assert_true(coarse[0] >= 2 * h[0] && coarse[1] >= 4 * h[1]);
    assert_true(coarse[0] / coarse[1] > 0.75 && coarse[0] / coarse[1] < 1.34);
    fine = msg_voxel(scenes[1], "probes", 16384, NULL); /* 8x the probes: half the radius */
    assert_true(fine <= 0.6 * coarse[1] && fine >= h[1]);
    fixed = msg_voxel(scenes[1], "grid_factor", 4, NULL);
    assert_true(fabs(fixed - 4 * h[1]) < 1e-9 * h[1]);
    uncalibrated = msg_voxel(scenes[1], NULL, 0, "off");
    assert_true(fabs(uncalibrated - 4 * h[1]) < 1e-9 * h[1]);
    for (i = 0; i < 2; ++i) {
        lg_scene_release(scenes[i]);
        lg_volume_release(volumes[i]);
    }
}

/* A nearly transparent cloud scatters almost nothing twice: the bake is skipped (zero grid, a log
 * line) unless skip_below is 0. */
static void negligible_multiple_scattering_skips_the_bake(void** state) {
    lg_params* p = test_params();
    lg_scene* thin = NULL;
    lg_graph* g = NULL;
    lg_msg *skipped = NULL, *kept = NULL;
    float rgb[GRID_N * GRID_N * GRID_N * 3];
    double flag = -1, ratio = -1;
    int i, nonzero = 0;
    (void)state;
    LG_CHECK(lg_params_set_float(p, "density_scale", 0.01));
    LG_CHECK(lg_scene_create(ctx, cloud, &sun, 1, p, &thin));
    lg_params_destroy(p);
    g = graph_of(ctx, thin, 2, 0);
    LG_CHECK(lg_msg_bake(ctx, g, NULL, NULL, &skipped));
    LG_CHECK(lg_msg_quality(skipped, "skipped", &flag));
    LG_CHECK(lg_msg_quality(skipped, "ms_to_single", &ratio));
    assert_true(flag == 1);
    assert_true(ratio > 0 && ratio < 0.01);
    sample_all(skipped, LG_MSG_RAW, rgb);
    for (i = 0; i < GRID_N * GRID_N * GRID_N * 3; ++i) assert_true(rgb[i] == 0.0f);
    p = test_params();
    LG_CHECK(lg_params_set_float(p, "skip_below", 0));
    LG_CHECK(lg_msg_bake(ctx, g, NULL, p, &kept));
    lg_params_destroy(p);
    LG_CHECK(lg_msg_quality(kept, "skipped", &flag));
    assert_true(flag == 0);
    sample_all(kept, LG_MSG_RAW, rgb);
    for (i = 0; i < GRID_N * GRID_N * GRID_N * 3; ++i) nonzero += rgb[i] > 0;
    assert_true(nonzero > 50);
    lg_msg_release(skipped);
    lg_msg_release(kept);
    lg_graph_release(g);
    lg_scene_release(thin);
}

/* ms_bounces > 0: traced bounces ending in the MSG. The same pixels whatever the tiling and the
 * thread count; other AOVs unchanged; the mean near the MSG-only estimate (both estimate the same
 * multiple scattering); out-of-range values refused. */
static void traced_bounces_are_deterministic_and_consistent(void** state) {
    const int W = 24, H = 18;
    lg_params* p = test_params();
    lg_camera* camera = NULL;
    lg_context* serial = NULL;
    float* full = (float*)calloc((size_t)W * H * 3, sizeof(float));
    float* rows = (float*)calloc((size_t)W * H * 3, sizeof(float));
    float* grid_only = (float*)calloc((size_t)W * H * 3, sizeof(float));
    float* single_a = (float*)calloc((size_t)W * H * 3, sizeof(float));
    float* single_b = (float*)calloc((size_t)W * H * 3, sizeof(float));
    double sum_traced = 0, sum_grid = 0;
    int i, y;
    (void)state;
    LG_CHECK(lg_params_set_float3(p, "position", 0, 0.2, 4));
    LG_CHECK(lg_params_set_float3(p, "look_at", 0, 0, 0));
    LG_CHECK(lg_params_set_float(p, "fov", 35));
    LG_CHECK(lg_camera_create(ctx, p, &camera));
    lg_params_destroy(p);
    LG_CHECK(lg_context_create(&serial));
    LG_CHECK(lg_context_set_threads(serial, 1));
    p = test_params();
    LG_CHECK(lg_params_set_int(p, "samples", 64));
    {
        lg_aov_buffer b[2] = {{LG_AOV_MULTIPLE, 0, grid_only, 3, 3 * W}, {LG_AOV_SINGLE, 0, single_a, 3, 3 * W}};
        LG_CHECK(lg_render_tile(ctx, scene, camera, msg, p, W, H, 0, 0, W, H, b, 2));
    }
    LG_CHECK(lg_params_set_int(p, "ms_bounces", 2));
    {
        lg_aov_buffer b[2] = {{LG_AOV_MULTIPLE, 0, full, 3, 3 * W}, {LG_AOV_SINGLE, 0, single_b, 3, 3 * W}};
        LG_CHECK(lg_render_tile(ctx, scene, camera, msg, p, W, H, 0, 0, W, H, b, 2));
    }
    for (y = 0; y < H; ++y) {
        lg_aov_buffer one = {LG_AOV_MULTIPLE, 0, rows + (size_t)y * W * 3, 3, 3 * W};
        LG_CHECK(lg_render_tile(serial, scene, camera, msg, p, W, H, 0, y, W, 1, &one, 1));
    }
    assert_memory_equal(full, rows, sizeof(float) * W * H * 3);
    assert_memory_equal(single_a, single_b, sizeof(float) * W * H * 3);
    for (i = 0; i < W * H * 3; ++i) {
        assert_true(isfinite(full[i]) && full[i] >= 0);
        sum_traced += full[i];
        sum_grid += grid_only[i];
    }
    assert_true(sum_grid > 0);
    assert_true(fabs(sum_traced / sum_grid - 1) < 0.3);
    LG_CHECK(lg_params_set_int(p, "ms_bounces", 65));
    {
        lg_aov_buffer one = {LG_AOV_MULTIPLE, 0, full, 3, 3 * W};
        LG_EXPECT_ERROR(lg_render_tile(ctx, scene, camera, msg, p, W, H, 0, 0, W, H, &one, 1),
                        LG_ERROR_INVALID_ARGUMENT, "'ms_bounces'");
    }
    lg_params_destroy(p);
    lg_context_release(serial);
    lg_camera_release(camera);
    free(full);
    free(rows);
    free(grid_only);
    free(single_a);
    free(single_b);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(graphs_meet_their_contract),
        cmocka_unit_test(diffusion_conserves_energy),
        cmocka_unit_test(no_light_and_no_emission_give_a_zero_grid),
        cmocka_unit_test(grid_is_linear_in_light_intensity),
        cmocka_unit_test(bakes_are_bit_identical_across_threads_and_runs),
        cmocka_unit_test(batched_lookup_equals_scalar),
        cmocka_unit_test(split_bakes_merge_bit_identically),
        cmocka_unit_test(cache_round_trip_is_exact),
        cmocka_unit_test(disconnected_islands_stay_finite),
        cmocka_unit_test(every_iteration_gets_its_points),
        cmocka_unit_test(spacing_never_collapses),
        cmocka_unit_test(boundary_vertices_are_lit_and_zero_channels_are_finite),
        cmocka_unit_test(one_and_a_thousand_iterations_work),
        cmocka_unit_test(rendering_adds_multiple_scattering),
        cmocka_unit_test(graph_and_bake_can_be_cancelled),
        cmocka_unit_test(probes_report_the_bake_quality),
        cmocka_unit_test(kept_probes_are_the_bakes_own),
        cmocka_unit_test(anisotropic_multiple_scattering_follows_the_view),
        cmocka_unit_test(calibration_corrects_the_graph_estimate),
        cmocka_unit_test(the_grid_follows_the_probes_kernel),
        cmocka_unit_test(negligible_multiple_scattering_skips_the_bake),
        cmocka_unit_test(traced_bounces_are_deterministic_and_consistent),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
