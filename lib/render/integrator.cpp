#include "render/integrator.h"

#include <cmath>
#include <limits>
#include <vector>

#include "msg/msg_grid.h"
#include "render/bounces.h"
#include "scene/light_cache.h"
#include "volume/march.h"

namespace lg {

namespace {

// A light with the index-space direction of its (constant) shadow rays precomputed.
struct LightEntry {
    const Light* light;
    int samples;
    bool fixedDirection;  // distant light: same direction and irradiance everywhere
    Vec3 toLight;
    Rgb irradiance;  // fixedDirection: the light's value
    openvdb::Vec3d indexPerWorld;
    const LightCache* cache;  // null: shadow rays are marched
    const EnvironmentLight* environment;  // the light, when it is one (sampled with the phase)
};

// 1 − e^{−τ} given e^{−τ}: by its series where the subtraction would lose digits, which is
// nearly every step of thin smoke (an expm1 per step cost 5% of the demo's render).
inline float opacity(float tau, float transmittance) {
    if (tau < 1.0f / 32) return tau * (1 - tau * (0.5f - tau * (1.0f / 6)));  // relative error < τ³/24
    return 1 - transmittance;
}

}  // namespace

struct Integrator::State {
    const Scene& scene;
    const Shading& shading;
    RenderSettings settings;
    IntegratorNeeds needs;
    IndexMap map;
    SpanWalker primarySpans;
    DensitySampler density;
    ShadowMarcher shadows;
    std::unique_ptr<GridSampler> emission;
    const openvdb::math::Transform* emissionTransform = nullptr;  // when not sharing index space
    std::vector<LightEntry> lights;
    std::unique_ptr<MsgSampler> multiple;  // null: no multiple scattering
    std::unique_ptr<TracedBounces> bounces;  // ms_bounces > 0: traced bounces, then the MSG
    double primaryStep;     // world units: the fixed step, and the adaptive steps' shortest
    double primaryStepMax;  // world units: the adaptive steps' longest (<= primaryStep: fixed steps)
    const BrickMajorant* majorant = nullptr;  // non-null: adaptive steps
    bool anisotropic;    // a phase other than 1/(4π): every light sample weighs by its angle
    bool castShadows;    // false when shadow rays see no density (shadow_density_scale 0)
    bool greyExtinction;  // the same σ_t in every channel: one exponential serves all three
    std::unique_ptr<LegacyShadowMarcher> legacyShadows;  // quadrature "legacy"

    State(const Scene& s, const RenderSettings& rs, IntegratorNeeds n, const Msg* msg, const LightCaches* caches)
        : scene(s), shading(s.shading), settings(rs), needs(n), map(*s.volume->grids().density),
          primarySpans(s.emits() && n.emission && s.volume->grids().renderSpans
                           ? s.volume->grids().renderSpans.get()
                           : s.volume->grids().densitySpans.get()),
          density(s.volume->grids()),
          shadows(*s.volume, {s.shading.densityScale * s.shading.shadowDensityScale, s.shading.densityMax},
                  rs.shadowStep * s.volume->voxelSize(), minPositiveComponent(s.shading.extinction), rs.cutoff) {
        const VolumeGrids& grids = s.volume->grids();
        needs.emission = n.emission && s.emits();
        if (needs.emission) {
            emission = std::make_unique<GridSampler>(*grids.emission);
            if (!grids.emissionSharesIndexSpace) emissionTransform = &grids.emission->transform();
        }
        if (msg && n.multiple) multiple = std::make_unique<MsgSampler>(*msg);
        if (multiple && rs.msBounces > 0) bounces = std::make_unique<TracedBounces>(s, rs, *multiple, caches);
        primaryStep = rs.primaryStep * s.volume->voxelSize();
        primaryStepMax = std::min(rs.primaryStepMax, BrickMajorant::kReach) * s.volume->voxelSize();
        if (primaryStepMax > primaryStep && grids.majorant && !grids.majorant->empty() &&
            shading.extinction.maxComponent() > 0)
            majorant = grids.majorant.get();
        anisotropic = !shading.phase.isotropic();
        castShadows = shading.shadowDensityScale > 0 && shading.densityScale > 0;
        greyExtinction = shading.extinction.r == shading.extinction.g && shading.extinction.r == shading.extinction.b;
        if (rs.legacyQuadrature)
            legacyShadows = std::make_unique<LegacyShadowMarcher>(
                *s.volume, DensityMapping{s.shading.densityScale * s.shading.shadowDensityScale, s.shading.densityMax},
                rs.shadowStep * s.volume->voxelSize(), s.shading.extinction, rs.cutoff, /*jitter=*/true);
        if (needs.lights) {
            for (size_t l = 0; l < s.lights.size(); ++l) {
                const auto& light = s.lights[l];
                LightEntry e{light.get(), light->samples(), false, {}, {}, {}, caches ? caches->of(l) : nullptr,
                             dynamic_cast<const EnvironmentLight*>(light.get())};
                // The environment cache holds ∫ L T dω without direction: an anisotropic phase
                // needs the sky's samples themselves (drawn with the phase too, and marched).
                if (anisotropic && e.cache && e.cache->kind == LightCache::Kind::Environment) e.cache = nullptr;
                if (dynamic_cast<const DistantLight*>(light.get())) {
                    e.fixedDirection = true;
                    const LightSample ls = light->sample({0, 0, 0}, 0, 0);
                    e.toLight = ls.toLight;
                    e.irradiance = ls.value;
                    e.indexPerWorld = map.direction(e.toLight);
                }
                lights.push_back(e);
            }
        }
    }

    // The original LightGraph's march (RenderSettings::legacyQuadrature).
    void marchLegacy(Vec3 eye, Vec3 dir, RandomStream& rng, RadianceSample& out);

    Rgb shadowTransmittance(const openvdb::Vec3d& index, const openvdb::Vec3d& indexPerWorld, double distance,
                            RandomStream& rng) {
        if (!castShadows) return Rgb(1.0f);
        return ShadowMarcher::transmittance(shadows.march(index, indexPerWorld, distance, rng), shading.extinction);
    }

    // Irradiance-like estimate Σ_l (1/S_l) Σ_s value · T at a point, each sample weighed by
    // 4π p(θ) for the camera ray's direction `view` (1: isotropic, left out).
    Rgb incidentLight(Vec3 world, const openvdb::Vec3d& index, const Vec3& view, RandomStream& rng) {
        Rgb sum;
        for (const LightEntry& e : lights) {
            if (e.cache) {
                Rgb cached = cachedLight(e, world, index);
                if (anisotropic) {
                    const Vec3 toLight = e.fixedDirection ? e.toLight : e.light->sample(world, 0, 0).toLight;
                    cached = cached * phaseWeight(toLight, view);
                }
                sum += cached;
                continue;
            }
            Rgb lightSum;
            for (int s = 0; s < e.samples; ++s) {
                if (anisotropic && e.environment) {  // the phase's weight is in the sample's value
                    const float pick = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
                    const LightSample ls = sampleWithPhase(*e.environment, shading.phase, view, pick, u1, u2);
                    if (!ls.value.isBlack())
                        lightSum += ls.value * shadowTransmittance(index, map.direction(ls.toLight), ls.distance, rng);
                    continue;
                }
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
                Rgb value = ls.value * shadowTransmittance(index, dir, ls.distance, rng);
                if (anisotropic) value = value * phaseWeight(ls.toLight, view);
                lightSum += value;
            }
            sum += lightSum * (1.0f / float(e.samples));
        }
        return sum;
    }

    // 4π p(θ) of light arriving from `toLight` and scattered along `view` towards the eye: it
    // travels along −toLight and leaves along −view, so cos θ = toLight · view.
    float phaseWeight(const Vec3& toLight, const Vec3& view) const {
        return shading.phase.relativeToIsotropic(dot(toLight, view));
    }

    // One light's term from its cache (LightCache::incidentAt).
    Rgb cachedLight(const LightEntry& e, Vec3 world, const openvdb::Vec3d& index) const {
        const bool depth = e.cache->kind == LightCache::Kind::Depth;
        if (!castShadows && depth) return e.fixedDirection ? e.irradiance : e.light->sample(world, 0, 0).value;
        const double at[3] = {index.x(), index.y(), index.z()};
        if (depth && e.fixedDirection) return e.irradiance * e.cache->transmittanceAt(at, shading.extinction);
        return e.cache->incidentAt(*e.light, world, at, shading.extinction);
    }

    float emissionAt(Vec3 world, const openvdb::Vec3d& index) const {
        if (!emissionTransform) return emission->sample(index);
        return emission->sample(emissionTransform->worldToIndex(toVdb(world)));
    }

    RadianceSample trace(Vec3 eye, Vec3 dir, RandomStream& rng) {
        RadianceSample out;
        if (settings.legacyQuadrature) {
            marchLegacy(eye, dir, rng, out);
            return out;
        }
        StepReservoir reservoir;
        // The bounces' own stream: every other term keeps its numbers whatever ms_bounces is.
        RandomStream bounceRng = rng.split(0x626f756e6365ULL);
        march(eye, dir, rng, out, reservoir, bounceRng);
        if (reservoir.total > 0) out.multiple += reservoir.estimate(bounces->fluence(reservoir.point, dir, bounceRng));
        return out;
    }

    // The primary march: every term but traced bounces, which it only picks a point for.
    void march(Vec3 eye, Vec3 dir, RandomStream& rng, RadianceSample& out, StepReservoir& reservoir,
               RandomStream& bounceRng) {
        const openvdb::Vec3d indexOrigin = map.position(eye);
        const openvdb::Vec3d indexPerWorld = map.direction(dir);
        if (!primarySpans.start(indexOrigin, indexPerWorld, map.worldPerIndex, 0, kFarDistance)) return;
        // Shadow rays draw from their own stream: the camera ray's numbers (and so every AOV)
        // stay the same whichever AOVs are requested.
        RandomStream lightRng = rng.split(0x6c69676874ULL);
        const double jitter = rng.uniform();
        const Rgb& sigmaT = shading.extinction;
        const Rgb singleWeight = shading.albedo * float(kInv4Pi);  // albedo x isotropic phase (see phaseWeight)
        Rgb T(1.0f);
        // One step of length h sampled at t: its sources weigh by the exact integral over the
        // step for constant density (the opacity). False once the ray is done.
        const auto stepAt = [&](double t, double h) {
            const openvdb::Vec3d index = indexOrigin + indexPerWorld * t;
            const float rho = shading.primaryDensity(density.sample(index));
            if (rho <= 0) {  // radiance-like emission needs an opaque medium to show
                if (needs.emission && !shading.emissionIsRadiance) {
                    const Rgb j = shading.emission(emissionAt(eye + dir * t, index));
                    if (!j.isBlack()) out.emission += T * j * float(h);
                }
                return true;
            }
            Rgb stepT, weight;  // transmittance over the step; weight of the sources at t
            if (greyExtinction) {
                const float tau = sigmaT.r * rho * float(h);
                stepT = Rgb(std::exp(-tau));
                weight = Rgb(opacity(tau, stepT.r));
            } else {
                for (int c = 0; c < 3; ++c) {
                    const float tau = sigmaT[c] * rho * float(h);
                    stepT[c] = std::exp(-tau);
                    weight[c] = opacity(tau, stepT[c]);
                }
            }
            const Vec3 world = eye + dir * t;
            if (needs.lights && !lights.empty())
                out.single += T * weight * singleWeight * incidentLight(world, index, dir, lightRng);
            if (needs.emission) {
                // Emission j per unit length weighs by ∫T ds = weight / σ_t ρ; radiance-like by weight.
                const Rgb j = shading.emission(emissionAt(world, index));
                if (!j.isBlack()) {
                    Rgb w = weight;
                    if (!shading.emissionIsRadiance)
                        for (int c = 0; c < 3; ++c) w[c] = sigmaT[c] > 0 ? weight[c] / (sigmaT[c] * rho) : float(h);
                    out.emission += T * w * j;
                }
            }
            if (bounces)
                reservoir.offer(world, T * weight * shading.albedo * float(kInv4Pi), bounceRng);
            else if (multiple)
                out.multiple += T * weight * multiple->radiance(multiple->raw(toVdb(world)), rho, toVdb(world), dir);
            T = T * stepT;
            if (settings.cutoff > 0 && T.maxComponent() < settings.cutoff) {
                if (rng.uniform() < 0.5f) {  // Russian roulette: unbiased termination
                    T = Rgb();
                    return false;
                }
                T = T * 2.0f;
            }
            return T.maxComponent() > 0;  // opaque: nothing further is visible
        };
        double t0, t1;
        if (!majorant) {
            // A fixed jittered lattice of steps along the whole ray.
            const double step = primaryStep;
            const double offset = jitter * step;
            while (primarySpans.next(t0, t1)) {
                const double k = std::ceil((t0 - offset) / step);
                for (double t = offset + std::max(k, 0.0) * step; t <= t1; t += step)
                    if (!stepAt(t, step)) {
                        out.transmittance = T;
                        return;
                    }
            }
            out.transmittance = T;
            return;
        }
        // Adaptive steps: as long as keeps the optical depth of a step under the target by the
        // density's brick bound where it starts (a bound within kReach voxels), each sampled at
        // the ray's jittered fraction of it: an unbiased estimate of ∫ρ on every step.
        const float sigmaMax = sigmaT.maxComponent();
        const double opticalStep = settings.primaryOpticalStep;
        // Consecutive steps mostly read the same brick bound: its step is kept, not divided again.
        float lastBound = -1;
        double lastStep = primaryStepMax;
        while (primarySpans.next(t0, t1)) {
            for (double s = t0; s < t1;) {
                const float bound = shading.primaryDensity(majorant->at(indexOrigin + indexPerWorld * s));
                if (bound != lastBound) {
                    lastBound = bound;
                    lastStep = primaryStepMax;
                    if (bound > 0)
                        lastStep = std::clamp(opticalStep / (double(sigmaMax) * bound), primaryStep, primaryStepMax);
                    else if (needs.emission)
                        lastStep = primaryStep;  // emission without density: keep its detail
                }
                const double end = std::min(s + lastStep, t1);
                if (!(end > s)) break;  // what is left of the span is below the precision of s
                if (!stepAt(s + jitter * (end - s), end - s)) {
                    out.transmittance = T;
                    return;
                }
                s = end;
            }
        }
        out.transmittance = T;
    }
};

// The original LightGraph's quadrature (RenderSettings::legacyQuadrature). Its steps are in
// voxels of the density grid; here in world units, step = voxels x voxel size.
void Integrator::State::marchLegacy(Vec3 eye, Vec3 dir, RandomStream& rng, RadianceSample& out) {
    const openvdb::Vec3d indexOrigin = map.position(eye);
    const openvdb::Vec3d indexPerWorld = map.direction(dir);
    if (!primarySpans.start(indexOrigin, indexPerWorld, map.worldPerIndex, 0, kFarDistance)) return;
    RandomStream lightRng = rng.split(0x6c69676874ULL);
    const double step = settings.primaryStep * map.worldPerIndex, voxel = map.worldPerIndex;
    const float cutoff = settings.cutoff;
    const Rgb singleWeight = shading.albedo * float(kInv4Pi);
    Rgb T(1.0f);
    double t0, t1;
    while (primarySpans.next(t0, t1)) {
        double h = legacyStep(step, true, rng);
        for (double t = legacyFirstSample(t0, step); t <= t1; t += h) {
            const openvdb::Vec3d index = indexOrigin + indexPerWorld * t;
            const float rho = shading.primaryDensity(density.sample(index));
            if (float(rho * voxel) < cutoff) continue;
            const Rgb stepT = exp(shading.extinction * (-rho * float(h)));
            const Rgb weight = T * (Rgb(1.0f) - stepT);  // its sources at the step's start
            const Vec3 world = eye + dir * t;
            if (needs.lights) {
                Rgb incident;
                for (const LightEntry& e : lights) {
                    Rgb lightSum;
                    for (int s = 0; s < e.samples; ++s) {
                        const float u1 = rng.uniform(), u2 = rng.uniform();
                        const LightSample ls = e.light->sample(world, u1, u2);
                        if (ls.value.isBlack()) continue;
                        Rgb value = ls.value;
                        if (castShadows)
                            value = value * legacyShadows->transmittance(index, map.direction(ls.toLight), ls.distance,
                                                                         lightRng);
                        if (anisotropic) value = value * phaseWeight(ls.toLight, dir);
                        lightSum += value;
                    }
                    incident += lightSum * (1.0f / float(e.samples));
                }
                out.single += weight * singleWeight * incident;
            }
            if (needs.emission) {
                Rgb w = weight;  // a radiance (emission_model opacity, the original's) weighs by opacity
                if (!shading.emissionIsRadiance)  // per length: by ∫T ds over the step
                    for (int c = 0; c < 3; ++c)
                        w[c] = shading.extinction[c] > 0 ? weight[c] / (shading.extinction[c] * rho) : T[c] * float(h);
                out.emission += w * shading.emission(emissionAt(world, index));
            }
            if (multiple) out.multiple += weight * multiple->radiance(multiple->raw(toVdb(world)), rho, toVdb(world), dir);
            T = T * stepT;
            if (T.r * T.r + T.g * T.g + T.b * T.b < cutoff) {
                out.transmittance = Rgb();  // opaque from here (the original kept the residue, SPEC §8 B9)
                return;
            }
            h = legacyStep(step, true, rng);
        }
    }
    out.transmittance = T;
}

Integrator::Integrator(const Scene& scene, const RenderSettings& settings, IntegratorNeeds needs, const Msg* msg,
                       const LightCaches* caches)
    : state_(std::make_unique<State>(scene, settings, needs, msg, caches)) {}

Integrator::~Integrator() = default;

RadianceSample Integrator::trace(Vec3 eye, Vec3 direction, RandomStream& rng) {
    return state_->trace(eye, direction, rng);
}

}  // namespace lg
