// The calibration's spreading of heavy-tailed probes (msg/calibration.h, smoothHeavyTails): a
// lattice of probes of fluence 1 with a few rare walks hundreds of times larger, as a peaked
// phase gives. The outliers are brought down to the cap, what they lose is spread over a wider
// kernel with the sum over the probes kept, and probes without outliers near are left alone.
#include <cmath>
#include <vector>

#include "core/context.h"
#include "msg/calibration.h"

extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>
}

namespace {

constexpr int kSide = 24;          // probes along each axis of the unit cube
constexpr double kRadius = 0.1;    // the correction's kernel radius
constexpr size_t kLights = 1;

// Probes on a jittered lattice, fluence 1 (both walks), flux and one light's low orders.
lg::ProbeSet lattice() {
    lg::ProbeSet set;
    set.lights = kLights;
    for (int z = 0; z < kSide; ++z)
        for (int y = 0; y < kSide; ++y)
            for (int x = 0; x < kSide; ++x) {
                const double j = 0.3 * std::sin(double(x * 7 + y * 13 + z * 29));  // deterministic jitter
                set.positions.push_back(lg::Vec3{(x + 0.5 + j) / kSide, (y + 0.5 - j) / kSide, (z + 0.5) / kSide});
                set.first.push_back(lg::Rgb(1.0f));
                set.second.push_back(lg::Rgb(1.0f));
                set.direct.push_back(lg::Rgb(2.0f));
                set.flux.push_back(lg::Vec3{0.2, 0, 0});
                set.lowFluence.push_back(0.5f);
                set.lowFlux.push_back(lg::Vec3{0.1, 0, 0});
            }
    return set;
}

size_t indexOf(int x, int y, int z) { return size_t((z * kSide + y) * kSide + x); }

double totalFluence(const lg::ProbeSet& set) {
    double sum = 0;
    for (size_t p = 0; p < set.positions.size(); ++p) sum += 0.5 * (set.first[p] + set.second[p]).luminance();
    return sum;
}

void probes_without_tails_are_unchanged(void**) {
    const lg::Context context;
    const lg::ProbeSet in = lattice();
    const lg::ProbeSet out = lg::smoothHeavyTails(context, in, kRadius, lg::Vec3{0, 0, 0}, lg::Vec3{1, 1, 1});
    for (size_t p = 0; p < in.positions.size(); ++p) {
        assert_true(out.first[p].r == in.first[p].r && out.second[p].g == in.second[p].g);
        assert_true(out.flux[p].x == in.flux[p].x && out.lowFluence[p] == in.lowFluence[p]);
    }
}

void outliers_are_capped_and_their_excess_spread(void**) {
    const lg::Context context;
    lg::ProbeSet in = lattice();
    // Two rare walks 500 times the rest, light arriving along −x (flux +x), near the cube's
    // centre; one probe in a far corner to check that nothing reaches it.
    const size_t outliers[] = {indexOf(10, 12, 12), indexOf(14, 11, 12)};
    for (size_t p : outliers) {
        in.first[p] = lg::Rgb(999.0f);  // the probe's mean is 500
        in.flux[p] = lg::Vec3{250, 0, 0};
        in.lowFluence[p] = 200.0f;
        in.lowFlux[p] = lg::Vec3{150, 0, 0};
    }
    const lg::ProbeSet out = lg::smoothHeavyTails(context, in, kRadius, lg::Vec3{0, 0, 0}, lg::Vec3{1, 1, 1});

    // The sum over the probes is kept.
    assert_true(std::fabs(totalFluence(out) / totalFluence(in) - 1) < 1e-4);
    for (size_t p : outliers) {
        // Kept: at most 20 times the neighbours' mean (1, and a little of the other outlier's
        // tail within reach), with the spread tail on top; every value scaled alike.
        const double phi = 0.5 * (out.first[p] + out.second[p]).luminance();
        assert_true(phi < 24 && phi > 20);
        const double keep = out.lowFluence[p] / in.lowFluence[p];
        assert_true(std::fabs(out.flux[p].x / in.flux[p].x - keep) < 0.01 * keep + 0.01);
        // Both walks carry the same spread tail: their difference is scaled, not shifted.
        assert_true(out.first[p].r - out.second[p].r < in.first[p].r - in.second[p].r);
    }
    // Around them, the probes gain what the outliers lost (their flux along +x too), and the
    // gain falls with distance.
    const size_t near = indexOf(12, 12, 12), farther = indexOf(12, 12, 18), corner = indexOf(1, 1, 1);
    const double gainNear = 0.5 * (out.first[near] + out.second[near]).luminance() - 1;
    const double gainFarther = 0.5 * (out.first[farther] + out.second[farther]).luminance() - 1;
    assert_true(gainNear > 0.05 && gainFarther > 0 && gainFarther < gainNear);
    assert_true(out.flux[near].x > in.flux[near].x && out.lowFluence[near] > in.lowFluence[near]);
    assert_true(out.first[corner].r == in.first[corner].r && out.flux[corner].x == in.flux[corner].x);
}

}  // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(probes_without_tails_are_unchanged),
        cmocka_unit_test(outliers_are_capped_and_their_excess_spread),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
