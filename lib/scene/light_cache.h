// Light caches: what a shadow ray would find, precomputed once per scene on lattices aligned with
// the density's index space and read by trilinear lookups at every primary step.
// - distant light: the density depth ∫ρ' dt towards the light, swept along the light direction
//   (exact march over a few cache slabs, then the depth already found further up the sweep);
// - point light: the density depth towards the light position, marched from each lattice node
//   near the density (its 1/d² falloff stays exact at the shading point);
// - environment light: the shadowed incident light ∫ L(ω) T(x, ω) dω on a coarser lattice, from
//   a fixed set of directions, each swept over the lattice like a distant light.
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
#include <string>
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
    int environmentResolution = 64;  // most environment-cache nodes along the longest axis
    int environmentSamples = 0;      // directions of the environment cache (each swept once); 0: by the
                                     // sky's share of the light (environmentDirections)
    bool operator==(const LightCacheSettings& o) const {
        return enabled == o.enabled && resolution == o.resolution &&
               environmentResolution == o.environmentResolution && environmentSamples == o.environmentSamples;
    }
};

// The directions an environment cache gathers: `settings.environmentSamples`, or under auto (0) as
// many as the sky's share of the scene's unshadowed fluence needs (16-32, light_cache.cpp).
class EnvironmentLight;
int environmentDirections(const Scene& scene, const EnvironmentLight& sky, const LightCacheSettings& settings);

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
        return light.sample(world, 0, 0).value * transmittanceAt(index, extinction);
    }
    // Kind::Depth: the transmittance e^{-σ_t depth} towards the light at `index`.
    Rgb transmittanceAt(const double index[3], const Rgb& extinction) const {
        const float d = depth.sample(index[0], index[1], index[2]);
        if (extinction.r == extinction.g && extinction.r == extinction.b) return Rgb(std::exp(-extinction.r * d));
        return Rgb(std::exp(-extinction.r * d), std::exp(-extinction.g * d), std::exp(-extinction.b * d));
    }
};

// What a scene's light caches are computed from, in three parts so that a refusal can say which
// differs: the density grid (values, topology, transform), the lights, and the shadow medium
// (density scale, clamp and extinction). Hashes, computed in one pass over the density.
struct LightCacheKey {
    uint64_t volume = 0, lights = 0, medium = 0;
    static LightCacheKey of(const Scene& scene);
};

class LightCaches {
public:
    // Builds the caches of every light of `scene` (cancellable through the context's progress;
    // refused with InvalidArgument naming their size when above the context's memory limit).
    static std::shared_ptr<const LightCaches> build(const Context& context, const Scene& scene,
                                                    const LightCacheSettings& settings);

    // The caches on disk (light_cache_io.cpp): an OpenVDB file with one grid per light (a float
    // grid of depths or a vec3 grid of incident light, on the lattice's nodes) and, as
    // metadata, the settings they were built with and the key of the scene. Throws Io.
    void write(const std::string& path, const Scene& scene, const LightCacheSettings& settings) const;
    // Reads them for `scene`, which must have the key they were written with: InvalidArgument
    // naming what differs otherwise; Format for a file that is not such caches, or corrupt;
    // InvalidArgument when above the context's memory limit. `settings` receives theirs.
    static std::shared_ptr<const LightCaches> read(const Context& context, const Scene& scene,
                                                   const std::string& path, LightCacheSettings& settings);
    // The lattice build() makes for light `index` of `scene`: nodes lo + spacing (i, j, k).
    struct Shape {
        LightCache::Kind kind;
        double lo[3], spacing;
        int dims[3];
        size_t nodes() const { return size_t(dims[0]) * size_t(dims[1]) * size_t(dims[2]); }
    };
    static Shape shapeOf(const Scene& scene, const LightCacheSettings& settings, size_t index);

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
    // Keeps `caches` (read from disk) as the scene's caches of `settings`, replacing any.
    void adopt(const LightCacheSettings& settings, std::shared_ptr<const LightCaches> caches);

private:
    std::mutex mutex_;
    std::vector<std::pair<LightCacheSettings, std::shared_ptr<const LightCaches>>> kept_;  // newest last
    std::vector<LightCacheSettings> adopted_;  // the settings of caches read from disk
};

}  // namespace lg
