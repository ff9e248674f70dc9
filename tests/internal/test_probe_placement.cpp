// Where the bake's path-traced probes sit (msg/calibration.h, traceProbes): with visibility
// weighting, in proportion to density times the mean transmittance to outside over directions
// and channels; with mass weighting, to density alone. On a homogeneous ball both have closed
// radial forms, which the probes' radii are checked against bin by bin.
#include <cmath>
#include <vector>

// Before cmocka, whose fail() macro would shadow lg::fail.
#include "api/handles.h"
#include "lightgraph.h"
#include "msg/calibration.h"
#include "volume/march.h"
#include "scene/medium_walk.h"
#include "core/rng.h"

extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>
}

namespace {

constexpr int kSize = 128;            // voxels across the grid
constexpr double kCentre = 64;        // the ball's centre, in voxel indices
constexpr double kRadiusVoxels = 60;  // voxel centres within this are density 1
constexpr double kVoxel = 1.0 / kRadiusVoxels;  // the ball is one world unit in radius
// The sharp ball of the same mass: as many voxel centres lie within the radius as its volume
// holds voxels, and trilinear filtering keeps the mass. (Uniform draws stay in the active voxels'
// cells and miss the fade beyond them: ~0.006 of the probes short in the outer bin.)
constexpr double kBallRadius = 1;
constexpr int kBins = 8;
constexpr int kProbes = 16384;

lg_context* ctx = nullptr;
lg_volume* ball = nullptr;
lg_light* sun = nullptr;

int setup(void**) {
    if (lg_context_create(&ctx) != LG_OK) return -1;
    std::vector<float> density(size_t(kSize) * kSize * kSize, 0.0f);
    for (int k = 0; k < kSize; ++k)
        for (int j = 0; j < kSize; ++j)
            for (int i = 0; i < kSize; ++i) {
                const double x = i - kCentre, y = j - kCentre, z = k - kCentre;
                if (x * x + y * y + z * z <= kRadiusVoxels * kRadiusVoxels)
                    density[size_t(i) + size_t(kSize) * (size_t(j) + size_t(kSize) * size_t(k))] = 1.0f;
            }
    const double origin[3] = {-kCentre * kVoxel, -kCentre * kVoxel, -kCentre * kVoxel};
    if (lg_volume_create_dense(ctx, density.data(), nullptr, kSize, kSize, kSize, kVoxel, origin, &ball) != LG_OK)
        return -1;
    lg_params* p = nullptr;
    if (lg_params_create(&p) != LG_OK || lg_params_set_float3(p, "direction", 0, -1, 0) != LG_OK ||
        lg_light_create(ctx, "distant", p, &sun) != LG_OK)
        return -1;
    lg_params_destroy(p);
    return 0;
}

int teardown(void**) {
    lg_light_release(sun);
    lg_volume_release(ball);
    lg_context_release(ctx);
    return 0;
}

// The ball under extinction sigma (per world unit at density 1, per channel), albedo 1/2.
lg_scene* ballScene(const double sigma[3]) {
    lg_params* p = nullptr;
    lg_scene* scene = nullptr;
    assert_int_equal(lg_params_create(&p), LG_OK);
    assert_int_equal(lg_params_set_float3(p, "scattering", sigma[0] / 2, sigma[1] / 2, sigma[2] / 2), LG_OK);
    assert_int_equal(lg_params_set_float3(p, "absorption", sigma[0] / 2, sigma[1] / 2, sigma[2] / 2), LG_OK);
    assert_int_equal(lg_scene_create(ctx, ball, &sun, 1, p, &scene), LG_OK);
    lg_params_destroy(p);
    return scene;
}

// Mean over directions of e^{-σ d}, d the chord from radius r to the surface of a ball of
// radius a: d = -rμ + sqrt(a² - r²(1 - μ²)) for the direction's cosine μ to the outward radius.
double meanTransmittance(double r, double a, double sigma) {
    constexpr int kSteps = 400;
    double sum = 0;
    for (int s = 0; s < kSteps; ++s) {
        const double mu = -1 + 2 * (s + 0.5) / kSteps;
        sum += std::exp(-sigma * (-r * mu + std::sqrt(a * a - r * r * (1 - mu * mu))));
    }
    return sum / kSteps;
}

// The share of probes expected in each radial bin of the ball's radius / kBins:
// ∝ r² (mean over channels of the mean transmittance), or r² alone without visibility.
std::vector<double> expectedBins(const double sigma[3], bool visible) {
    const double radius = kBallRadius;
    constexpr int kSteps = 4000;
    std::vector<double> bins(kBins, 0.0);
    double total = 0;
    for (int s = 0; s < kSteps; ++s) {
        const double r = radius * (s + 0.5) / kSteps;
        double weight = r * r;
        if (visible) {
            double t = 0;
            for (int c = 0; c < 3; ++c) t += meanTransmittance(r, radius, sigma[c]) / 3;
            weight *= t;
        }
        bins[size_t(s * kBins / kSteps)] += weight;
        total += weight;
    }
    for (double& b : bins) b /= total;
    return bins;
}

// The probes' radial histogram against expectedBins: every bin within four binomial standard
// deviations (and a floor of 0.01 for the ball's voxelised surface).
void checkPlacement(const double sigma[3], bool visible) {
    lg_scene* scene = ballScene(sigma);
    lg::CalibrationSettings settings;
    settings.probes = kProbes;
    settings.visibleWeighting = visible;
    const lg::ProbeSet probes = lg::traceProbes(ctx->context, *scene->scene, settings);
    assert_int_equal(int(probes.positions.size()), kProbes);
    std::vector<double> observed(kBins, 0.0);
    for (const lg::Vec3& x : probes.positions) {
        const int bin = std::min(int(lg::length(x) / kBallRadius * kBins), kBins - 1);
        observed[size_t(bin)] += 1.0 / kProbes;
    }
    const std::vector<double> expected = expectedBins(sigma, visible);
    for (int b = 0; b < kBins; ++b) {
        const double e = expected[size_t(b)], tolerance = std::max(0.01, 4 * std::sqrt(e * (1 - e) / kProbes));
        if (std::fabs(observed[size_t(b)] - e) > tolerance)
            fail_msg("sigma (%g %g %g) %s: bin %d holds %.4f of the probes, expected %.4f +/- %.4f", sigma[0], sigma[1],
                     sigma[2], visible ? "visible" : "mass", b, observed[size_t(b)], e, tolerance);
    }
    lg_scene_release(scene);
}

void visible_probes_follow_density_times_transmittance(void**) {
    const double grey[3] = {4, 4, 4};
    checkPlacement(grey, true);
}

// Channels of different extinction: each channel's flights are kept with probability
// min σ / σ_c, so the mix is the mean of the channels' transmittances.
void visible_probes_average_the_channels(void**) {
    const double coloured[3] = {1, 4, 12};
    checkPlacement(coloured, true);
}

void mass_probes_follow_density(void**) {
    const double grey[3] = {4, 4, 4};
    checkPlacement(grey, false);
}

}  // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(visible_probes_follow_density_times_transmittance),
        cmocka_unit_test(visible_probes_average_the_channels),
        cmocka_unit_test(mass_probes_follow_density),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
