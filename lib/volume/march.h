// Ray marching through a Volume's density: the world -> index map and a shadow-ray marcher
// that integrates a clamped, scaled density on a jittered lattice with Russian-roulette
// termination. Shared by the renderer (shadow rays) and the LightGraph bake (vertex lighting)
// so both integrate transmittance the same way. Include only where rays are marched.
#pragma once

#include <cmath>
#include <limits>

#include "core/math.h"
#include "core/rng.h"
#include "volume/vdb_access.h"

namespace lg {

constexpr double kFarDistance = 1e30;  // "infinite" ray length, finite for the index-space clip

inline openvdb::Vec3d toVdb(Vec3 v) { return {v.x, v.y, v.z}; }

// The density grid's world -> index map as a matrix and offset (grids are linear).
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

// ρ' = clamp(ρ · scale, 0, max): how a use of the density (camera, shadow, graph) sees the grid.
struct DensityMapping {
    float scale = 1, max = std::numeric_limits<float>::max();
    float operator()(float raw) const { return std::clamp(raw * scale, 0.0f, max); }
};

// Marches shadow rays through one volume. One instance per thread.
class ShadowMarcher {
public:
    // `step` in world units; roulette starts when exp(-minExtinction * depth) < cutoff
    // (cutoff 0 or no positive extinction: never).
    ShadowMarcher(const Volume& volume, DensityMapping mapping, double step, float minExtinction, float cutoff)
        : spans_(volume.grids().densitySpans.get(), /*brickByBrick=*/true), density_(volume.grids()),
          worldPerIndex_(volume.voxelSize()), mapping_(mapping), step_(step) {
        const bool roulette = cutoff > 0 && minExtinction > 0 && std::isfinite(minExtinction);
        rouletteDepth_ = roulette ? -std::log(double(cutoff)) / minExtinction : kFarDistance;
        rouletteHalving_ = roulette ? std::log(2.0) / minExtinction : kFarDistance;
    }

    // Density depth ∫ρ' dt (world length x density) from index position `index` along
    // `indexPerWorld` over world `distance`, and the roulette weight of the estimate (0 when
    // terminated: the light is taken as blocked). Transmittance is weight · exp(-σ_t · depth).
    struct Result {
        double depth;
        float weight;
    };
    Result march(const openvdb::Vec3d& index, const openvdb::Vec3d& indexPerWorld, double distance,
                 RandomStream& rng) {
        double rouletteAt = rouletteDepth_;
        float weight = 1;
        const double depth = accumulate(index, indexPerWorld, distance, rng, [&](double d) {
            while (d > rouletteAt) {  // unbiased early termination
                if (rng.uniform() < 0.5f) {
                    weight = 0;
                    return false;
                }
                weight *= 2;
                rouletteAt += rouletteHalving_;
            }
            return true;
        });
        return {depth, weight};
    }

    // The same quadrature's depth without roulette, given up (false) as soon as it exceeds
    // `limit`: whether a transmittance clears a threshold, for rays mostly far below it.
    bool depthWithin(const openvdb::Vec3d& index, const openvdb::Vec3d& indexPerWorld, double distance, double limit,
                     RandomStream& rng, double& depth) {
        bool within = true;
        depth = accumulate(index, indexPerWorld, distance, rng, [&](double d) { return within = d <= limit; });
        return within;
    }

    // Per-channel transmittance of a march result for extinction coefficients `sigmaT`.
    static Rgb transmittance(const Result& r, Rgb sigmaT) {
        if (r.weight == 0) return Rgb();
        const float d = float(r.depth);
        return Rgb(std::exp(-sigmaT.r * d), std::exp(-sigmaT.g * d), std::exp(-sigmaT.b * d)) * r.weight;
    }

private:
    // ∫ρ' dt on a lattice of the step jittered once per ray, skipping empty bricks; `more(depth)`
    // after each sample that adds to the depth, which stops the ray when false.
    template <typename More>
    double accumulate(const openvdb::Vec3d& index, const openvdb::Vec3d& indexPerWorld, double distance,
                      RandomStream& rng, More&& more) {
        const double tmax = std::min(distance, kFarDistance);
        if (!spans_.start(index, indexPerWorld, worldPerIndex_, 0, tmax)) return 0;
        const double offset = rng.uniform() * step_;  // jittered lattice anchored at the point
        double depth = 0;
        double t0, t1, unsampled = offset;  // spans come brick by brick: none is sampled twice
        while (spans_.next(t0, t1)) {
            t1 = std::min(t1, tmax);
            const double k = std::ceil((t0 - offset) / step_);
            for (double t = std::max(unsampled, offset + std::max(k, 0.0) * step_); t <= t1; t += step_) {
                unsampled = t + step_;
                const float rho = mapping_(density_.sample(index + indexPerWorld * t));
                if (rho <= 0) continue;
                depth += double(rho) * step_;
                if (!more(depth)) return depth;
            }
            if (t1 >= tmax) break;
        }
        return depth;
    }

    SpanWalker spans_;
    DensitySampler density_;
    double worldPerIndex_;
    DensityMapping mapping_;
    double step_;
    double rouletteDepth_, rouletteHalving_;
};

// The original LightGraph's quadrature (legacy mode). A step of `nominal` length, jittered by
// ±25% when `jitter`, as it drew them.
inline double legacyStep(double nominal, bool jitter, RandomStream& rng) {
    return jitter ? nominal * (1.0 + (double(rng.uniform()) - 0.5) * 0.5) : nominal;
}
// The first sample of a span starting at t0: on the lattice of the nominal step anchored at the
// ray's origin, never the origin itself (its rays start just past it).
inline double legacyFirstSample(double t0, double nominal) { return nominal * std::max(1.0, std::ceil(t0 / nominal)); }

// Its shadow rays: samples from legacyFirstSample on, each standing for the step that follows
// it; a density below `cutoff` per voxel is skipped; the light is blocked once |T|² < cutoff.
// Biased (the first step's occlusion is never seen); for matching its renders. One per thread.
class LegacyShadowMarcher {
public:
    // `step` in world units; `mapping` the density the rays see.
    LegacyShadowMarcher(const Volume& volume, DensityMapping mapping, double step, Rgb extinction, float cutoff,
                        bool jitter)
        : spans_(volume.grids().densitySpans.get()), density_(volume.grids()),
          voxel_(volume.voxelSize()), mapping_(mapping), step_(step), extinction_(extinction), cutoff_(cutoff),
          jitter_(jitter) {}

    Rgb transmittance(const openvdb::Vec3d& index, const openvdb::Vec3d& indexPerWorld, double distance,
                      RandomStream& rng) {
        const double tmax = std::min(distance, kFarDistance);
        if (!spans_.start(index, indexPerWorld, voxel_, 0, tmax)) return Rgb(1.0f);
        Rgb T(1.0f);
        double t0, t1;
        while (spans_.next(t0, t1)) {
            t1 = std::min(t1, tmax);
            double h = legacyStep(step_, jitter_, rng);
            for (double t = legacyFirstSample(t0, step_); t <= t1; t += h) {
                const float rho = mapping_(density_.sample(index + indexPerWorld * t));
                if (float(rho * voxel_) < cutoff_) continue;
                T = T * exp(extinction_ * (-rho * float(h)));
                if (T.r * T.r + T.g * T.g + T.b * T.b < cutoff_) return Rgb();
                h = legacyStep(step_, jitter_, rng);
            }
            if (t1 >= tmax) break;
        }
        return T;
    }

private:
    SpanWalker spans_;
    DensitySampler density_;
    double voxel_;
    DensityMapping mapping_;
    double step_;
    Rgb extinction_;
    float cutoff_;
    bool jitter_;
};

}  // namespace lg
