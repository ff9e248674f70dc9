// The calibration's kernel sums on a lattice (msg/kernel_lattice.h) against the direct sums of
// the kernel it stands for, exp(−d² / twoSigma2) cut at its radius: the same mass and variance
// for one point, the same sums over a scattered field, and a point's weight in its own sum.
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "msg/kernel_lattice.h"

extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>
}

namespace {

constexpr double kRadius = 0.2;
const double kTwoSigma2 = -kRadius * kRadius / std::log(0.1);  // weight 0.1 at the radius

double direct(double d2) { return d2 < kRadius * kRadius ? std::exp(-d2 / kTwoSigma2) : 0.0; }

// One unit splatted between lattice nodes: the sums around it integrate to the kernel's mass
// and spread as its variance along each axis (within 2%). With the ball's mass and variance but
// no hard edge the chain peaks higher than w's 1 (1.39 here): the fit's leave-one-out takes a
// probe's own weight from selfWeight, not 1.
void one_point_keeps_mass_and_variance(void**) {
    const lg::Context context;
    const lg::Vec3 lo(-0.5, -0.5, -0.5), hi(0.5, 0.5, 0.5), at(0.013, -0.021, 0.007);
    lg::KernelLattice lattice(lo, hi, kRadius, kTwoSigma2, 1, 1e7);
    const std::vector<float> one(1, 1.0f);
    lattice.splat(at, one.data());
    lattice.blur(context);
    constexpr int kN = 64;
    const double cell = 2 * kRadius * 1.2 / kN;
    double massLattice = 0, massDirect = 0, varianceLattice = 0, varianceDirect = 0;
    for (int k = 0; k < kN; ++k)
        for (int j = 0; j < kN; ++j)
            for (int i = 0; i < kN; ++i) {
                const lg::Vec3 d((i + 0.5) * cell - 1.2 * kRadius, (j + 0.5) * cell - 1.2 * kRadius,
                                 (k + 0.5) * cell - 1.2 * kRadius);
                float v;
                lattice.gather(at + d, &v);
                massLattice += v;
                varianceLattice += v * d.x * d.x;
                const double w = direct(lg::dot(d, d));
                massDirect += w;
                varianceDirect += w * d.x * d.x;
            }
    varianceLattice /= massLattice;
    varianceDirect /= massDirect;
    assert_true(std::fabs(massLattice / massDirect - 1) < 0.02);
    assert_true(std::fabs(varianceLattice / varianceDirect - 1) < 0.02);
    float peak;
    lattice.gather(at, &peak);
    if (!(peak > 1.0f && peak < 1.6f)) fail_msg("peak %g", double(peak));
    // Nothing beyond the radius along an axis (the blur's cut), plus the trilinear reach.
    float far;
    lattice.gather(at + lg::Vec3(kRadius + 2 * lattice.spacing(), 0, 0), &far);
    assert_true(far == 0.0f);
}

// A scattered field: the lattice's sums at random points match the direct sums within a few
// percent where many points are under the kernel, for a smooth and a linear field.
void scattered_sums_match_direct_sums(void**) {
    const lg::Context context;
    const lg::Vec3 lo(0, 0, 0), hi(1, 1, 1);
    lg::RandomStream rng(11);
    std::vector<lg::Vec3> points(20000);
    std::vector<float> values(points.size() * 2);
    for (size_t q = 0; q < points.size(); ++q) {
        points[q] = lg::Vec3(rng.uniform(), rng.uniform(), rng.uniform());
        values[2 * q] = 1;
        values[2 * q + 1] = float(1 + 2 * points[q].x + std::sin(6 * points[q].y));
    }
    lg::KernelLattice lattice(lo, hi, kRadius, kTwoSigma2, 2, 1e7);
    for (size_t q = 0; q < points.size(); ++q) lattice.splat(points[q], &values[2 * q]);
    lattice.blur(context);
    double worst = 0;
    for (int t = 0; t < 200; ++t) {
        const lg::Vec3 x(0.25 + 0.5 * rng.uniform(), 0.25 + 0.5 * rng.uniform(), 0.25 + 0.5 * rng.uniform());
        double sums[2] = {0, 0};
        for (size_t q = 0; q < points.size(); ++q) {
            const lg::Vec3 d = points[q] - x;
            const double w = direct(lg::dot(d, d));
            sums[0] += w * values[2 * q];
            sums[1] += w * values[2 * q + 1];
        }
        float got[2];
        lattice.gather(x, got);
        for (int c = 0; c < 2; ++c) worst = std::max(worst, std::fabs(got[c] / sums[c] - 1));
    }
    // ~600 points under the kernel: the two kernels' different shapes see different samples of
    // the same points, a few percent apart; a wrong mass or width would be tens of percent.
    if (worst > 0.06) fail_msg("lattice sums off the direct sums by %.3f", worst);
}

// selfWeight(x) is what a unit splatted at x returns at x.
void self_weight_is_a_points_own_return(void**) {
    const lg::Context context;
    const lg::Vec3 lo(0, 0, 0), hi(1, 1, 1);
    for (const lg::Vec3& x : {lg::Vec3(0.5, 0.5, 0.5), lg::Vec3(0.317, 0.702, 0.051), lg::Vec3(0.999, 0.0, 0.45)}) {
        lg::KernelLattice lattice(lo, hi, kRadius, kTwoSigma2, 1, 1e7);
        const std::vector<float> one(1, 1.0f);
        lattice.splat(x, one.data());
        lattice.blur(context);
        float back;
        lattice.gather(x, &back);
        assert_true(std::fabs(lattice.selfWeight(x) - back) < 1e-5 * back);
    }
}

// A box too big for the node budget gets a coarser lattice, not more memory.
void node_budget_coarsens_the_lattice(void**) {
    const lg::KernelLattice fine(lg::Vec3(0, 0, 0), lg::Vec3(1, 1, 1), kRadius, kTwoSigma2, 1, 1e7);
    const lg::KernelLattice coarse(lg::Vec3(0, 0, 0), lg::Vec3(100, 100, 100), kRadius, kTwoSigma2, 1, 1e5);
    assert_true(std::fabs(fine.spacing() - kRadius / lg::KernelLattice::kCellsPerRadius) < 1e-12);
    assert_true(coarse.nodes() <= size_t(1e5));
    assert_true(coarse.spacing() > fine.spacing());
}

}  // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(one_point_keeps_mass_and_variance),
        cmocka_unit_test(scattered_sums_match_direct_sums),
        cmocka_unit_test(self_weight_is_a_points_own_return),
        cmocka_unit_test(node_budget_coarsens_the_lattice),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
