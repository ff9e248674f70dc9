// The dense copy of the density that hosts' MSG lookups and every ray read (DenseFloatGrid,
// through DensitySampler for rays) gives the tree sampler's values bit for bit: inside bricks,
// across bricks, in active tiles, in the background and outside its box; and it declines grids
// larger than its limit, where DensitySampler reads the tree.
#include <cstring>
#include <random>

#include <openvdb/openvdb.h>

extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
}

#include "volume/vdb_access.h"

namespace {

openvdb::FloatGrid::Ptr makeGrid(bool tiles = true) {
    auto grid = openvdb::FloatGrid::create(0.0f);
    auto accessor = grid->getAccessor();
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> value(0.0f, 2.0f);
    for (int x = -20; x < 21; ++x)  // a rough ball, off the brick lattice
        for (int y = -13; y < 30; ++y)
            for (int z = -9; z < 17; ++z)
                if ((x - 1) * (x - 1) + (y - 8) * (y - 8) + (z - 3) * (z - 3) < 18 * 18) accessor.setValue({x, y, z}, value(rng));
    if (!tiles) return grid;
    grid->tree().addTile(2, openvdb::Coord(128, 0, 0), 0.7f, /*active=*/true);   // a 128^3 active tile
    grid->tree().addTile(1, openvdb::Coord(64, 64, 64), 0.25f, /*active=*/false); // an inactive brick-sized tile
    return grid;
}

void dense_equals_the_tree_sampler(void** state) {
    (void)state;
    const auto grid = makeGrid();
    const auto dense = lg::DenseFloatGrid::make(*grid, 64 << 20);
    assert_non_null(dense.get());
    const lg::GridSampler tree(*grid);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> x(-30, 270), y(-25, 140), z(-20, 140);
    std::uniform_int_distribution<int> pick(0, 3);
    size_t nonzero = 0, crossing = 0;
    for (int n = 0; n < 400000; ++n) {
        openvdb::Vec3d u(x(rng), y(rng), z(rng));
        if (pick(rng) == 0) u.x() = std::floor(u.x() / 8) * 8 + 7.5;  // stencils across bricks
        const openvdb::Coord ijk = openvdb::Coord::floor(u);
        const float a = tree.sample(u), b = dense->sample(dense->prefetch(ijk), ijk, u);
        if (std::memcmp(&a, &b, sizeof a) != 0) fail_msg("(%g, %g, %g): tree %.9g, dense %.9g", u.x(), u.y(), u.z(), a, b);
        const float c = dense->sample(dense->stencil(ijk), ijk, u);
        if (std::memcmp(&a, &c, sizeof a) != 0) fail_msg("(%g, %g, %g): tree %.9g, stencil %.9g", u.x(), u.y(), u.z(), a, c);
        nonzero += a != 0;
        crossing += !lg::GridSampler::stencilInBrick(ijk);
    }
    print_message("%zu of 400000 points non-zero, %zu stencils across bricks\n", nonzero, crossing);
    assert_true(nonzero > 40000);  // the points reach the ball and the tiles,
    assert_true(crossing > 80000);  // and both arithmetic paths
}

// Rays' sampler: the dense copy where the volume's box is small enough, else the tree; the
// same values either way.
void density_sampler_equals_the_tree_sampler(void** state) {
    (void)state;
    for (const bool tiles : {false, true}) {  // with the 128^3 tile the box is above the dense limit
        lg::VolumeGrids grids;
        grids.density = makeGrid(tiles);
        assert_true((grids.denseDensity() != nullptr) == !tiles);
        const lg::DensitySampler sampler(grids);
        const lg::GridSampler tree(*grids.density);
        std::mt19937 rng(13);
        std::uniform_real_distribution<double> x(-23, 24), y(-16, 33), z(-12, 20);  // the ball and a margin
        size_t nonzero = 0;
        for (int n = 0; n < 200000; ++n) {
            const openvdb::Vec3d u(x(rng), y(rng), z(rng));
            const float a = tree.sample(u), b = sampler.sample(u);
            if (std::memcmp(&a, &b, sizeof a) != 0) fail_msg("(%g, %g, %g): tree %.9g, rays' sampler %.9g", u.x(), u.y(), u.z(), a, b);
            nonzero += a != 0;
        }
        assert_true(nonzero > 40000);
    }
}

void large_and_empty_grids_are_declined(void** state) {
    (void)state;
    const auto grid = makeGrid();
    assert_null(lg::DenseFloatGrid::make(*grid, 1e5).get());  // the box holds more
    assert_null(lg::DenseFloatGrid::make(*openvdb::FloatGrid::create(0.0f), 1e9).get());
}

}  // namespace

int main() {
    openvdb::initialize();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(dense_equals_the_tree_sampler),
        cmocka_unit_test(density_sampler_equals_the_tree_sampler),
        cmocka_unit_test(large_and_empty_grids_are_declined),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
