// Per-render settings and the AOVs a render call writes.
#pragma once

#include <cstdint>

#include "core/math.h"
#include "scene/light_cache.h"

namespace lg {

class ParamReader;

struct RenderSettings {
    int samples = 1;
    uint32_t seed = 0;
    double primaryStep = 1;  // in density voxels (the adaptive steps' shortest)
    double primaryStepMax = 7;  // in density voxels; <= primaryStep: fixed steps
    double primaryOpticalStep = 0.2;  // adaptive steps: the optical depth a step may reach
    double shadowStep = 3;   // in density voxels
    float cutoff = 0.005f;   // transmittance at which Russian roulette starts; 0 = never
    int msBounces = 0;       // traced scattering bounces before the MSG (0: the MSG alone)
    LightCacheSettings lightCache;  // enabled = false: shadow rays marched at every step
    // The original LightGraph's quadrature (legacy mode): steps on a lattice anchored at each
    // ray's origin and jittered by ±25% each, sources sampled at the start of their step, samples
    // of density below `cutoff` per voxel skipped, rays ended when |T|² < cutoff; shadow rays
    // marched (no caches), their first sample one step from the point. Biased; for matching
    // the original's renders, never the default.
    bool legacyQuadrature = false;

    static RenderSettings fromParams(const ParamReader& params);
};

enum class Aov : int { Beauty = 0, Single = 1, Multiple = 2, Emission = 3, Count = 4 };

constexpr int aovChannels(Aov aov) { return aov == Aov::Beauty ? 4 : 3; }

// A caller-owned buffer for one AOV over a region; strides in floats.
struct AovTarget {
    float* data = nullptr;
    int64_t pixelStride = 0;
    int64_t rowStride = 0;
    float* at(int x, int y) const { return data + y * rowStride + x * pixelStride; }
};

struct AovTargets {
    AovTarget target[int(Aov::Count)];
    const AovTarget& operator[](Aov aov) const { return target[int(aov)]; }
    AovTarget& operator[](Aov aov) { return target[int(aov)]; }
    bool wants(Aov aov) const { return target[int(aov)].data != nullptr; }
};

}  // namespace lg
