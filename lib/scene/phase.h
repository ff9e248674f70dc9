// The phase function of a medium: isotropic, Henyey–Greenstein, or a mix of two HG lobes.
// Directions are directions of travel: light travelling along `from` scatters into `to` with
// density p(cos θ), cos θ = from · to, so g > 0 scatters forward (along the light's direction of
// travel). Header-only value type, free of dependencies like core/math.h.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/math.h"

namespace lg {

// One Henyey–Greenstein lobe: p(cos θ) = (1 − g²) / (4π (1 + g² − 2g cos θ)^{3/2}).
inline double henyeyGreenstein(double g, double cosTheta) {
    const double denominator = 1 + g * g - 2 * g * cosTheta;
    return kInv4Pi * (1 - g * g) / (denominator * std::sqrt(denominator));
}

// cos θ drawn from one HG lobe by inversion of its CDF (uniform in [−1, 1] for g ≈ 0).
inline double sampleHenyeyGreensteinCosine(double g, double u) {
    if (std::fabs(g) < 1e-3) return 1 - 2 * u;
    const double s = (1 - g * g) / (1 - g + 2 * g * u);
    return std::clamp((1 + g * g - s * s) / (2 * g), -1.0, 1.0);
}

struct Phase {
    double forward = 0;     // g₁ of the first lobe (parameter anisotropy)
    double back = 0;        // g₂ of the second lobe (anisotropy_back)
    double backWeight = 0;  // weight of the second lobe (anisotropy_back_weight)

    // True for today's 1/(4π): every caller keeps its isotropic arithmetic bit for bit.
    bool isotropic() const { return (forward == 0 || backWeight == 1) && (back == 0 || backWeight == 0); }

    // The mean cosine ḡ of the mix: what the similarity relation σ_s* = σ_s (1 − ḡ) uses, and
    // the phase's first Legendre coefficient (the directional term of MSG lookups).
    double meanCosine() const { return (1 - backWeight) * forward + backWeight * back; }

    // Density per steradian of scattering by angle θ.
    double evaluate(double cosTheta) const {
        if (backWeight == 0) return henyeyGreenstein(forward, cosTheta);
        return (1 - backWeight) * henyeyGreenstein(forward, cosTheta) + backWeight * henyeyGreenstein(back, cosTheta);
    }
    // p / p_isotropic = 4π p: the factor that turns an isotropic estimate into this phase's.
    float relativeToIsotropic(double cosTheta) const { return float(4 * kPi * evaluate(cosTheta)); }

    // The view dependence of multiply scattered light scattered once more by this phase, for the
    // light leaving along ω, where ω · F/φ = `along` and |F/φ| = `fluxRatio` (> 0; F the light's
    // net flux, φ its fluence): each HG lobe g turns the light's directional part into a von
    // Mises–Fisher lobe about F whose mean cosine is g |F|/φ (convolution multiplies mean
    // cosines), and the lobes mix by their weights. It averages to 1 over ω. Lobe by lobe rather
    // than with the mix's ḡ: one lobe of mean cosine ḡ drops what a backward lobe returns towards
    // the light (two-lobe plume, docs/trade.md: MS energy ×1.18 → ×1.13).
    double directionalFactor(double fluxRatio, double along) const {
        if (backWeight == 0) return lobeFactor(forward, fluxRatio, along);
        if (backWeight == 1) return lobeFactor(back, fluxRatio, along);
        return (1 - backWeight) * lobeFactor(forward, fluxRatio, along) + backWeight * lobeFactor(back, fluxRatio, along);
    }
    // One lobe's: κ e^{κ c} / sinh κ with c = ω · F̂ (−ω · F̂ for g < 0) and A(κ) = coth κ − 1/κ =
    // |g| |F|/φ (capped at 0.95); 1 + 3 g ω · F/φ to first order, and positive and peaked where
    // the light is strongly directional, where a truncated expansion would go negative.
    static double lobeFactor(double g, double fluxRatio, double along) {
        const double a = std::min(std::fabs(g) * fluxRatio, 0.95);
        if (!(a > 1e-4)) return 1 + 3 * g * along;
        const double kappa = a * (3 - a * a) / (1 - a * a);  // A⁻¹(a), Banerjee et al.'s approximation
        const double cosine = (g < 0 ? -along : along) / fluxRatio;
        // κ e^{κc} / sinh κ = 2κ e^{κ(c − 1)} / (1 − e^{−2κ}), without overflow.
        return 2 * kappa * std::exp(kappa * (cosine - 1)) / -std::expm1(-2 * kappa);
    }

    // The same for light of the phase's own shape: radiance φ HG_m(ω'·F̂) with mean cosine m =
    // |F|/φ, as light scattered once or twice is (light scattered once is the phase itself about
    // the light's direction). A Henyey–Greenstein lobe convolved with another is one again whose
    // asymmetry is the product (their Legendre coefficients g^l multiply), so this is exact for
    // such light: Σ lobes w 4π HG_{g m}(ω·F̂). Its tails are far heavier than the von Mises–Fisher
    // lobe's of the same mean cosine: at g m = 0.7, ×4 at 120° from F, ×15 straight back.
    double lowOrderFactor(double fluxRatio, double along) const {
        if (!(fluxRatio > 1e-6)) return 1;
        const double cosine = std::clamp(along / fluxRatio, -1.0, 1.0);
        const auto lobe = [&](double g) {
            return 4 * kPi * henyeyGreenstein(std::clamp(g * std::min(fluxRatio, 1.0), -kMaxLowOrderMean, kMaxLowOrderMean),
                                              cosine);
        };
        if (backWeight == 0) return lobe(forward);
        if (backWeight == 1) return lobe(back);
        return (1 - backWeight) * lobe(forward) + backWeight * lobe(back);
    }
    // Caps g m in lowOrderFactor: 4π HG at 0.98 peaks at ~5000, beyond what a coarse grid's flux
    // can place.
    static constexpr double kMaxLowOrderMean = 0.98;

    // A direction of travel after scattering light that travelled along unit `from`, with density
    // evaluate(from · result): `pick` chooses the lobe, u1 and u2 the cosine and the azimuth.
    Vec3 sample(const Vec3& from, double pick, double u1, double u2) const {
        const double g = pick < backWeight ? back : forward;
        const double cosTheta = sampleHenyeyGreensteinCosine(g, u1);
        const double sinTheta = std::sqrt(std::max(0.0, 1 - cosTheta * cosTheta));
        const double phi = 2 * kPi * u2;
        // An orthonormal frame around `from` (Duff et al.'s branchless construction).
        const double sign = std::copysign(1.0, from.z);
        const double a = -1 / (sign + from.z), b = from.x * from.y * a;
        const Vec3 t1{1 + sign * from.x * from.x * a, sign * b, -sign * from.x};
        const Vec3 t2{b, sign + from.y * from.y * a, -from.y};
        return t1 * (sinTheta * std::cos(phi)) + t2 * (sinTheta * std::sin(phi)) + from * cosTheta;
    }
};

}  // namespace lg
