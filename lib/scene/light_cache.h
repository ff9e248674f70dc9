// Light caches: what a shadow ray would find, precomputed once per scene on lattices aligned with
// the density's index space and read by trilinear lookups at every primary step.
// - distant light: the density depth ∫ρ' dt towards the light, swept along the light direction
//   (exact march over a few cache slabs, then the depth already found further up the sweep);
// - point light: the density depth towards the light position, marched from each lattice node
//   near the density (its 1/d² falloff stays exact at the shading point);
// - environment light: the shadowed incident light ∫ L(ω) T(x, ω) dω on a coarse lattice (it is
//   low frequency, like the multiple-scattering grid), from a fixed set of directions.
// Depth rather than transmittance is interpolated: T = exp(-σ_t depth) is then exact for any
// extinction and channel, and exponential falloff between nodes is followed exactly.
// Immutable once built, so one instance serves every tile, thread and frame of its scene, and
// both the bake (vertex lighting, the probes' next-event estimation) and the render read it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "core/lattice.h"
#include "core/math.h"
#include "scene/lights.h"

namespace lg {

class Context;
struct Scene;

struct LightCacheSettings {
    bool enabled = true;
    int resolution = 256;            // most shadow-cache nodes along the density's longest axis
    int environmentResolution = 32;  // most environment-cache nodes along the longest axis
    int environmentSamples = 64;     // directions per environment-cache node
    bool operator==(const LightCacheSettings& o) const {
        return enabled == o.enabled && resolution == o.resolution &&
               environmentResolution == o.environmentResolution && environmentSamples == o.environmentSamples;
    }
};

// The cache of one light (index into the scene's light list).
struct LightCache {
    enum class Kind { Depth, Environment } kind = Kind::Depth;
    Lattice<float> depth;       // Kind::Depth: world length x shadow density towards the light
    Lattice<Rgb> incident;      // Kind::Environment: Σ radiance/pdf · T over the directions / count

    // The expected light value · T arriving at `world` (density index `index`) from `light`,
    // the light this cache was built for: the shadowed sky light as gathered, or the light's
    // own value at the point (exact, with its falloff) times e^{-σ_t depth}.
    Rgb incidentAt(const Light& light, const Vec3& world, const double index[3], const Rgb& extinction) const {
        if (kind == Kind::Environment) return incident.sample(index[0], index[1], index[2]);
        const Rgb value = light.sample(world, 0, 0).value;
        const float d = depth.sample(index[0], index[1], index[2]);
        if (extinction.r == extinction.g && extinction.r == extinction.b) return value * std::exp(-extinction.r * d);
        return value * Rgb(std::exp(-extinction.r * d), std::exp(-extinction.g * d), std::exp(-extinction.b * d));
    }
};

class LightCaches {
public:
    // Builds the caches of every light of `scene` (cancellable through the context's progress;
    // refused with InvalidArgument naming their size when above the context's memory limit).
    static std::shared_ptr<const LightCaches> build(const Context& context, const Scene& scene,
                                                    const LightCacheSettings& settings);
    // The cache of light `index`, or null for none.
    const LightCache* of(size_t index) const { return index < caches_.size() ? caches_[index].get() : nullptr; }
    size_t bytes() const { return bytes_; }
    double seconds() const { return seconds_; }

private:
    std::vector<std::unique_ptr<LightCache>> caches_;
    size_t bytes_ = 0;
    double seconds_ = 0;
};

// A scene's caches, built on first use by whichever call needs them (others wait). The caches
// of the last kKept settings are kept, so that a bake and a render with other cache settings do
// not rebuild each other's. Thread-safe.
class LightCacheStore {
public:
    static constexpr size_t kKept = 2;
    std::shared_ptr<const LightCaches> get(const Context& context, const Scene& scene, const LightCacheSettings& settings);

private:
    std::mutex mutex_;
    std::vector<std::pair<LightCacheSettings, std::shared_ptr<const LightCaches>>> kept_;  // newest last
};

}  // namespace lg
