// lg_msg_write_with_emission, read back with OpenVDB: the file holds "ms", the density and
// "ms_emission", whose voxels are exactly the density's active voxels and whose values are
// lg_msg_sample's LG_MSG_EMISSION at their centres, bit for bit. Public API plus OpenVDB to read.
#include <openvdb/openvdb.h>

extern "C" {
#include "../c/test_util.h"
}

namespace {

void the_emission_grid_is_the_lookup_at_the_density_voxels(void** state) {
    (void)state;
    lg_context* ctx = nullptr;
    lg_volume* cloud = nullptr;
    lg_light* sun = nullptr;
    lg_scene* scene = nullptr;
    lg_graph* graph = nullptr;
    lg_msg* msg = nullptr;
    LG_CHECK(lg_context_create(&ctx));
    lg_params* p = test_params();
    LG_CHECK(lg_params_set_int(p, "resolution", 32));
    LG_CHECK(lg_volume_create_procedural(ctx, "cloud", p, &cloud));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float3(p, "direction", 0.3, -1, 0.2));
    LG_CHECK(lg_params_set_float(p, "intensity", 3));
    LG_CHECK(lg_light_create(ctx, "distant", p, &sun));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float(p, "density_scale", 8));
    LG_CHECK(lg_scene_create(ctx, cloud, &sun, 1, p, &scene));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_int(p, "iterations", 3));
    LG_CHECK(lg_graph_create(ctx, scene, p, &graph));
    lg_params_destroy(p);
    LG_CHECK(lg_msg_bake(ctx, graph, nullptr, nullptr, &msg));

    const std::string path = std::string(test_tmp_dir()) + "/msg_with_emission.vdb";
    LG_CHECK(lg_msg_write_with_emission(msg, path.c_str()));
    LG_EXPECT_ERROR(lg_msg_write_with_emission(nullptr, path.c_str()), LG_ERROR_INVALID_ARGUMENT, "msg");
    LG_EXPECT_ERROR(lg_msg_write_with_emission(msg, "/nonexistent/dir/x.vdb"), LG_ERROR_IO, "cannot write");

    openvdb::io::File file(path);
    file.open();
    assert_true(file.hasGrid("ms"));
    auto density = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
    auto emission = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("ms_emission"));
    file.close();
    assert_non_null(density.get());
    assert_non_null(emission.get());
    assert_true(emission->transform() == density->transform());
    assert_int_equal(emission->activeVoxelCount(), density->activeVoxelCount());
    assert_true(emission->tree().hasSameTopology(density->tree()));

    size_t lit = 0, checked = 0;
    for (auto v = emission->cbeginValueOn(); v; ++v, ++checked) {
        const openvdb::Vec3d world = emission->transform().indexToWorld(v.getCoord());
        const double x[3] = {world.x(), world.y(), world.z()};
        float rgb[3];
        LG_CHECK(lg_msg_sample(msg, LG_MSG_EMISSION, x, rgb));
        const openvdb::Vec3s e = *v;
        if (std::memcmp(rgb, e.asPointer(), sizeof rgb) != 0)
            fail_msg("voxel (%d, %d, %d): file %g %g %g, lookup %g %g %g", v.getCoord().x(), v.getCoord().y(),
                     v.getCoord().z(), e.x(), e.y(), e.z(), rgb[0], rgb[1], rgb[2]);
        lit += e.x() > 0;
    }
    assert_true(checked > 1000);
    assert_true(lit > checked / 4);  // the comparison is not between zeros

    lg_msg_release(msg);
    lg_graph_release(graph);
    lg_scene_release(scene);
    lg_light_release(sun);
    lg_volume_release(cloud);
    lg_context_release(ctx);
}

}  // namespace

int main() {
    openvdb::initialize();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(the_emission_grid_is_the_lookup_at_the_density_voxels),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
