// Random walks through a scene's medium with next-event estimation: the unbiased estimate of the
// fluence of light that has scattered at least once before reaching a point. Shared by the bake's
// path-traced probes (msg/calibration.cpp) and the renderer's traced bounces
// (render/bounces.h). Include only where rays are marched: it pulls in OpenVDB. One instance
// per thread.
//
// From x: a uniform direction, a free flight to a collision y (pdf σ_t T), next-event estimation
// of the direct fluence φ_d(y) there, and so on. With isotropic scattering, collision k adds
// β_k (α φ_d(y_k) + 4π j(y_k)/σ_t(y_k)) and β_{k+1} = α β_k: exactly the fluence that the
// renderer's multiple-scattering term weighs by α/(4π) at x. With an anisotropic phase each
// light sample of φ_d weighs by 4π p(θ) for the walk's direction and the next direction is drawn
// from p (so β is unchanged); the walk's directions are opposite to the light's travel. A peaked
// phase makes that weight heavy-tailed for point and distant lights, so their next-event
// estimate at each collision comes from a direction of its own (see guidedDirect).
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "core/rng.h"
#include "scene/light_cache.h"
#include "scene/scene.h"
#include "volume/march.h"

namespace lg {

inline Vec3 uniformSphereDirection(RandomStream& rng) {
    const double z = 1 - 2 * double(rng.uniform()), phi = 2 * kPi * double(rng.uniform());
    const double s = std::sqrt(std::max(0.0, 1 - z * z));
    return {s * std::cos(phi), s * std::sin(phi), z};
}

// The fluence of emission j met in a medium of density rho: an emitter of j per length glows with
// radiance j/σ_t, from every direction 4π j/σ_t; with emission_model "opacity" j is a radiance.
inline Rgb emittedFluence(const Shading& shading, const Rgb& j, float rho) {
    if (shading.emissionIsRadiance) return j * float(4 * kPi);
    Rgb out;
    for (int c = 0; c < 3; ++c) {
        const float sigma = shading.extinction[c] * rho;
        out[c] = sigma > 0 ? float(4 * kPi) * j[c] / sigma : 0.0f;
    }
    return out;
}

class MediumWalk {
public:
    // `step` in density voxels, of free flights and shadow rays; shadow rays continue by Russian
    // roulette below transmittance `cutoff`. The medium is the shadow rays' (density_scale ·
    // shadow_density_scale, clamped), the one light crosses between scattering events.
    // `caches` (may be null): the scene's light caches, read instead of shadow rays to the lights.
    // `samplesPerLight`: shadow rays per marched light and collision; 0 takes each light's own.
    MediumWalk(const Scene& scene, double step, float cutoff, const LightCaches* caches = nullptr,
               int samplesPerLight = 0)
        : scene_(scene), shading_(scene.shading), caches_(caches), samplesPerLight_(samplesPerLight),
          map_(*scene.volume->grids().density),
          spans_(scene.volume->grids().densitySpans.get(), /*brickByBrick=*/true), density_(scene.volume->grids()),
          medium_{shading_.densityScale * shading_.shadowDensityScale, shading_.densityMax},
          shadows_(*scene.volume, medium_, step * scene.volume->voxelSize(), minPositiveComponent(shading_.extinction),
                   cutoff),
          step_(step * scene.volume->voxelSize()) {
        const Rgb& s = shading_.extinction;
        sigmaMean_ = s.mean();
        grey_ = s.r == s.g && s.g == s.b;
        if (scene.emits()) emission_ = std::make_unique<GridSampler>(*scene.volume->grids().emission);
        byLight_.resize(scene.lights.size());
        for (const auto& light : scene.lights) {
            environments_.push_back(dynamic_cast<const EnvironmentLight*>(light.get()));
            if (!environments_.back() && !light->isBlack()) guides_.push_back(light.get());
        }
        guided_ = !shading_.phase.isotropic() && !guides_.empty();
    }

    const IndexMap& map() const { return map_; }
    const DensityMapping& medium() const { return medium_; }
    ShadowMarcher& shadows() { return shadows_; }

    // Σ_lights mean(value · T): the fluence of unscattered light at p; with `walk` (the direction
    // the walk arrived along, null for isotropic) each sample weighs by 4π p(toLight · walk): the
    // light travels along −toLight and leaves p along −walk. `byLight` (may be null; one per
    // light): each light's share of the sum. `lights`: which lights count (the others add 0).
    enum class Lights { All, Delta, Environment };
    Rgb directFluence(const Vec3& p, RandomStream& rng, const Vec3* walk = nullptr, Rgb* byLight = nullptr,
                      Lights lights = Lights::All) {
        const openvdb::Vec3d index = map_.position(p);
        const double at[3] = {index.x(), index.y(), index.z()};
        const auto weight = [&](const Vec3& toLight) {
            return walk ? shading_.phase.relativeToIsotropic(dot(toLight, *walk)) : 1.0f;
        };
        Rgb sum;
        for (size_t l = 0; l < scene_.lights.size(); ++l) {
            const auto& light = scene_.lights[l];
            if (lights != Lights::All && (lights == Lights::Environment) != (environments_[l] != nullptr)) {
                if (byLight) byLight[l] = Rgb();
                continue;
            }
            const LightCache* cache = caches_ ? caches_->of(l) : nullptr;
            // The environment cache has no direction to weigh: sample the sky instead.
            if (cache && walk && cache->kind == LightCache::Kind::Environment) cache = nullptr;
            if (cache) {
                const Rgb cached = cache->incidentAt(*light, p, at, shading_.extinction);
                const Rgb value = walk ? cached * weight(light->sample(p, 0, 0).toLight) : cached;
                sum += value;
                if (byLight) byLight[l] = value;
                continue;
            }
            const int samples = samplesPerLight_ > 0 ? samplesPerLight_ : light->samples();
            Rgb lightSum;
            for (int s = 0; s < samples; ++s) {
                if (walk && environments_[l]) {  // the phase's weight is in the sample's value
                    const float pick = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
                    const LightSample ls = sampleWithPhase(*environments_[l], shading_.phase, *walk, pick, u1, u2);
                    if (ls.value.isBlack()) continue;
                    const auto r = shadows_.march(index, map_.direction(ls.toLight), ls.distance, rng);
                    lightSum += ls.value * ShadowMarcher::transmittance(r, shading_.extinction);
                    continue;
                }
                const float u1 = rng.uniform(), u2 = rng.uniform();
                const LightSample ls = light->sample(p, u1, u2);
                if (ls.value.isBlack()) continue;
                const auto r = shadows_.march(index, map_.direction(ls.toLight), ls.distance, rng);
                const Rgb value = ls.value * ShadowMarcher::transmittance(r, shading_.extinction);
                lightSum += walk ? value * weight(ls.toLight) : value;
            }
            sum += lightSum * (1.0f / float(samples));
            if (byLight) byLight[l] = lightSum * (1.0f / float(samples));
        }
        return sum;
    }

    // The orders of scattering whose light the MSG's directional term takes to have the phase's
    // own shape (MsgGrid::low): twice scattered light is still about as peaked as the phase.
    static constexpr int kLowOrders = 2;

    // One estimate of the multiply scattered fluence at x. With bounces = 0 the walk ends by
    // roulette (or after maxBounces collisions); with bounces = b > 0 it ends at the b-th
    // collision y_b and adds β_b α remainder(y_b, ρ, ω_b), `remainder` standing for the multiply
    // scattered fluence there as seen from the walk arriving along ω_b (the MSG). `view` (may be
    // null): the direction of a camera ray that scatters the result at x; with an anisotropic
    // phase the first direction is then drawn from the phase around it (the estimate stays a
    // fluence for α/(4π) to weigh), else uniformly, as the probes' fluence needs.
    // `flux` (may be null) receives the estimate's net flux F = ∫ L ω' dω' (luminance): each part
    // of it is light arriving at x against the first direction of its own path.
    // `lowOrders` and `lowFlux` (may be null; the first `lowOrderLights` lights', zeroed by the
    // caller) receive the same two of the part of the estimate that each light's light brings
    // after at most kLowOrders scatterings (its next-event estimates at the walk's first
    // kLowOrders collisions; emission not included).
    template <typename Remainder>
    Rgb fluence(const Vec3& x, int bounces, int maxBounces, RandomStream& rng, Remainder&& remainder,
                const Vec3* view = nullptr, Vec3* flux = nullptr, Rgb* lowOrders = nullptr, Vec3* lowFlux = nullptr,
                size_t lowOrderLights = 0) {
        Rgb beta(1.0f), sum;
        Vec3 p = x;
        const bool anisotropic = !shading_.phase.isotropic();
        Vec3 dir = anisotropic && view ? scatter(*view, rng) : uniformSphereDirection(rng);
        const Vec3 first = dir;
        const int limit = bounces > 0 ? bounces : maxBounces;
        // Adds `value` (light arriving against `arrival`) and, at low orders, weight × each
        // light's share in byLight_.
        const auto add = [&](const Rgb& value, const Vec3& arrival, const Rgb* lowWeight) {
            sum += value;
            if (flux) *flux = *flux - arrival * double(value.luminance());
            if (!lowWeight) return;
            for (size_t l = 0; l < std::min(byLight_.size(), lowOrderLights); ++l) {
                const Rgb share = *lowWeight * shading_.albedo * byLight_[l];
                lowOrders[l] += share;
                if (lowFlux) lowFlux[l] = lowFlux[l] - arrival * double(share.luminance());
            }
        };
        for (int k = 1; k <= limit; ++k) {
            float rho;
            const Vec3 last = dir;  // what the walk's own density is about after the first collision
            if (k > 1 && anisotropic) dir = scatter(dir, rng);
            else if (k > 1) dir = uniformSphereDirection(rng);
            const bool low = lowOrders && k <= kLowOrders;
            // With guides, the point and distant lights' estimate for collision k comes from
            // guidedDirect: at the walk's own collision along `dir` (weighed `reused`), or by a
            // flight of its own from p (whose direction is the first of its path when k = 1).
            float reused = 0.0f;
            if (guided_) {
                Rgb weight = beta, own;
                Vec3 towards;
                if (guidedDirect(p, k == 1 ? view : &last, dir, rng, weight, reused, own, towards, low))
                    add(own, k == 1 ? towards : first, low ? &weight : nullptr);
            }
            if (!collide(p, dir, rng, beta, p, rho)) break;
            const Rgb direct = directFluence(p, rng, anisotropic ? &dir : nullptr, low ? byLight_.data() : nullptr,
                                             guided_ ? Lights::Environment : Lights::All);
            add(beta * (shading_.albedo * direct + emitted(p, rho)), first, low ? &beta : nullptr);
            if (reused > 0) {
                const Rgb delta = directFluence(p, rng, &dir, low ? byLight_.data() : nullptr, Lights::Delta);
                const Rgb weight = beta * reused;
                add(weight * shading_.albedo * delta, first, low ? &weight : nullptr);
            }
            if (k == bounces) {
                add(beta * shading_.albedo * remainder(p, rho, dir), first, nullptr);
                break;
            }
            beta = beta * shading_.albedo;
            const float survive = std::min(1.0f, beta.maxComponent());  // roulette on the throughput
            if (!(survive > 0) || rng.uniform() >= survive) break;
            beta = beta * (1.0f / survive);
        }
        return sum;
    }

    // A free flight from p along unit `dir` in the shadow medium to density depth `target`, on a
    // lattice of `step` density voxels: the collision point, or false when the ray leaves the
    // medium first. p may lie outside it.
    bool flight(const Vec3& p, const Vec3& dir, double target, double step, RandomStream& rng, Vec3& at) {
        double t;
        float rho;
        if (!freeFlight(map_.position(p), map_.direction(dir), target, step * scene_.volume->voxelSize(), rng, t, rho))
            return false;
        at = p + dir * t;
        return true;
    }

private:
    // The next-event estimate of the point and distant lights for the walk's next collision from
    // p, by one-sample MIS over two ways of drawing the direction ω towards it: the walk's own
    // density f (p(from · ω), uniform for `from` null), or p about the way to one of those lights
    // (chance ½ each, the lights in equal shares), weighed f / q with q the mixture's density.
    // Light reaching the collision scatters towards p with weight 4π p(ω · toLight): drawn from f
    // alone, the rare ω near a light's direction carries up to 4π p_max times the mean (190 at
    // g = 0.9; a thousandth of a point-lit cloud's probe walks held a fifth of their fluence),
    // while the two lobes' product has as much mass near the light's direction as near `from`.
    // When the draw is f's, ω is the walk's own `dir` and the caller weighs the estimate at its
    // collision by `reused` = f / q (the walk itself goes on unweighed: a mixture in its own
    // directions would compound f / q over the bounces). Else a flight of its own along ω: true
    // with its estimate in `out`, `weight` (β on entry) times f / q, its direction in `towards`,
    // and its shares in byLight_ when `low`.
    bool guidedDirect(const Vec3& p, const Vec3* from, const Vec3& dir, RandomStream& rng, Rgb& weight,
                      float& reused, Rgb& out, Vec3& towardsLight, bool low) {
        const Phase& phase = shading_.phase;
        const auto towards = [&](const Light* light) { return light->sample(p, 0, 0).toLight; };
        const auto mixture = [&](const Vec3& w, double f) {
            double guided = 0;
            for (const Light* light : guides_) guided += phase.evaluate(dot(towards(light), w));
            return 0.5 * f + 0.5 * guided / double(guides_.size());
        };
        const auto own = [&](const Vec3& w) { return from ? phase.evaluate(dot(*from, w)) : kInv4Pi; };
        if (rng.uniform() < 0.5f) {
            const double f = own(dir);
            reused = float(f / mixture(dir, f));
            return false;
        }
        const size_t g = std::min(size_t(rng.uniform() * float(guides_.size())), guides_.size() - 1);
        const Vec3 w = scatter(towards(guides_[g]), rng);
        towardsLight = w;
        Vec3 y;
        float rho;
        if (!collide(p, w, rng, weight, y, rho)) return false;
        const double f = own(w);
        weight = weight * float(f / mixture(w, f));
        out = weight * shading_.albedo * directFluence(y, rng, &w, low ? byLight_.data() : nullptr, Lights::Delta);
        return true;
    }

    // The walk's next direction after arriving along `from`: light reaching the walk's last point
    // travels along −result into −from, with density p(from · result).
    Vec3 scatter(const Vec3& from, RandomStream& rng) const {
        const double pick = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
        return shading_.phase.sample(from, pick, u1, u2);
    }

    // A free flight from p along unit `dir`: false when it leaves the medium; else the collision
    // point and the density there, with the chromatic weight σ_c T_c / (σ̄ T̄) folded into beta
    // (the flight is sampled with the mean extinction σ̄).
    bool collide(const Vec3& p, const Vec3& dir, RandomStream& rng, Rgb& beta, Vec3& at, float& rho) {
        const double target = -std::log(1.0 - double(rng.uniform())) / sigmaMean_;  // density depth
        double t;
        if (!freeFlight(map_.position(p), map_.direction(dir), target, step_, rng, t, rho)) return false;
        at = p + dir * t;
        if (!grey_)
            for (int c = 0; c < 3; ++c)
                beta[c] *= shading_.extinction[c] / float(sigmaMean_) *
                           float(std::exp(-(double(shading_.extinction[c]) - sigmaMean_) * target));
        return true;
    }

    // Marches until the density depth reaches `target`: the world distance t of the collision and
    // the density there, or false when the ray leaves the medium first. The density sampled at
    // offset + k·step stands for the cell [k·step, (k + 1)·step] it is jittered in (unbiased
    // depth), and the collision lies in that cell: a cell centred on the sample instead would
    // start behind the origin for the first sample and put collisions at the origin itself.
    bool freeFlight(const openvdb::Vec3d& index, const openvdb::Vec3d& indexPerWorld, double target, double step,
                    RandomStream& rng, double& t, float& rho) {
        if (!std::isfinite(target)) return false;  // no extinction: nothing collides
        if (!spans_.start(index, indexPerWorld, map_.worldPerIndex, 0, kFarDistance)) return false;
        const double offset = rng.uniform() * step;
        double depth = 0, t0, t1, unsampled = offset;  // spans come brick by brick: none is sampled twice
        while (spans_.next(t0, t1)) {
            const double k = std::ceil((t0 - offset) / step);
            for (double s = std::max(unsampled, offset + std::max(k, 0.0) * step); s <= t1; s += step) {
                unsampled = s + step;
                const float r = medium_(density_.sample(index + indexPerWorld * s));
                if (r <= 0) continue;
                const double segment = double(r) * step;
                if (depth + segment >= target) {
                    t = (s - offset) + (target - depth) / double(r);
                    rho = r;
                    return true;
                }
                depth += segment;
            }
        }
        return false;
    }

    // The fluence estimate of emission met at a collision (as the bake's vertex light).
    Rgb emitted(const Vec3& p, float rho) const {
        if (!emission_) return Rgb();
        const auto& grids = scene_.volume->grids();
        const openvdb::Vec3d e = grids.emissionSharesIndexSpace ? map_.position(p)
                                                                : grids.emission->transform().worldToIndex(toVdb(p));
        return emittedFluence(shading_, shading_.emission(emission_->sample(e)), rho);
    }

    const Scene& scene_;
    const Shading& shading_;
    const LightCaches* caches_;
    int samplesPerLight_;
    IndexMap map_;
    SpanWalker spans_;
    DensitySampler density_;
    DensityMapping medium_;
    ShadowMarcher shadows_;
    std::unique_ptr<GridSampler> emission_;
    double step_;
    double sigmaMean_ = 0;
    bool grey_ = true;
    std::vector<Rgb> byLight_;  // directFluence's shares for the low orders (one per light)
    std::vector<const EnvironmentLight*> environments_;  // by light: the light when it is one, else null
    std::vector<const Light*> guides_;  // the point and distant lights, which guidedDirect draws towards
    bool guided_ = false;               // an anisotropic phase and some guides
};

}  // namespace lg
