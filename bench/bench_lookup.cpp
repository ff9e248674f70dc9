// The emission lookup hosts call at every step of their own marching: lg_msg_sample_batch per
// quantity on one thread, against OpenVDB's own trilinear BoxSampler on the same "ms" grid
// (read back from the file lg_msg_write makes), 4 M random points in the volume's box, best of
// three each in the same run. Prints points per second and the ratio to OpenVDB.
// Usage: bench_lookup [DIR for the .vdb]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include "bench_util.h"

namespace {

template <typename F>
double bestOfThree(F&& f) {
    double best = 1e30;
    for (int run = 0; run < 3; ++run) {
        const auto t0 = std::chrono::steady_clock::now();
        f();
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return best;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string dir = argc > 1 ? argv[1] : ".";
    const std::string path = dir + "/bench_lookup_msg.vdb";
    constexpr size_t kPoints = size_t(4) << 20;
    lg_context* ctx = nullptr;
    lg_volume* cloud = nullptr;
    lg_light* sun = nullptr;
    lg_scene* scene = nullptr;
    lg_graph* graph = nullptr;
    lg_msg* msg = nullptr;
    lg_params* p = nullptr;
    CHECK(lg_context_create(&ctx));
    CHECK(lg_context_set_threads(ctx, 1));
    CHECK(lg_volume_create_procedural(ctx, "cloud", nullptr, &cloud));
    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_float3(p, "direction", 0.6, -0.55, -0.45));
    CHECK(lg_params_set_float(p, "intensity", 7));
    CHECK(lg_light_create(ctx, "distant", p, &sun));
    lg_params_destroy(p);
    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_float(p, "density_scale", 8));
    CHECK(lg_scene_create(ctx, cloud, &sun, 1, p, &scene));
    lg_params_destroy(p);
    CHECK(lg_params_create(&p));
    CHECK(lg_params_set_int(p, "iterations", 8));
    CHECK(lg_graph_create(ctx, scene, p, &graph));
    lg_params_destroy(p);
    CHECK(lg_msg_bake(ctx, graph, nullptr, nullptr, &msg));
    CHECK(lg_msg_write(msg, path.c_str()));

    double lo[3], hi[3];
    CHECK(lg_volume_bounds(cloud, lo, hi));
    std::vector<float> points(3 * kPoints), out(3 * kPoints);
    std::mt19937 rng(7);
    for (size_t i = 0; i < kPoints; ++i)
        for (int a = 0; a < 3; ++a)
            points[3 * i + a] = float(lo[a] + (hi[a] - lo[a]) * std::uniform_real_distribution<double>()(rng));

    openvdb::initialize();
    openvdb::io::File file(path);
    file.open();
    const auto grid = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("ms"));
    file.close();
    float checksum = 0;
    const double theirs = bestOfThree([&] {
        const auto accessor = grid->getConstAccessor();
        const openvdb::math::Transform& xform = grid->transform();
        for (size_t i = 0; i < kPoints; ++i) {
            const openvdb::Vec3d w(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
            const openvdb::Vec3s v = openvdb::tools::BoxSampler::sample(accessor, xform.worldToIndex(w));
            out[3 * i] = v.x();
        }
    });
    for (size_t i = 0; i < kPoints; i += 4096) checksum += out[3 * i];

    std::printf("host emission lookup, one thread, %zu random points in the volume's box\n", kPoints);
    std::printf("%-34s %8.2f M/s\n", "OpenVDB BoxSampler on the ms grid", kPoints / theirs / 1e6);
    const struct {
        lg_msg_quantity quantity;
        const char* name;
    } quantities[] = {{LG_MSG_RAW, "RAW"}, {LG_MSG_RADIANCE, "RADIANCE"}, {LG_MSG_EMISSION, "EMISSION"}};
    for (const auto& q : quantities) {
        const double ours = bestOfThree([&] {
            CHECK(lg_msg_sample_batch(msg, q.quantity, kPoints, points.data(), 3, out.data(), 3));
        });
        std::printf("lg_msg_sample_batch %-14s %8.2f M/s  (%.2fx OpenVDB)\n", q.name, kPoints / ours / 1e6,
                    theirs / ours);
    }
    std::printf("(checksum %g)\n", double(checksum));
    std::remove(path.c_str());
    lg_msg_release(msg);
    lg_graph_release(graph);
    lg_scene_release(scene);
    lg_light_release(sun);
    lg_volume_release(cloud);
    lg_context_release(ctx);
    return 0;
}
