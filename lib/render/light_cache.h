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
// Immutable once built, so one instance serves every tile, thread and frame of its scene.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "core/math.h"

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

// Values on the nodes lo + spacing * (i, j, k) of the density's index space, x fastest.
template <typename T>
class Lattice {
public:
    Lattice() = default;
    Lattice(const double lo[3], double spacing, const int dims[3]) : spacing_(spacing), inverse_(1.0 / spacing) {
        for (int a = 0; a < 3; ++a) {
            lo_[a] = lo[a];
            dims_[a] = dims[a];
        }
        values_.assign(size_t(dims[0]) * size_t(dims[1]) * size_t(dims[2]), T());
    }
    int dim(int axis) const { return dims_[axis]; }
    double lo(int axis) const { return lo_[axis]; }
    double spacing() const { return spacing_; }
    size_t size() const { return values_.size(); }
    size_t bytes() const { return values_.size() * sizeof(T); }
    size_t offset(int i, int j, int k) const { return (size_t(k) * size_t(dims_[1]) + size_t(j)) * size_t(dims_[0]) + size_t(i); }
    T& at(int i, int j, int k) { return values_[offset(i, j, k)]; }
    const T& at(int i, int j, int k) const { return values_[offset(i, j, k)]; }
    // The index-space position of node (i, j, k).
    void node(int i, int j, int k, double out[3]) const {
        out[0] = lo_[0] + spacing_ * i;
        out[1] = lo_[1] + spacing_ * j;
        out[2] = lo_[2] + spacing_ * k;
    }

    // Trilinear value at an index-space position (clamped to the lattice: its border nodes lie
    // beyond the density's support, where nothing is looked up).
    T sample(double x, double y, double z) const {
        const double u[3] = {(x - lo_[0]) * inverse_, (y - lo_[1]) * inverse_, (z - lo_[2]) * inverse_};
        int i0[3];
        float f[3];
        for (int a = 0; a < 3; ++a) {
            const double c = std::clamp(u[a], 0.0, double(dims_[a] - 1));
            i0[a] = std::min(int(c), dims_[a] - 2 < 0 ? 0 : dims_[a] - 2);
            f[a] = float(c - i0[a]);
        }
        const size_t sx = dims_[0] > 1 ? 1 : 0, sy = dims_[1] > 1 ? size_t(dims_[0]) : 0,
                     sz = dims_[2] > 1 ? size_t(dims_[0]) * size_t(dims_[1]) : 0;
        const T* p = &values_[offset(i0[0], i0[1], i0[2])];
        const T x00 = p[0] * (1 - f[0]) + p[sx] * f[0];
        const T x10 = p[sy] * (1 - f[0]) + p[sy + sx] * f[0];
        const T x01 = p[sz] * (1 - f[0]) + p[sz + sx] * f[0];
        const T x11 = p[sz + sy] * (1 - f[0]) + p[sz + sy + sx] * f[0];
        const T y0 = x00 * (1 - f[1]) + x10 * f[1];
        const T y1 = x01 * (1 - f[1]) + x11 * f[1];
        return y0 * (1 - f[2]) + y1 * f[2];
    }

private:
    double lo_[3] = {0, 0, 0};
    double spacing_ = 1, inverse_ = 1;
    int dims_[3] = {1, 1, 1};
    std::vector<T> values_;
};

// The cache of one light (index into the scene's light list).
struct LightCache {
    enum class Kind { Depth, Environment } kind = Kind::Depth;
    Lattice<float> depth;       // Kind::Depth: world length x shadow density towards the light
    Lattice<Rgb> incident;      // Kind::Environment: Σ radiance/pdf · T over the directions / count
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

// A scene's caches, built on first use by whichever call needs them (others wait) and kept
// while the settings stay the same. Thread-safe.
class LightCacheStore {
public:
    std::shared_ptr<const LightCaches> get(const Context& context, const Scene& scene, const LightCacheSettings& settings);

private:
    std::mutex mutex_;
    LightCacheSettings settings_;
    std::shared_ptr<const LightCaches> caches_;
};

}  // namespace lg
