// Self-calibration of a baked MSG by path-traced probes: unbiased estimates of the multiply
// scattered fluence at points drawn in proportion to the medium's density (random walks with
// next-event estimation), compared with what the MSG lookup gives there, and a smooth
// per-channel correction field fitted to the ratio and applied to every MSG voxel. The probes
// also measure how good the corrected estimate is, which the MSG reports as its own quality.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/context.h"
#include "core/math.h"
#include "scene/scene.h"

namespace lg {

class ParamReader;
struct MsgGrid;

// A factor of the MSG lookup as a function of the full-resolution density: piecewise linear in
// log density between knots, constant beyond them; empty means 1. It carries what the coarse
// grid cannot hold (lower multiple scattering in thin wisps and at silhouettes than in the cores
// the grid's value comes from) and is fitted by the probes.
struct DensityResponse {
    std::vector<float> logDensity, factor;  // increasing knots and the factor at each

    bool empty() const { return logDensity.empty(); }

    // Where rho falls between knots: the factor there is (1 - t) factor[k] + t factor[k + 1]
    // (t = 0 at and below the first knot, t = 1 at and above the last). Needs two knots or more.
    void locate(float rho, size_t& k, float& t) const {
        const float x = std::log(std::max(rho, 1e-30f));
        if (x <= logDensity.front()) {
            k = 0, t = 0;
            return;
        }
        if (x >= logDensity.back()) {
            k = logDensity.size() - 2, t = 1;
            return;
        }
        k = 1;
        while (x > logDensity[k]) ++k;
        t = (x - logDensity[k - 1]) / (logDensity[k] - logDensity[k - 1]);
        --k;
    }

    float operator()(float rho) const {
        if (logDensity.empty()) return 1.0f;
        size_t k;
        float t;
        locate(rho, k, t);
        return t == 1 ? factor[k + 1] : factor[k] + (factor[k + 1] - factor[k]) * t;
    }
};

// The lookup's density mask clamp(max(ρ, floor) / saturation, 0, 1)^power, floor =
// maskFloor(response): below the densities the probes saw, mask × response stays at its value
// there instead of falling as ρ^power, because multiple scattering in a faint fringe is that of
// the medium around it (the fringe of the study scenes came out ×0.07–0.26 of the reference's
// with the mask falling). `saturation` is the density at which the mask reaches 1
// (scatter_mask_density).
inline float maskFloor(const DensityResponse& response) {
    return response.empty() ? 0.0f : std::exp(response.logDensity.front());
}
inline float densityMask(float rho, float power, float floor, float saturation) {
    if (!(power > 0)) return 1.0f;
    const float clamped = std::clamp(std::max(rho, floor) / saturation, 0.0f, 1.0f);
    return power == 1.0f ? clamped : std::pow(clamped, power);  // the default without a pow per lookup
}

struct CalibrationSettings {
    bool enabled = true;
    int probes = 32768;        // probe positions; each is estimated by two independent walks
    int kernelProbes = 384;    // probes under the correction kernel, on average
    // With an anisotropic phase, probes and kernelProbes times this (the same kernel radius): the
    // directional term is fitted to the probes' flux estimates, noisier than their fluence.
    int directionalProbes = 4;
    double priorProbes = 4;    // weight, in probes, of the global ratio a local one shrinks to
    double step = 2;           // free-flight and shadow-ray step, in density voxels
    int densityKnots = 8;      // knots of the fitted DensityResponse (0: none)
    int contrastKnots = 8;     // knots of the fitted contrast response (CalibrationReport::contrast; 0: none)
    int opennessKnots = 8;     // knots of the openness response baked into the grid (calibrateMsg; 0: none), isotropic phases only
    bool keepProbes = false;   // the report keeps the probes as traced (ProbeRecord) for analysis
    bool visibleWeighting = true;  // probes in proportion to density x transmittance to outside
    int maxBounces = 10000;    // walks stop here (roulette ends them long before in practice)
    float cutoff = 0.005f;     // shadow rays: Russian roulette below this transmittance
    uint32_t seed = 0;

    // The probes and the probes under the kernel that a bake through `phase` uses.
    int probesFor(const Phase& phase) const { return phase.isotropic() ? probes : probes * directionalProbes; }
    int kernelProbesFor(const Phase& phase) const {
        return phase.isotropic() ? kernelProbes : kernelProbes * directionalProbes;
    }
    // The openness response's knots through `phase`: none under an anisotropic phase, where over
    // four seeds of the twelve anisotropic scenes of bench/trade/held_out.py it raised the
    // in-volume MS error of six (by 0.006-0.016: cloud_g85 0.172 -> 0.188, thick_g8 0.197 ->
    // 0.210) and lowered two (fire_sun_g8 0.223 -> 0.209, plume_sun_2lobe 0.187 -> 0.179): the
    // image there also carries the directional term, fitted over twice the correction's kernel.
    int opennessKnotsFor(const Phase& phase) const { return phase.isotropic() ? opennessKnots : 0; }

    // "auto" decides by the energy model: probes for escape, none for conserve (the original's).
    static CalibrationSettings fromParams(const ParamReader& params, bool escapeEnergy);
};

// The correction's kernel radius: a ball that holds `kernelProbes` of `probes` on average over
// the volume's active region (world units). It is set by the probe count, not by the density's
// resolution.
double correctionKernelRadius(const Volume& volume, double probes, double kernelProbes);

struct ProbeRecord;  // below

// What the probes measured. Energies are over the probes, i.e. weighted by the medium's mass.
struct CalibrationReport {
    int probes = 0;             // 0: not calibrated
    Rgb graphRatio{1.0f};       // MS fluence of the probes / the graph's estimate there, before correction
    double energyError = 0;     // relative standard error of the corrected MS energy (probe noise)
    double estimatedError = 0;  // relative RMS error of the corrected MS at the probes: the leave-one-out
                                // misfit net of the probes' noise, and the correction's own noise
    double graphError = 0;      // the same for the uncorrected estimate scaled by graphRatio
    double msToSingle = 0;      // MS fluence / single-scattering (direct) fluence at the probes
    double seconds = 0;         // wall clock of probes and correction
    DensityResponse response;   // the lookup's density factor fitted with the grid's correction
    // A factor of the lookup as a function of the density's contrast ρ / ρ̄, ρ̄ its mean over the
    // MSG voxel around the point (MsgGrid::meanDensity), in the same piecewise-linear form (its
    // "log density" is log ρ / ρ̄). Multiple scattering is smooth: it does not follow the density
    // up into a filament denser than its surroundings or down into a gap, as the density mask and
    // response (functions of ρ alone) make the lookup do. Empty: 1.
    DensityResponse contrast;
    std::shared_ptr<const ProbeRecord> record;  // with CalibrationSettings::keepProbes, else null
};

// Sets grid.meanDensity: at each active voxel of the MSG, the mean primary density of `scene`
// over the voxel (27 points), which the lookup's contrast response reads (trilinear) as ρ̄.
// Deterministic: a bake and a read of its file compute the same grid.
void attachMeanDensity(const Context& context, const Scene& scene, MsgGrid& grid);

// The probes of one bake: positions and two independent estimates of the multiply scattered
// fluence at each (per channel), and the direct (single-scattering) fluence there.
struct ProbeSet {
    std::vector<Vec3> positions;
    std::vector<Rgb> first, second;  // two walks per probe: their difference measures the noise
    std::vector<Rgb> direct;
    // With an anisotropic phase: the net flux F = ∫ L ω' dω' of the multiply scattered light at
    // each probe (a luminance vector, from both walks: each estimates the light arriving against
    // its first direction ω), which the grid's directional term is fitted to. Empty when isotropic.
    std::vector<Vec3> flux;
    // With an anisotropic phase, the same two of each light's light scattered at most
    // MediumWalk::kLowOrders times (its fluence as luminance), which the grid holds apart
    // (MsgGrid::low), probe by probe and light by light ([probe × lights + light]). Empty when
    // isotropic.
    size_t lights = 0;
    std::vector<Vec3> lowFlux;
    std::vector<float> lowFluence;
    double seconds = 0;
    // Multiply over singly scattered fluence over all probes (luminance); 0 without probes.
    double msToSingle() const;
    // Bytes `count` probes hold with `lights` lights' low orders (for the context's memory limit).
    static double bytes(size_t count, size_t lights) {
        return double(count) * (2 * sizeof(Vec3) + 3 * sizeof(Rgb) + lights * (sizeof(Vec3) + sizeof(float)));
    }
};

// The probes of a bake as traced, kept for analysis (CalibrationSettings::keepProbes,
// lg_msg_probes), with each probe's openness to the outside (opennessToOutside of the MSG's mean
// density, trilinear at the probe), the feature the grid's openness response is fitted in.
struct ProbeRecord {
    ProbeSet probes;
    std::vector<float> openness;
};

// Traces the probes through `lights` (the scene the MSG is baked for). Deterministic: each
// probe draws from its own stream keyed by (seed, probe). Throws Cancelled.
ProbeSet traceProbes(const Context& context, const Scene& lights, const CalibrationSettings& settings);

// The probes as the correction's fit reads them: any probe whose fluence exceeds kTailCap (20)
// times the mean of its neighbours within `radius` (the correction's kernel radius) scaled down
// to that, every value alike, and what is cut spread over a kernel three times wider, keeping
// the sum over the probes. `lo`, `hi`: a box holding them. Throws InvalidArgument (memory limit).
ProbeSet smoothHeavyTails(const Context& context, const ProbeSet& probes, double radius, const Vec3& lo, const Vec3& hi);

// Fits the correction of `grid` (the scene's raw MSG) to the probes — a smooth field in space and
// a response in each voxel's openness to the outside (opennessToOutside of the mean density),
// which multiply every voxel of `grid`, and the density and contrast responses of the lookup (in
// the report).
CalibrationReport calibrateMsg(const Context& context, const Scene& lights, const ProbeSet& probes, MsgGrid& grid,
                               const CalibrationSettings& settings);

}  // namespace lg
