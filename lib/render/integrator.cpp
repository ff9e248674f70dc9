#include "render/integrator.h"

#include <cmath>
#include <limits>
#include <vector>

#include "volume/vdb_access.h"

namespace lg {

namespace {

constexpr double kFar = 1e30;  // "infinite" ray length, finite for the index-space clip

openvdb::Vec3d toVdb(Vec3 v) { return {v.x, v.y, v.z}; }

// The density grid's world -> index map as a matrix and offset (the grids are linear).
struct IndexMap {
    Mat3 inverseJacobian;
    openvdb::Vec3d offset;  // index position of the world origin
    double worldPerIndex;

    explicit IndexMap(const openvdb::FloatGrid& grid) {
        const auto& xform = grid.transform();
        offset = xform.worldToIndex(openvdb::Vec3d(0, 0, 0));
        for (int c = 0; c < 3; ++c) {
            openvdb::Vec3d axis(0, 0, 0);
            axis[c] = 1;
            const openvdb::Vec3d col = xform.worldToIndex(axis) - offset;
            for (int r = 0; r < 3; ++r) inverseJacobian.m[r][c] = col[r];
        }
        worldPerIndex = grid.voxelSize().x();
    }
    openvdb::Vec3d position(Vec3 world) const { return offset + toVdb(inverseJacobian * world); }
    openvdb::Vec3d direction(Vec3 world) const { return toVdb(inverseJacobian * world); }
};

// A light with the index-space direction of its (constant) shadow rays precomputed.
struct LightEntry {
    const Light* light;
    int samples;
    bool fixedDirection;  // distant light: same direction everywhere
    Vec3 toLight;
    openvdb::Vec3d indexPerWorld;
};

}  // namespace

struct Integrator::State {
    const Scene& scene;
    const Shading& shading;
    RenderSettings settings;
    IntegratorNeeds needs;
    IndexMap map;
    SpanWalker primarySpans, shadowSpans;
    GridSampler density;
    std::unique_ptr<GridSampler> emission;
    const openvdb::math::Transform* emissionTransform = nullptr;  // when not sharing index space
    std::vector<LightEntry> lights;
    double primaryStep, shadowStep;  // world units
    // Russian roulette on shadow rays: the density depth at which the most transmissive
    // channel reaches the cutoff, and the extra depth that halves it again.
    double shadowRouletteDepth, shadowRouletteHalving;

    State(const Scene& s, const RenderSettings& rs, IntegratorNeeds n)
        : scene(s), shading(s.shading), settings(rs), needs(n), map(*s.volume->grids().density),
          primarySpans(s.emits() && n.emission && s.volume->grids().renderSpans
                           ? s.volume->grids().renderSpans.get()
                           : s.volume->grids().densitySpans.get()),
          shadowSpans(s.volume->grids().densitySpans.get()),
          density(*s.volume->grids().density) {
        const VolumeGrids& grids = s.volume->grids();
        needs.emission = n.emission && s.emits();
        if (needs.emission) {
            emission = std::make_unique<GridSampler>(*grids.emission);
            if (!grids.emissionSharesIndexSpace) emissionTransform = &grids.emission->transform();
        }
        const double h = s.volume->voxelSize();
        primaryStep = rs.primaryStep * h;
        shadowStep = rs.shadowStep * h;
        float minExtinction = std::numeric_limits<float>::max();
        for (int c = 0; c < 3; ++c)
            if (shading.extinction[c] > 0) minExtinction = std::min(minExtinction, shading.extinction[c]);
        const bool roulette = rs.cutoff > 0 && minExtinction < std::numeric_limits<float>::max();
        shadowRouletteDepth = roulette ? -std::log(double(rs.cutoff)) / minExtinction : kFar;
        shadowRouletteHalving = roulette ? std::log(2.0) / minExtinction : kFar;
        if (needs.lights) {
            for (const auto& light : s.lights) {
                LightEntry e{light.get(), light->samples(), false, {}, {}};
                if (dynamic_cast<const DistantLight*>(light.get())) {
                    e.fixedDirection = true;
                    e.toLight = light->sample({0, 0, 0}, 0, 0).toLight;
                    e.indexPerWorld = map.direction(e.toLight);
                }
                lights.push_back(e);
            }
        }
    }

    // Transmittance from index position `index` towards a light, over world `distance`.
    Rgb shadowTransmittance(const openvdb::Vec3d& index, const openvdb::Vec3d& indexPerWorld, double distance, RandomStream& rng) {
        const double tmax = std::min(distance, kFar);
        if (!shadowSpans.start(index, indexPerWorld, map.worldPerIndex, 0, tmax)) return Rgb(1.0f);
        const double step = shadowStep;
        const double offset = rng.uniform() * step;  // jittered lattice anchored at the point
        double depth = 0, rouletteAt = shadowRouletteDepth;
        float weight = 1;
        double t0, t1;
        while (shadowSpans.next(t0, t1)) {
            t1 = std::min(t1, tmax);
            double k = std::ceil((t0 - offset) / step);
            for (double t = offset + std::max(k, 0.0) * step; t <= t1; t += step) {
                const float rho = shading.shadowDensity(density.sample(index + indexPerWorld * t));
                if (rho <= 0) continue;
                depth += double(rho) * step;
                while (depth > rouletteAt) {  // unbiased early termination
                    if (rng.uniform() < 0.5f) return Rgb();
                    weight *= 2;
                    rouletteAt += shadowRouletteHalving;
                }
            }
            if (t1 >= tmax) break;
        }
        const Rgb& k = shading.extinction;
        return Rgb(std::exp(-k.r * float(depth)), std::exp(-k.g * float(depth)),
                   std::exp(-k.b * float(depth))) * weight;
    }

    // Irradiance-like estimate Σ_l (1/S_l) Σ_s value · T at a point (before the phase function).
    Rgb incidentLight(Vec3 world, const openvdb::Vec3d& index, RandomStream& rng) {
        Rgb sum;
        for (const LightEntry& e : lights) {
            Rgb lightSum;
            for (int s = 0; s < e.samples; ++s) {
                LightSample ls;
                openvdb::Vec3d dir;
                if (e.fixedDirection) {
                    ls = e.light->sample(world, 0, 0);
                    dir = e.indexPerWorld;
                } else {
                    const float u1 = rng.uniform(), u2 = rng.uniform();
                    ls = e.light->sample(world, u1, u2);
                    if (ls.value.isBlack()) continue;
                    dir = map.direction(ls.toLight);
                }
                lightSum += ls.value * shadowTransmittance(index, dir, ls.distance, rng);
            }
            sum += lightSum * (1.0f / float(e.samples));
        }
        return sum;
    }

    float emissionAt(Vec3 world, const openvdb::Vec3d& index) const {
        if (!emissionTransform) return emission->sample(index);
        return emission->sample(emissionTransform->worldToIndex(toVdb(world)));
    }

    RadianceSample trace(Vec3 eye, Vec3 dir, RandomStream& rng) {
        RadianceSample out;
        const openvdb::Vec3d indexOrigin = map.position(eye);
        const openvdb::Vec3d indexPerWorld = map.direction(dir);
        if (!primarySpans.start(indexOrigin, indexPerWorld, map.worldPerIndex, 0, kFar)) return out;
        const double step = primaryStep;
        const double offset = rng.uniform() * step;
        const Rgb& sigmaT = shading.extinction;
        const Rgb singleWeight = shading.albedo * float(kInv4Pi);  // albedo x isotropic phase
        Rgb T(1.0f);
        double t0, t1;
        while (primarySpans.next(t0, t1)) {
            const double k = std::ceil((t0 - offset) / step);
            for (double t = offset + std::max(k, 0.0) * step; t <= t1; t += step) {
                const openvdb::Vec3d index = indexOrigin + indexPerWorld * t;
                const float rho = shading.primaryDensity(density.sample(index));
                const Vec3 world = eye + dir * t;
                Rgb j;
                if (needs.emission) j = shading.emission(emissionAt(world, index));
                if (rho <= 0) {
                    if (!j.isBlack()) out.emission += T * j * float(step);
                    continue;
                }
                // Exact integrals over the step for constant density: ∫T = T (1 - e^-τ) / σ_t ρ,
                // so in-scattering weighs by T·opacity·albedo and emission j by T·opacity/σ_t ρ.
                Rgb stepT, opacity, emissionWeight;
                for (int c = 0; c < 3; ++c) {
                    const float sigma = sigmaT[c] * rho;
                    const float tau = sigma * float(step);
                    stepT[c] = std::exp(-tau);
                    opacity[c] = -std::expm1(-tau);
                    emissionWeight[c] = sigma > 0 ? opacity[c] / sigma : float(step);
                }
                if (needs.lights && !lights.empty())
                    out.single += T * opacity * singleWeight * incidentLight(world, index, rng);
                if (!j.isBlack()) out.emission += T * emissionWeight * j;
                T = T * stepT;
                if (settings.cutoff > 0 && T.maxComponent() < settings.cutoff) {
                    if (rng.uniform() < 0.5f) {  // Russian roulette: unbiased termination
                        out.transmittance = Rgb();
                        return out;
                    }
                    T = T * 2.0f;
                }
                if (T.maxComponent() == 0) {  // opaque: nothing further is visible
                    out.transmittance = T;
                    return out;
                }
            }
        }
        out.transmittance = T;
        return out;
    }
};

Integrator::Integrator(const Scene& scene, const RenderSettings& settings, IntegratorNeeds needs)
    : state_(std::make_unique<State>(scene, settings, needs)) {}

Integrator::~Integrator() = default;

RadianceSample Integrator::trace(Vec3 eye, Vec3 direction, RandomStream& rng) {
    return state_->trace(eye, direction, rng);
}

}  // namespace lg
