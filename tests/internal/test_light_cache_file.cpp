// Light-cache files (lg_scene_write_light_caches) altered with OpenVDB, then read back: a grid
// holding more nodes than its lattice can is refused, naming them, before OpenVDB reads its
// values (the reader's allocation is bounded by the scene, not by the file); the file as
// written still reads. Public API plus OpenVDB to rewrite the file.
#include <openvdb/openvdb.h>

extern "C" {
#include "../c/test_util.h"
}

namespace {

void a_grid_larger_than_its_lattice_is_refused_before_it_is_read(void** state) {
    (void)state;
    lg_context* ctx = nullptr;
    lg_volume* cloud = nullptr;
    lg_light* sun = nullptr;
    lg_scene* scene = nullptr;
    LG_CHECK(lg_context_create(&ctx));
    lg_params* p = test_params();
    LG_CHECK(lg_params_set_int(p, "resolution", 32));
    LG_CHECK(lg_volume_create_procedural(ctx, "cloud", p, &cloud));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float3(p, "direction", 0.3, -1, 0.2));
    LG_CHECK(lg_light_create(ctx, "distant", p, &sun));
    lg_params_destroy(p);
    LG_CHECK(lg_scene_create(ctx, cloud, &sun, 1, nullptr, &scene));
    const std::string path = std::string(test_tmp_dir()) + "/light_caches_written.vdb";
    const std::string grown = std::string(test_tmp_dir()) + "/light_caches_grown.vdb";
    LG_CHECK(lg_scene_write_light_caches(ctx, scene, nullptr, path.c_str()));
    LG_CHECK(lg_scene_read_light_caches(ctx, scene, path.c_str()));

    // The same file with one more voxel far outside the lattice: new leaf and internal nodes.
    openvdb::initialize();
    openvdb::io::File in(path);
    in.open();
    openvdb::GridPtrVecPtr grids = in.getGrids();
    openvdb::MetaMap::Ptr meta = in.getMetadata();
    in.close();
    assert_int_equal(grids->size(), 1);
    auto depth = openvdb::gridPtrCast<openvdb::FloatGrid>((*grids)[0]);
    assert_non_null(depth.get());
    const openvdb::Index64 leaves = depth->tree().leafCount();
    depth->tree().setValue(openvdb::Coord(9000, 0, 0), 1.0f);
    assert_true(depth->tree().leafCount() == leaves + 1);
    openvdb::io::File out(grown);
    out.write(*grids, *meta);
    out.close();
    LG_EXPECT_ERROR(lg_scene_read_light_caches(ctx, scene, grown.c_str()), LG_ERROR_FORMAT, "more than a grid on its");
    LG_EXPECT_ERROR(lg_scene_read_light_caches(ctx, scene, grown.c_str()), LG_ERROR_FORMAT, "light_cache_0");

    lg_scene_release(scene);
    lg_light_release(sun);
    lg_volume_release(cloud);
    lg_context_release(ctx);
}

}  // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_grid_larger_than_its_lattice_is_refused_before_it_is_read),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
