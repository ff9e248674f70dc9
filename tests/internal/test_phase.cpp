// The phase function (scene/phase.h): Henyey–Greenstein lobes and their mix integrate to one,
// g = 0 is 1/(4π), the mean cosine is g, and sampling draws directions with the density that
// evaluate() gives (a histogram in cos θ against the closed-form CDF over each bin), the
// directional factor of multiply scattered light averages to one, and the low orders' factor is
// the phase convolved with light of its shape.
#include <cmath>
#include <vector>

extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>
}

#include "core/rng.h"
#include "scene/phase.h"

namespace {

// ∫ f(cos θ) dω = 2π ∫_{-1}^{1} f(μ) dμ, by the midpoint rule.
template <typename F>
double overSphere(F&& f, int n = 200000) {
    double sum = 0;
    for (int i = 0; i < n; ++i) sum += f(-1 + (i + 0.5) * 2.0 / n);
    return 2 * lg::kPi * sum * 2.0 / n;
}

// P(cos θ ≤ μ) of one lobe, in closed form: (1 − g²)/(2g) ((1 + g² − 2gμ)^{−1/2} − 1/(1 + g)).
double lobeCdf(double g, double mu) {
    if (g == 0) return (mu + 1) / 2;
    return (1 - g * g) / (2 * g) * (1 / std::sqrt(1 + g * g - 2 * g * mu) - 1 / (1 + g));
}
double cdf(const lg::Phase& p, double mu) {
    return (1 - p.backWeight) * lobeCdf(p.forward, mu) + p.backWeight * lobeCdf(p.back, mu);
}

const lg::Phase kPhases[] = {{0.85, 0, 0}, {-0.5, 0, 0}, {0.3, 0, 0}, {0.8, -0.4, 0.3}, {0.99, 0, 0}, {-0.99, 0, 0}};

void isotropic_is_one_over_four_pi(void**) {
    const lg::Phase iso;
    assert_true(iso.isotropic());
    for (double mu = -1; mu <= 1; mu += 0.25) assert_true(std::fabs(iso.evaluate(mu) - lg::kInv4Pi) < 1e-15);
    assert_true(iso.relativeToIsotropic(0.3) == 1.0f);
    assert_true((lg::Phase{0, 0, 0.5}).isotropic() && (lg::Phase{0.7, 0, 1}).isotropic());
    assert_false((lg::Phase{0.7, 0, 0}).isotropic() || (lg::Phase{0, -0.3, 0.5}).isotropic());
}

void lobes_integrate_to_one_with_mean_cosine_g(void**) {
    for (const lg::Phase& p : kPhases) {
        const double total = overSphere([&](double mu) { return p.evaluate(mu); }, 2000000);
        const double mean = overSphere([&](double mu) { return mu * p.evaluate(mu); }, 2000000);
        assert_true(std::fabs(total - 1) < 1e-4);
        assert_true(std::fabs(mean - p.meanCosine()) < 1e-4);
        // The closed-form CDF the sampling test uses is the integral of evaluate().
        const double belowZero = overSphere([&](double mu) { return mu < 0 ? p.evaluate(mu) : 0.0; }, 2000000);
        assert_true(std::fabs(belowZero - cdf(p, 0)) < 1e-4);
    }
    // g > 0 scatters forward: more density along the light's travel than against it.
    assert_true(lg::henyeyGreenstein(0.85, 1) > 100 * lg::henyeyGreenstein(0.85, -1));
}

void samples_follow_the_density(void**) {
    constexpr int kBins = 40, kSamples = 400000;
    const lg::Vec3 from = lg::normalize(lg::Vec3(0.3, -0.8, 0.52));
    for (const lg::Phase& p : kPhases) {
        lg::RandomStream rng(17);
        std::vector<int> histogram(kBins, 0);
        for (int i = 0; i < kSamples; ++i) {
            const double pick = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
            const lg::Vec3 to = p.sample(from, pick, u1, u2);
            assert_true(std::fabs(lg::length(to) - 1) < 1e-9);
            const double mu = lg::dot(from, to);
            ++histogram[std::min(kBins - 1, int((mu + 1) / 2 * kBins))];
        }
        for (int b = 0; b < kBins; ++b) {
            const double lo = -1 + 2.0 * b / kBins, hi = lo + 2.0 / kBins;
            const double expected = (cdf(p, hi) - cdf(p, lo)) * kSamples;
            const double sigma = std::sqrt(expected) + 1;
            assert_true(std::fabs(histogram[b] - expected) < 5 * sigma);
        }
    }
}

// The directional factor of multiply scattered light (the MSG lookup's view dependence): it
// averages to 1 over the sphere for every flux ratio, is 1 without flux, positive, peaks along
// the flux for forward lobes and against it for backward ones, and a two-lobe phase is the mix
// of its lobes' factors (not one lobe of the mean cosine).
void directional_factor_averages_to_one(void**) {
    for (const lg::Phase& p : kPhases) {
        if (p.isotropic()) continue;
        for (double m : {1e-6, 0.05, 0.3, 0.7, 1.0}) {
            // ω · F/φ = m c with c = ω · F̂; the mean over ω is ½ ∫ f dc.
            const double mean = overSphere([&](double c) { return p.directionalFactor(m, m * c); }, 200000) / (4 * lg::kPi);
            assert_true(std::fabs(mean - 1) < 1e-4);
            for (double c = -1; c <= 1; c += 0.125) assert_true(p.directionalFactor(m, m * c) > 0);
            if (p.backWeight == 0 && m > 0.01)
                assert_true((p.forward > 0) == (p.directionalFactor(m, m) > p.directionalFactor(m, -m)));
        }
        assert_true(std::fabs(p.directionalFactor(0, 0) - 1) < 1e-12);
    }
    const lg::Phase mix{0.8, -0.4, 0.3};
    const double m = 0.6, along = -0.5 * m;
    assert_true(std::fabs(mix.directionalFactor(m, along) - (0.7 * lg::Phase::lobeFactor(0.8, m, along) +
                                                             0.3 * lg::Phase::lobeFactor(-0.4, m, along))) < 1e-12);
    // Seen against the flux the backward lobe returns light one lobe of mean cosine ḡ would not.
    const lg::Phase single{mix.meanCosine(), 0, 0};
    assert_true(mix.directionalFactor(m, -m) > single.directionalFactor(m, -m));
}

// The low orders' factor is exact for light of the phase's own shape: light whose radiance is
// φ HG_m(ω'·F̂), scattered once more by the phase into ω, is 4π ∫ p(ω'·ω) HG_m(ω'·F̂) dω' times
// φ/(4π) — here by quadrature over ω' (midpoint rule in cos θ' and the azimuth) — and the factor
// is 1 without flux.
void low_order_factor_is_the_phase_convolved_with_its_light(void**) {
    constexpr int kCosines = 2000, kAzimuths = 1000;
    for (const lg::Phase& p : {lg::Phase{0.85, 0, 0}, lg::Phase{-0.5, 0, 0}, lg::Phase{0.3, 0, 0}, lg::Phase{0.8, -0.4, 0.3}}) {
        for (double m : {0.3, 0.7}) {
            for (double beta : {0.0, 1.0, 2.0, 3.1}) {  // the angle between ω and F̂ = z
                const double cb = std::cos(beta), sb = std::sin(beta);
                double sum = 0;
                for (int i = 0; i < kCosines; ++i) {
                    const double mu = -1 + (i + 0.5) * 2.0 / kCosines, s = std::sqrt(1 - mu * mu);
                    const double light = lg::henyeyGreenstein(m, mu);
                    for (int j = 0; j < kAzimuths; ++j) {
                        const double phi = (j + 0.5) * 2 * lg::kPi / kAzimuths;
                        const double scatter = s * std::cos(phi) * sb + mu * cb;  // ω' · ω, ω in the xz plane
                        sum += p.evaluate(scatter) * light;
                    }
                }
                const double exact = 4 * lg::kPi * sum * (2.0 / kCosines) * (2 * lg::kPi / kAzimuths);
                const double factor = p.lowOrderFactor(m, m * cb);
                assert_true(std::fabs(factor / exact - 1) < 0.01);
            }
        }
        assert_true(p.lowOrderFactor(0, 0) == 1);
    }
}

}  // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(isotropic_is_one_over_four_pi),
        cmocka_unit_test(lobes_integrate_to_one_with_mean_cosine_g),
        cmocka_unit_test(samples_follow_the_density),
        cmocka_unit_test(directional_factor_averages_to_one),
        cmocka_unit_test(low_order_factor_is_the_phase_convolved_with_its_light),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
