// The flat walk over a mask's occupied bricks (volume/brick_spans.h) finds the runs OpenVDB's
// leaf-level VolumeRayIntersector finds, on random rays through a mask of leaves, active tiles
// and holes: rays from outside and from inside, along the axes and not, cut short by tmax.
#include <cmath>
#include <random>
#include <vector>

#include <openvdb/openvdb.h>
#include <openvdb/tools/RayIntersector.h>

extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
}

#include "volume/brick_spans.h"

namespace {

using Intersector = openvdb::tools::VolumeRayIntersector<openvdb::BoolGrid, 0>;

openvdb::BoolGrid::Ptr makeMask() {
    auto mask = openvdb::BoolGrid::create(false);
    auto accessor = mask->getAccessor();
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> coordinate(-40, 60);
    for (int n = 0; n < 400; ++n)  // scattered voxels: leaves, some adjacent, most not
        accessor.setValueOn(openvdb::Coord(coordinate(rng), coordinate(rng), coordinate(rng)));
    for (int x = -8; x < 24; ++x)  // a solid block of leaves with a hole through it
        for (int y = 0; y < 16; ++y)
            for (int z = 0; z < 32; ++z)
                if (!(x >= 0 && x < 8 && z >= 8 && z < 16)) accessor.setValueOn(openvdb::Coord(x, y, z));
    mask->tree().addTile(1, openvdb::Coord(64, 0, 0), true, /*active=*/true);    // an active brick-sized tile
    mask->tree().addTile(1, openvdb::Coord(-64, 0, 0), true, /*active=*/false);  // an inactive one: empty
    return mask;
}

std::vector<std::pair<double, double>> openvdbRuns(Intersector& intersector, const openvdb::math::Ray<double>& ray) {
    std::vector<std::pair<double, double>> runs;
    if (!intersector.setIndexRay(ray)) return runs;
    double t0, t1;
    while (intersector.march(t0, t1)) runs.push_back({t0, t1});
    return runs;
}

std::vector<std::pair<double, double>> brickRuns(lg::BrickSpanWalk& walk, const openvdb::math::Ray<double>& ray) {
    std::vector<std::pair<double, double>> runs;
    if (!walk.start(ray.eye(), ray.dir(), ray.t0(), ray.t1())) return runs;
    double t0, t1;
    while (walk.next(t0, t1)) runs.push_back({t0, t1});
    return runs;
}

void brick_runs_equal_openvdb_runs(void** state) {
    (void)state;
    const auto mask = makeMask();
    const auto bricks = lg::BrickOccupancy::make(*mask, 1e9);
    assert_non_null(bricks.get());
    Intersector intersector(*mask);
    lg::BrickSpanWalk walk(*bricks);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> position(-90, 110), unit(-1, 1), length(5, 300);
    std::uniform_int_distribution<int> kind(0, 3);
    size_t rays = 0, runs = 0;
    for (int n = 0; n < 20000; ++n) {
        openvdb::Vec3d eye(position(rng), position(rng), position(rng));
        openvdb::Vec3d dir(unit(rng), unit(rng), unit(rng));
        if (kind(rng) == 0) dir = openvdb::Vec3d(0, 0, 0), dir[n % 3] = n % 2 ? 1 : -1;  // along an axis
        if (kind(rng) == 0) eye = openvdb::Vec3d(4.5, 8.5, 12.5);                        // inside the hole's block
        if (dir.length() < 1e-3) continue;
        dir.normalize();
        const double tmax = kind(rng) == 0 ? length(rng) : 1e6;
        const openvdb::math::Ray<double> ray(eye, dir, 0, tmax);
        const auto expected = openvdbRuns(intersector, ray), found = brickRuns(walk, ray);
        if (expected.size() != found.size())
            fail_msg("ray %d: %zu runs, OpenVDB %zu", n, found.size(), expected.size());
        for (size_t r = 0; r < found.size(); ++r)
            for (const auto& [a, b] : {std::pair{found[r].first, expected[r].first}, std::pair{found[r].second, expected[r].second}})
                if (std::fabs(a - b) > 1e-6 * (1 + std::fabs(b))) fail_msg("ray %d run %zu: %.12g against OpenVDB's %.12g", n, r, a, b);
        rays += !found.empty();
        runs += found.size();
    }
    print_message("%zu rays met the mask, %zu runs\n", rays, runs);
    assert_true(rays > 3000);
    assert_true(runs > rays);  // rays meet several runs: the holes between them are found
}

void rays_that_are_not_finite_meet_nothing(void** state) {
    (void)state;
    const auto bricks = lg::BrickOccupancy::make(*makeMask(), 1e9);
    lg::BrickSpanWalk walk(*bricks);
    const double nan = std::nan(""), inf = HUGE_VAL;
    assert_false(walk.start({nan, 1, 1}, {1, 0, 0}, 0, 1e6));
    assert_false(walk.start({4, 8, 12}, {0, nan, 0}, 0, 1e6));
    assert_false(walk.start({inf, 8, 12}, {-1, 0, 0}, 0, 1e6));
    assert_false(walk.start({4, 8, 12}, {1, 0, 0}, 0, nan));
    assert_true(walk.start({4, 8, 12}, {1, 0, 0}, 0, inf));  // an endless ray is fine
}

void empty_and_huge_masks_are_declined(void** state) {
    (void)state;
    assert_null(lg::BrickOccupancy::make(*openvdb::BoolGrid::create(false), 1e9).get());
    assert_null(lg::BrickOccupancy::make(*makeMask(), 100).get());  // its box holds more bricks
}

}  // namespace

int main() {
    openvdb::initialize();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(brick_runs_equal_openvdb_runs),
        cmocka_unit_test(rays_that_are_not_finite_meet_nothing),
        cmocka_unit_test(empty_and_huge_masks_are_declined),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
