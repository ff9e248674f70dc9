// The traced-bounces estimator of multiple scattering (render parameter ms_bounces = b > 0).
//
// Along a camera ray the MS term is Σ_k w_k ⊙ φ_ms(x_k), w_k = T_k (1 − e^{−σ_t Δ}) α/(4π) at
// each primary step. Instead of reading φ_ms from the MSG at every step (b = 0), one step is
// picked in proportion to the luminance of w_k (weighted reservoir sampling while marching, so no
// second pass), and φ_ms there is estimated by a random walk of b collisions with next-event
// estimation that then takes the MSG as the multiply scattered fluence arriving at the last one.
// The MSG's error reaches the image only through light scattered b more times, so the error
// falls towards a path tracer's as b grows, at the price of noise. Include only where rays are
// marched. One instance per thread.
#pragma once

#include "msg/msg_grid.h"
#include "render/settings.h"
#include "scene/medium_walk.h"

namespace lg {

// One point chosen along a ray with probability proportional to its weight's luminance.
struct StepReservoir {
    Vec3 point;
    Rgb weight;        // w of the chosen step
    double total = 0;  // Σ luminance(w) over the steps seen
    void offer(const Vec3& x, const Rgb& w, RandomStream& rng) {
        const double l = w.luminance();
        if (!(l > 0)) return;
        total += l;
        if (double(rng.uniform()) * total < l) {
            point = x;
            weight = w;
        }
    }
    // The estimate of Σ_k w_k ⊙ φ(x_k) from φ at the chosen point.
    Rgb estimate(const Rgb& phi) const { return weight * phi * float(total / weight.luminance()); }
};

class TracedBounces {
public:
    TracedBounces(const Scene& scene, const RenderSettings& settings, const MsgSampler& msg, const LightCaches* caches)
        : scene_(scene), msg_(msg), bounces_(settings.msBounces),
          walk_(scene, settings.primaryStep, settings.cutoff, caches),
          density_(scene.volume->grids()) {}

    // φ_ms at x as the camera ray of direction `view` sees it (the phase weighs the walk's first
    // direction): b traced collisions, then the MSG; times the shading's artistic MS multipliers.
    Rgb fluence(const Vec3& x, const Vec3& view, RandomStream& rng) {
        const Shading& s = scene_.shading;
        const Rgb phi = walk_.fluence(x, bounces_, bounces_, rng, [&](const Vec3& y, float, const Vec3& arrived) {
            const float rho = s.primaryDensity(density_.sample(walk_.map().position(y)));
            return msg_.fluence(msg_.raw(toVdb(y)), rho, toVdb(y)) * msg_.directional(toVdb(y), arrived);
        }, &view);
        return phi * s.scatterTint * s.scatterScale;
    }

private:
    const Scene& scene_;
    const MsgSampler& msg_;
    int bounces_;
    MediumWalk walk_;
    DensitySampler density_;
};

}  // namespace lg
