// Files LightGraph wrote (light caches, an MSG) rewritten with OpenVDB with one voxel far outside
// what they cover, then read back: the grid is refused, naming its nodes, before OpenVDB reads
// its values (what a reader allocates is bounded by the scene, not by the file); the files as
// written still read. An MSG's directional grids are also refused apart or out of range, and a
// light-cache file's environment cache of format 1. Public API plus OpenVDB to rewrite the files.
#include <algorithm>

#include <openvdb/openvdb.h>

extern "C" {
#include "../c/test_util.h"
}

namespace {

// `path` rewritten to `out` with `edit(grids, meta)` applied to its grids and file metadata
// (it may drop grids).
template <typename Edit>
void rewrite(const std::string& path, const std::string& out, Edit&& edit) {
    openvdb::io::File in(path);
    in.open();
    openvdb::GridPtrVecPtr grids = in.getGrids();
    openvdb::MetaMap::Ptr meta = in.getMetadata();
    in.close();
    edit(*grids, *meta);
    openvdb::io::File file(out);
    file.write(*grids, *meta);
    file.close();
}

// `path` rewritten to `grown` with one more voxel, far away, in grid `name`.
void growGrid(const std::string& path, const std::string& grown, const std::string& name) {
    rewrite(path, grown, [&](openvdb::GridPtrVec& grids, openvdb::MetaMap&) {
        bool found = false;
        for (const openvdb::GridBase::Ptr& grid : grids) {
            if (grid->getName() != name) continue;
            found = true;
            const openvdb::Index64 leaves = grid->baseTree().leafCount();
            if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(grid)) f->tree().setValue(openvdb::Coord(9000, 0, 0), 1.0f);
            if (auto v = openvdb::gridPtrCast<openvdb::Vec3SGrid>(grid))
                v->tree().setValue(openvdb::Coord(9000, 0, 0), openvdb::Vec3s(1.0f));
            assert_true(grid->baseTree().leafCount() == leaves + 1);
        }
        assert_true(found);
    });
}

// The tests' medium and light: a 32³ procedural cloud and a sun.
void cloudAndSun(lg_context* ctx, lg_volume** cloud, lg_light** sun) {
    lg_params* p = test_params();
    LG_CHECK(lg_params_set_int(p, "resolution", 32));
    LG_CHECK(lg_volume_create_procedural(ctx, "cloud", p, cloud));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_float3(p, "direction", 0.3, -1, 0.2));
    LG_CHECK(lg_light_create(ctx, "distant", p, sun));
    lg_params_destroy(p);
}

void grids_larger_than_their_scene_are_refused_before_they_are_read(void** state) {
    (void)state;
    lg_context* ctx = nullptr;
    lg_volume* cloud = nullptr;
    lg_light* sun = nullptr;
    lg_scene* scene = nullptr;
    LG_CHECK(lg_context_create(&ctx));
    cloudAndSun(ctx, &cloud, &sun);
    LG_CHECK(lg_scene_create(ctx, cloud, &sun, 1, nullptr, &scene));
    const std::string path = std::string(test_tmp_dir()) + "/light_caches_written.vdb";
    const std::string grown = std::string(test_tmp_dir()) + "/light_caches_grown.vdb";
    LG_CHECK(lg_scene_write_light_caches(ctx, scene, nullptr, path.c_str()));
    LG_CHECK(lg_scene_read_light_caches(ctx, scene, path.c_str()));

    // The same file with one more voxel far outside the lattice: new leaf and internal nodes.
    growGrid(path, grown, "light_cache_0");
    LG_EXPECT_ERROR(lg_scene_read_light_caches(ctx, scene, grown.c_str()), LG_ERROR_FORMAT, "more than a grid on its");
    LG_EXPECT_ERROR(lg_scene_read_light_caches(ctx, scene, grown.c_str()), LG_ERROR_FORMAT, "light_cache_0");

    // An MSG (with an anisotropic phase: its flux grid too) grown the same way.
    lg_scene* forward = nullptr;
    lg_graph* graph = nullptr;
    lg_msg* msg = nullptr;
    lg_params* p = test_params();
    LG_CHECK(lg_params_set_float(p, "anisotropy", 0.6));
    LG_CHECK(lg_scene_create(ctx, cloud, &sun, 1, p, &forward));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_int(p, "iterations", 2));
    LG_CHECK(lg_graph_create(ctx, forward, p, &graph));
    lg_params_destroy(p);
    p = test_params();
    LG_CHECK(lg_params_set_int(p, "probes", 256));
    LG_CHECK(lg_msg_bake(ctx, graph, nullptr, p, &msg));
    lg_params_destroy(p);
    const std::string written = std::string(test_tmp_dir()) + "/msg_written.vdb";
    const std::string grownMsg = std::string(test_tmp_dir()) + "/msg_grown.vdb";
    LG_CHECK(lg_msg_write(msg, written.c_str()));
    lg_msg* back = nullptr;
    LG_CHECK(lg_msg_read(ctx, forward, written.c_str(), &back));
    lg_msg_release(back);
    for (const char* name : {"ms", "ms_flux", "ms_flux_low_0", "ms_low_share_0"}) {
        growGrid(written, grownMsg, name);
        back = nullptr;
        LG_EXPECT_ERROR(lg_msg_read(ctx, forward, grownMsg.c_str(), &back), LG_ERROR_FORMAT, "over the volume's bounds");
        LG_EXPECT_ERROR(lg_msg_read(ctx, forward, grownMsg.c_str(), &back), LG_ERROR_FORMAT,
                        (std::string("grid '") + name + "'").c_str());
        assert_null(back);
    }
    // A light's low orders' share and flux come together and with ms_flux, and a share lies in [0, 1].
    const std::string edited = std::string(test_tmp_dir()) + "/msg_edited.vdb";
    rewrite(written, edited, [](openvdb::GridPtrVec& grids, openvdb::MetaMap&) {
        grids.erase(std::remove_if(grids.begin(), grids.end(), [](const auto& g) { return g->getName() == "ms_low_share_0"; }),
                    grids.end());
    });
    LG_EXPECT_ERROR(lg_msg_read(ctx, forward, edited.c_str(), &back), LG_ERROR_FORMAT, "come together");
    rewrite(written, edited, [](openvdb::GridPtrVec& grids, openvdb::MetaMap&) {
        for (const openvdb::GridBase::Ptr& g : grids)
            if (auto share = openvdb::gridPtrCast<openvdb::FloatGrid>(g); share && g->getName() == "ms_low_share_0")
                share->tree().beginValueOn().setValue(1.5f);
    });
    LG_EXPECT_ERROR(lg_msg_read(ctx, forward, edited.c_str(), &back), LG_ERROR_FORMAT, "not a share");
    assert_null(back);

    lg_msg_release(msg);
    lg_graph_release(graph);
    lg_scene_release(forward);
    lg_scene_release(scene);
    lg_light_release(sun);
    lg_volume_release(cloud);
    lg_context_release(ctx);
}

// A light-cache file's format rewritten to 1: its environment cache (an earlier, coarser gather)
// is refused; a file of format 1 with a distant light's cache alone still reads.
void environment_caches_of_format_1_are_refused(void** state) {
    (void)state;
    lg_context* ctx = nullptr;
    lg_volume* cloud = nullptr;
    lg_light* lights[2] = {nullptr, nullptr};
    lg_scene *both = nullptr, *sunOnly = nullptr;
    LG_CHECK(lg_context_create(&ctx));
    cloudAndSun(ctx, &cloud, &lights[0]);
    LG_CHECK(lg_light_create(ctx, "environment", nullptr, &lights[1]));
    LG_CHECK(lg_scene_create(ctx, cloud, lights, 2, nullptr, &both));
    LG_CHECK(lg_scene_create(ctx, cloud, lights, 1, nullptr, &sunOnly));
    const std::string dir = test_tmp_dir();
    const auto asFormat1 = [](openvdb::GridPtrVec&, openvdb::MetaMap& meta) {
        meta.removeMeta("lightgraph_light_cache_format");
        meta.insertMeta("lightgraph_light_cache_format", openvdb::Int32Metadata(1));
    };
    for (lg_scene* scene : {both, sunOnly}) {
        const std::string written = dir + "/caches_v2.vdb", old = dir + "/caches_v1.vdb";
        LG_CHECK(lg_scene_write_light_caches(ctx, scene, nullptr, written.c_str()));
        LG_CHECK(lg_scene_read_light_caches(ctx, scene, written.c_str()));
        rewrite(written, old, asFormat1);
        if (scene == both)
            LG_EXPECT_ERROR(lg_scene_read_light_caches(ctx, scene, old.c_str()), LG_ERROR_UNSUPPORTED,
                            "environment light cache of light-cache format 1");
        else
            LG_CHECK(lg_scene_read_light_caches(ctx, scene, old.c_str()));
    }
    lg_scene_release(both);
    lg_scene_release(sunOnly);
    lg_light_release(lights[0]);
    lg_light_release(lights[1]);
    lg_volume_release(cloud);
    lg_context_release(ctx);
}

}  // namespace

int main(void) {
    openvdb::initialize();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(grids_larger_than_their_scene_are_refused_before_they_are_read),
        cmocka_unit_test(environment_caches_of_format_1_are_refused),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
