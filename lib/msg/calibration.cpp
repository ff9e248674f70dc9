// Path-traced probes and the MSG correction they fit (see calibration.h). A probe's walks are
// scene/medium_walk.h's: unbiased estimates of the multiply scattered fluence at the probe.
#include "msg/calibration.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/params.h"
#include "core/rng.h"
#include "msg/kernel_lattice.h"
#include "msg/msg_grid.h"
#include "msg/openness.h"
#include "scene/medium_walk.h"
#include "volume/active_region.h"
#include "volume/march.h"

namespace lg {

CalibrationSettings CalibrationSettings::fromParams(const ParamReader& p, bool escapeEnergy) {
    CalibrationSettings s;
    const std::string mode = p.getString("calibration");
    if (mode != "auto" && mode != "probes" && mode != "off")
        fail(Status::InvalidArgument, "parameter 'calibration' is '" + mode + "': use 'auto', 'probes' or 'off'");
    s.enabled = mode == "probes" || (mode == "auto" && escapeEnergy);
    s.probes = int(p.getInt("probes"));
    s.kernelProbes = int(p.getInt("probe_kernel"));
    s.directionalProbes = int(p.getInt("directional_probes"));
    s.step = p.getFloat("probe_step");
    const std::string weighting = p.getString("probe_weighting");
    if (weighting != "visible" && weighting != "mass")
        fail(Status::InvalidArgument, "parameter 'probe_weighting' is '" + weighting + "': use 'visible' or 'mass'");
    s.visibleWeighting = weighting == "visible";
    s.densityKnots = int(p.getInt("probe_density_knots"));
    s.contrastKnots = int(p.getInt("probe_contrast_knots"));
    s.opennessKnots = int(p.getInt("probe_openness_knots"));
    const std::string keep = p.getString("keep_probes");
    if (keep != "on" && keep != "off")
        fail(Status::InvalidArgument, "parameter 'keep_probes' is '" + keep + "': use 'on' or 'off'");
    s.keepProbes = keep == "on";
    s.cutoff = float(p.getFloat("cutoff"));
    s.seed = uint32_t(p.getInt("seed"));
    return s;
}

double ProbeSet::msToSingle() const {
    double ms = 0, single = 0;
    for (size_t p = 0; p < positions.size(); ++p) {
        ms += 0.5 * double(first[p].luminance() + second[p].luminance());
        single += double(direct[p].luminance());
    }
    return single > 0 ? ms / single : (ms > 0 ? HUGE_VAL : 0.0);
}

namespace {

constexpr uint64_t kProbeSalt = 0x70726f6265ULL;  // "probe"
// Tries per probe (rays from outside, or uniform draws weighed by density) before it is given
// up: an accepted position keeps the exact distribution whatever the cap, which only bounds the
// cost where rays rarely collide (a thin medium, or a small one in a wide bounding sphere).
constexpr int kPlacementAttempts = 256;
// The lattice of the flights that place probes seen from outside, in density voxels: fine enough
// that a collision's position follows the trilinear density within its step.
constexpr double kPlacementStep = 0.5;
// One shadow ray per light at each collision: a walk averages over many collisions already, so
// a light's own sample count (set for the render's noise) would mostly multiply the cost.
constexpr int kShadowRaysPerLight = 1;

// Largest raw value of the grid's active voxels and tiles.
float maxActiveValue(const openvdb::FloatGrid& grid) {
    float m = 0;
    for (auto it = grid.cbeginValueOn(); it; ++it) m = std::max(m, *it);
    return m;
}

// A sphere holding every active voxel of a grid, in world space: where rays from outside start.
struct BoundingSphere {
    Vec3 centre;
    double radius = 0;
    explicit BoundingSphere(const openvdb::FloatGrid& grid) {
        const openvdb::CoordBBox box = grid.evalActiveVoxelBoundingBox();
        if (box.empty()) return;
        const openvdb::Vec3d lo = box.min().asVec3d() - 0.5, hi = box.max().asVec3d() + 0.5;
        Vec3 corners[8];
        for (int k = 0; k < 8; ++k) {
            const openvdb::Vec3d w =
                grid.indexToWorld(openvdb::Vec3d(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z()));
            corners[k] = {w.x(), w.y(), w.z()};
            centre = centre + corners[k] * 0.125;
        }
        for (const Vec3& c : corners) radius = std::max(radius, length(c - centre));
    }
};

// Probe positions and their walks through one scene's medium. One instance per thread.
class ProbeTracer {
public:
    ProbeTracer(const Scene& scene, const CalibrationSettings& settings, const ActiveRegion& region,
                const BoundingSphere& bounds, float densityMax)
        : settings_(settings), region_(region), bounds_(bounds), grid_(*scene.volume->grids().density), density_(scene.volume->grids()),
          walk_(scene, settings.step, settings.cutoff, nullptr, kShadowRaysPerLight), extinction_(scene.shading.extinction),
          minExtinction_(std::min({extinction_.r, extinction_.g, extinction_.b})),
          densityMax_(walk_.medium()(densityMax)),
          lowOrders_(std::min(scene.lights.size(), MsgGrid::kMaxLowOrderLights)), lowFlux_(lowOrders_.size()) {}

    // A position drawn in proportion to the medium's density, or with visibility weighting to
    // density times the mean transmittance to outside (how likely a camera anywhere sees the
    // point); false when none was found within the attempts.
    bool drawPosition(RandomStream& rng, Vec3& out) {
        if (densityMax_ <= 0) return false;
        return settings_.visibleWeighting && minExtinction_ > 0 ? drawSeen(rng, out) : drawInMass(rng, out);
    }

    Rgb directFluence(const Vec3& p, RandomStream& rng) { return walk_.directFluence(p, rng); }

    // One unbiased estimate of the multiply scattered fluence at x (the walk ends by roulette),
    // and in `flux` that of its net flux, luminance only (MediumWalk::fluence). `low` and
    // `lowFlux` (one per light) add the same two of each light's light scattered at most
    // MediumWalk::kLowOrders times, halved (the probe's two walks are averaged).
    // Both null when the phase is isotropic.
    Rgb walk(const Vec3& x, RandomStream& rng, Vec3& flux, float* low, Vec3* lowFlux) {
        std::fill(lowOrders_.begin(), lowOrders_.end(), Rgb());
        std::fill(lowFlux_.begin(), lowFlux_.end(), Vec3());
        flux = Vec3();
        const Rgb phi = walk_.fluence(x, 0, settings_.maxBounces, rng, [](const Vec3&, float, const Vec3&) { return Rgb(); },
                                      nullptr, &flux, low ? lowOrders_.data() : nullptr, low ? lowFlux_.data() : nullptr,
                                      lowOrders_.size());
        for (size_t l = 0; low && l < lowOrders_.size(); ++l) {
            low[l] += 0.5f * lowOrders_[l].luminance();
            lowFlux[l] = lowFlux[l] + lowFlux_[l] * 0.5;
        }
        return phi;
    }

private:
    // Rejection from uniform draws in the active voxels by density.
    bool drawInMass(RandomStream& rng, Vec3& out) {
        for (int attempt = 0; attempt < kPlacementAttempts; ++attempt) {
            const openvdb::Vec3d index = region_.draw(rng);
            const float rho = walk_.medium()(density_.sample(index));
            if (!(rho > 0) || rng.uniform() * densityMax_ >= rho) continue;
            const openvdb::Vec3d w = grid_.indexToWorld(index);
            out = {w.x(), w.y(), w.z()};
            return true;
        }
        return false;
    }

    // Density times the mean over directions ω and channels c of e^{-σ_c τ(x, ω)}, τ the density
    // depth from x to outside along ω, is the density of first collisions of rays entering the
    // medium along -ω from a uniform point of a disc across it (area times distance is volume),
    // their flights drawn with extinction σ_c, c uniform, kept with probability min σ / σ_c.
    // One such flight per position on average on dense media, against the ~50 marches and ~150
    // draws that rejecting uniform positions by a transmittance test took on the demo cloud.
    bool drawSeen(RandomStream& rng, Vec3& out) {
        for (int attempt = 0; attempt < kPlacementAttempts; ++attempt) {
            const Vec3 towards = uniformSphereDirection(rng);
            const int c = std::min(int(rng.uniform() * 3), 2);
            const float sigma = extinction_[c];
            if (rng.uniform() * sigma >= minExtinction_) continue;
            const Vec3 a = normalize(cross(std::abs(towards.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0}, towards));
            const Vec3 b = cross(towards, a);
            const double r = bounds_.radius * std::sqrt(double(rng.uniform())), phi = 2 * kPi * double(rng.uniform());
            const Vec3 origin =
                bounds_.centre + towards * (2 * bounds_.radius) + a * (r * std::cos(phi)) + b * (r * std::sin(phi));
            const double target = -std::log(1.0 - double(rng.uniform())) / double(sigma);
            if (walk_.flight(origin, -towards, target, kPlacementStep, rng, out)) return true;
        }
        return false;
    }

    const CalibrationSettings& settings_;
    const ActiveRegion& region_;
    const BoundingSphere& bounds_;
    const openvdb::FloatGrid& grid_;
    DensitySampler density_;
    MediumWalk walk_;
    Rgb extinction_;
    double minExtinction_;
    float densityMax_;
    std::vector<Rgb> lowOrders_;  // one walk's fluence and flux, by light
    std::vector<Vec3> lowFlux_;
};

// The correction from kernel sums of the probes' fluence F and of the lookup G around a point:
// their local ratio, shrunk towards the global one by `priorProbes` probes' worth of the mean
// lookup where few probes are near.
class Shrinkage {
public:
    Shrinkage(const std::vector<Rgb>& fluence, const std::vector<Rgb>& graph, double priorProbes) {
        Rgb sumFluence, sumGraph;
        for (size_t p = 0; p < fluence.size(); ++p) {
            sumFluence += fluence[p];
            sumGraph += graph[p];
        }
        const float n = float(std::max<size_t>(fluence.size(), 1));
        for (int c = 0; c < 3; ++c) {
            globalRatio_[c] = sumGraph[c] > 0 ? sumFluence[c] / sumGraph[c] : 1.0f;
            priorGraph_[c] = float(priorProbes) * sumGraph[c] / n;
        }
    }

    Rgb operator()(const Rgb& fluence, const Rgb& graph) const {
        Rgb c;
        for (int k = 0; k < 3; ++k) {
            const float den = graph[k] + priorGraph_[k];
            c[k] = den > 0 ? (fluence[k] + globalRatio_[k] * priorGraph_[k]) / den : globalRatio_[k];
        }
        return c;
    }

private:
    Rgb globalRatio_, priorGraph_;
};

// Knots of a density response as hat functions: probe p's lookup is base[p] x (the factors of
// knots k[p] and k[p] + 1, weighted 1 - t[p] and t[p]). With no response, one knot of factor 1.
// Or, for a response baked into the grid's voxels (interpolated), any weights over the knots
// summing to 1 per probe: dense[p × count + k].
struct KnotWeights {
    size_t count = 1;
    std::vector<size_t> k;
    std::vector<float> t;
    std::vector<float> dense;

    KnotWeights(const DensityResponse& r, const std::vector<float>& rho)
        : count(r.empty() ? 1 : r.factor.size()), k(rho.size(), 0), t(rho.size(), 0.0f) {
        if (!r.empty())
            for (size_t p = 0; p < rho.size(); ++p) r.locate(rho[p], k[p], t[p]);
    }

    // The weights of a (non-empty) response r of a feature held at the MSG's voxels, as the
    // trilinear lookup at each probe reads it when the voxels are multiplied by r: each corner's
    // hats, weighted by the corner's share of the lookup (trilinear weight x the voxel's luminance;
    // the raw grid's: the correction in space, applied after, varies little across a voxel).
    // feature(ijk) is the feature at voxel ijk; a probe whose corners are all 0 reads it trilinear.
    template <typename Feature>
    static KnotWeights interpolated(const DensityResponse& r, const std::vector<Vec3>& positions, const MsgGrid& grid,
                                    Feature&& feature) {
        KnotWeights w(r, {});
        w.dense.assign(positions.size() * w.count, 0.0f);
        const auto accessor = grid.grid->getConstAccessor();
        const double inverseVoxel = 1.0 / grid.grid->voxelSize().x();
        for (size_t p = 0; p < positions.size(); ++p) {
            const Vec3 u = positions[p] * inverseVoxel;
            const openvdb::Coord base = openvdb::Coord::floor(toVdb(u));
            const double f[3] = {u.x - base.x(), u.y - base.y(), u.z - base.z()};
            float* out = &w.dense[p * w.count];
            double total = 0, interpolated = 0;
            for (int c = 0; c < 8; ++c) {
                const openvdb::Coord ijk = base.offsetBy(c & 1, (c >> 1) & 1, c >> 2);
                const double trilinear = (c & 1 ? f[0] : 1 - f[0]) * (c & 2 ? f[1] : 1 - f[1]) * (c & 4 ? f[2] : 1 - f[2]);
                const openvdb::Vec3s m = accessor.getValue(ijk);
                const double share = trilinear * double(Rgb(m.x(), m.y(), m.z()).luminance());
                const float value = feature(ijk);
                interpolated += trilinear * value;
                if (!(share > 0)) continue;
                size_t k;
                float t;
                r.locate(value, k, t);
                out[k] += float(share * (1 - t));
                out[k + 1] += float(share * t);
                total += share;
            }
            if (total > 0) {
                for (size_t k = 0; k < w.count; ++k) out[k] = float(out[k] / total);
            } else {
                size_t k;
                float t;
                r.locate(float(interpolated), k, t);
                out[k] = 1 - t, out[k + 1] = t;
            }
        }
        return w;
    }

    // f(knot, weight) for the knots of probe p's factor.
    template <typename F>
    void each(size_t p, F&& f) const {
        if (!dense.empty()) {
            for (size_t j = 0; j < count; ++j)
                if (dense[p * count + j] != 0) f(j, dense[p * count + j]);
            return;
        }
        f(k[p], 1 - t[p]);
        f(k[p] + 1, t[p]);
    }
    // Probe p's factor under response r (non-empty).
    float factor(const DensityResponse& r, size_t p) const {
        float sum = 0;
        each(p, [&](size_t j, float weight) { sum += weight * r.factor[j]; });
        return sum;
    }
};

// Kernel sums at every probe that the fit's rounds share, so that refitting the density
// response costs no further pass over the probes' neighbours: the probes' fluence, the lookup
// without its response split by knot (what each knot's factor multiplies), and Σ w² × the
// probes' noise variance (luminance).
struct ProbeSums {
    std::vector<Rgb> fluence, byKnot;  // byKnot[p * knots + k]
    std::vector<double> noise;
    size_t knots = 1;

    Rgb graph(size_t p, const DensityResponse& r) const {
        if (r.empty()) return byKnot[p];
        Rgb g;
        for (size_t k = 0; k < knots; ++k) g += byKnot[p * knots + k] * r.factor[k];
        return g;
    }
};

// Knots evenly spaced in log density between the 2% and 98% quantiles of the probes' densities,
// all with factor 1; none when the probes see (nearly) one density.
DensityResponse initialResponse(const std::vector<float>& rho, int knots) {
    DensityResponse r;
    if (knots < 2 || rho.size() < 64) return r;
    std::vector<float> logs;
    for (float v : rho)
        if (v > 0) logs.push_back(std::log(v));
    if (logs.size() < 64) return r;
    std::sort(logs.begin(), logs.end());
    const float lo = logs[logs.size() / 50], hi = logs[logs.size() - 1 - logs.size() / 50];
    if (!(hi - lo > 1e-3f)) return r;
    for (int k = 0; k < knots; ++k) {
        r.logDensity.push_back(lo + (hi - lo) * float(k) / float(knots - 1));
        r.factor.push_back(1.0f);
    }
    return r;
}

// One multiplicative update of the response's factors: at each knot, the probes' fluence over
// what the current fit predicts, both under the knot's hat function, shrunk towards no change by
// `prior` probes' worth, to the power `relaxation`; then rescaled so that the lookup keeps its
// mean over the probes.
void refitResponse(DensityResponse& r, const KnotWeights& hats, const std::vector<Rgb>& fluence,
                   const std::vector<float>& predicted, const std::vector<Rgb>& base, double prior,
                   double relaxation = 1) {
    const size_t knots = r.factor.size();
    std::vector<double> measured(knots, 0.0), fitted(knots, 0.0);
    double meanPredicted = 0;
    for (size_t p = 0; p < base.size(); ++p) {
        meanPredicted += predicted[p];
        const double phi = fluence[p].luminance();
        hats.each(p, [&](size_t k, float w) {
            measured[k] += w * phi;
            fitted[k] += w * predicted[p];
        });
    }
    meanPredicted /= double(base.size());
    for (size_t k = 0; k < knots; ++k) {
        const double lookup = fitted[k] + prior * meanPredicted;  // 0 where the lookup is 0: nothing to scale
        if (lookup > 0) {
            const double ratio = (measured[k] + prior * meanPredicted) / lookup;
            r.factor[k] *= float(relaxation == 1 ? ratio : std::pow(ratio, relaxation));
        }
    }
    double before = 0, after = 0;
    for (size_t p = 0; p < base.size(); ++p) {
        before += base[p].luminance();
        after += base[p].luminance() * hats.factor(r, p);
    }
    if (after > 0)
        for (float& f : r.factor) f *= float(before / after);
}

// Runs f(p) for every probe index in parallel (each writes only its own outputs, so results do
// not depend on the thread count).
template <typename F>
void forEachProbe(const Context& context, size_t n, F&& f) {
    context.run([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& range) {
            for (size_t p = range.begin(); p != range.end(); ++p) f(p);
        });
    });
}

// The directional term's kernel radius over the correction's. Over graph and bake seeds 0-3 of the
// four anisotropic scenes of bench/trade/held_out.py, 2 against 1 (the same kernel) lowered the
// MS error on all four (0.305 / 0.256 / 0.151 / 0.266 -> 0.287 / 0.244 / 0.134 / 0.258;
// docs/trade.md): the flux needs more smoothing than the fluence. A smaller one was worse.
constexpr double kFluxKernelScale = 2.0;

// The kernel's weight at its radius (as the MSG kernel's), and the nodes a calibration lattice
// holds at most (8 MB per channel; a sparse volume in a wide box gets a coarser lattice).
constexpr double kKernelTailWeight = 0.1;
constexpr double kMaxLatticeNodes = 1 << 21;

// Kernel sums of value(q) (an Rgb per probe q at `sources`, or at `at` when null) gathered at
// every point of `at`, handed to store(i, sum). The lattice is cleared and reused.
template <typename Value, typename Store>
void gatherSums(const Context& context, KernelLattice& lattice, const std::vector<Vec3>& at, Value&& value,
                Store&& store, const std::vector<Vec3>* sources = nullptr) {
    const std::vector<Vec3>& from = sources ? *sources : at;
    lattice.clear();
    for (size_t q = 0; q < from.size(); ++q) {
        const Rgb v = value(q);
        if (v.isBlack()) continue;
        const float f[3] = {v.r, v.g, v.b};
        lattice.splat(from[q], f);
    }
    lattice.blur(context);
    forEachProbe(context, at.size(), [&](size_t i) {
        float f[3];
        lattice.gather(at[i], f);
        store(i, Rgb(f[0], f[1], f[2]));
    });
}

// gatherSums of one value per probe, on a lattice of one channel.
template <typename Value, typename Store>
void gatherScalarSums(const Context& context, KernelLattice& lattice, const std::vector<Vec3>& at, Value&& value,
                      Store&& store) {
    lattice.clear();
    for (size_t q = 0; q < at.size(); ++q) {
        const float v = value(q);
        if (v != 0) lattice.splat(at[q], &v);
    }
    lattice.blur(context);
    forEachProbe(context, at.size(), [&](size_t i) {
        float f;
        lattice.gather(at[i], &f);
        store(i, f);
    });
}

// Rounds of the contrast and openness responses' fit, and the over-relaxation of each round's
// update. About half of a factor's update is taken back by the correction in space refitted
// around it, so the plain fit converges slowly: on the plume and the fire, the median of our MS
// over the reference's at alpha 0.01-0.1 went 1.17 / 1.23 (3 rounds, one factor at a time) ->
// 1.10 / 1.13 (10) -> 1.08 / 1.09 (20) -> 1.07 / 1.08 (40). Relaxed by 1.5, 12 rounds give what
// 20 did (2 for 10 rounds as well; 3 diverged); a round costs 8-14 ms on the plume's 32768
// probes (docs/trade.md).
constexpr int kFactorRounds = 12;
constexpr double kFactorRelaxation = 1.5;

// Relative RMS of `residual` over the probes net of their noise variance, against mean `reference`.
double netRelativeRms(double sumSquares, double sumNoise, double sumReference, size_t n) {
    if (n == 0 || !(sumReference > 0)) return 0;
    return std::sqrt(std::max(sumSquares - sumNoise, 0.0) / double(n)) / (sumReference / double(n));
}

// The probes' heavy tails (see smoothHeavyTails): a probe whose fluence exceeds kTailCap times the
// mean of the probes around it keeps kTailCap times that mean, and the rest of its estimate
// is spread over a kernel kTailKernelScale times the correction's radius. Chosen on
// cloud_point_g9 (bench/trade/held_out.py, a point light at g = 0.9), whose MS error over bake
// seeds 4-7 went 0.287 -> 0.248 / 0.217 / 0.198 at caps 50 / 20 / 10 (kernel x3) and 0.237 /
// 0.194 at kernels x2 / x5 (cap 20); every other scene is held out (docs/trade.md).
constexpr double kTailCap = 20;
constexpr double kTailKernelScale = 3;

}  // namespace

// Under a peaked phase a walk meets, by rare turns of its direction towards a light, forward
// scattered light that its next-event estimates weigh by up to 4π p_max: one probe in a hundred
// held 40% of a point-lit cloud's probe fluence at g = 0.9, and each such probe raised the
// correction within its kernel. The probes returned keep, each, at most kTailCap times the mean
// fluence of the probes within the correction's `radius` (leave-one-out), scaling all its
// values (walks, flux, low orders) alike; what is cut is spread back over a kernel
// kTailKernelScale times wider, normalised to the probes there and rescaled so that the sum
// over the probes is kept. That light is a smooth part of the field (it reaches every point the
// light's forward scattered light reaches), so the wider kernel costs little resolution and
// averages many more of its rare estimates. Isotropic walks rarely go past the cap (the study's
// scenes moved by at most 0.001).
ProbeSet smoothHeavyTails(const Context& context, const ProbeSet& in, double radius, const Vec3& lo, const Vec3& hi) {
    const size_t n = in.positions.size();
    ProbeSet out = in;
    std::vector<float> phi(n), keep(n, 1.0f);
    for (size_t p = 0; p < n; ++p) phi[p] = 0.5f * (in.first[p].luminance() + in.second[p].luminance());
    const double twoSigma2 = -radius * radius / std::log(kKernelTailWeight);
    {  // the cap, from the mean fluence of the neighbours
        KernelLattice lattice(lo, hi, radius, twoSigma2, 2, kMaxLatticeNodes);
        for (size_t p = 0; p < n; ++p) {
            const float f[2] = {phi[p], 1.0f};
            lattice.splat(in.positions[p], f);
        }
        lattice.blur(context);
        forEachProbe(context, n, [&](size_t p) {
            float s[2];
            lattice.gather(in.positions[p], s);
            const double self = lattice.selfWeight(in.positions[p]);
            const double neighbours = double(s[1]) - self;
            if (!(neighbours > 1)) return;
            const double cap = kTailCap * (double(s[0]) - self * double(phi[p])) / neighbours;
            if (cap > 0 && double(phi[p]) > cap) keep[p] = float(cap / double(phi[p]));
        });
    }
    double cut = 0;
    for (size_t p = 0; p < n; ++p) cut += double(phi[p]) * double(1 - keep[p]);
    if (!(cut > 0)) return out;

    // What is cut, per channel: a count (the kernel's normalisation), the fluence, and with an
    // anisotropic phase the flux and each light's low orders' fluence and flux.
    const size_t lights = in.lights;
    const bool directional = in.flux.size() == n;
    const size_t channels = 4 + (directional ? 3 + 4 * lights : 0);
    const double wide = radius * kTailKernelScale;
    context.checkMemory(KernelLattice::bytes(lo, hi, wide, int(channels), kMaxLatticeNodes),
                        "the probes' tails' kernel sums");
    KernelLattice lattice(lo, hi, wide, twoSigma2 * kTailKernelScale * kTailKernelScale, int(channels),
                          kMaxLatticeNodes);
    std::vector<float> v(channels);
    for (size_t p = 0; p < n; ++p) {
        const float t = 1 - keep[p];
        const Rgb f = (in.first[p] + in.second[p]) * (0.5f * t);
        v[0] = 1, v[1] = f.r, v[2] = f.g, v[3] = f.b;
        if (directional) {
            const Vec3 g = in.flux[p] * double(t);
            v[4] = float(g.x), v[5] = float(g.y), v[6] = float(g.z);
            for (size_t l = 0; l < lights; ++l) {
                const Vec3 h = in.lowFlux[p * lights + l] * double(t);
                float* c = &v[7 + 4 * l];
                c[0] = in.lowFluence[p * lights + l] * t, c[1] = float(h.x), c[2] = float(h.y), c[3] = float(h.z);
            }
        }
        lattice.splat(in.positions[p], v.data());
    }
    lattice.blur(context);
    std::vector<float> spread(n * channels);  // the kernel's mean of what is cut, at each probe
    forEachProbe(context, n, [&](size_t p) {
        float* s = &spread[p * channels];
        lattice.gather(in.positions[p], s);
        const float norm = s[0] > 0 ? 1.0f / s[0] : 0.0f;
        for (size_t c = 1; c < channels; ++c) s[c] *= norm;
    });
    double given = 0;
    for (size_t p = 0; p < n; ++p) given += Rgb(spread[p * channels + 1], spread[p * channels + 2], spread[p * channels + 3]).luminance();
    const float rescale = given > 0 ? float(cut / given) : 0.0f;
    for (size_t p = 0; p < n; ++p) {
        const float* s = &spread[p * channels];
        const float k = keep[p];
        const Rgb tail = Rgb(s[1], s[2], s[3]) * rescale;
        out.first[p] = in.first[p] * k + tail;
        out.second[p] = in.second[p] * k + tail;
        if (!directional) continue;
        out.flux[p] = in.flux[p] * double(k) + Vec3(s[4], s[5], s[6]) * double(rescale);
        for (size_t l = 0; l < lights; ++l) {
            const float* c = &s[7 + 4 * l];
            out.lowFluence[p * lights + l] = in.lowFluence[p * lights + l] * k + c[0] * rescale;
            out.lowFlux[p * lights + l] = in.lowFlux[p * lights + l] * double(k) + Vec3(c[1], c[2], c[3]) * double(rescale);
        }
    }
    return out;
}

ProbeSet traceProbes(const Context& context, const Scene& lights, const CalibrationSettings& settings) {
    const auto start = std::chrono::steady_clock::now();
    ProbeSet out;
    const auto& density = *lights.volume->grids().density;
    const ActiveRegion region(density);
    const int n = settings.probesFor(lights.shading.phase);
    if (region.empty() || n <= 0 || (lights.lights.empty() && !lights.emits())) return out;
    const float densityMax = maxActiveValue(density);
    const BoundingSphere bounds(density);
    const size_t count = static_cast<size_t>(n);
    const bool directional = !lights.shading.phase.isotropic();
    // The low orders' values per probe: one per light, up to MsgGrid::kMaxLowOrderLights.
    const size_t perLight = directional ? std::min(lights.lights.size(), MsgGrid::kMaxLowOrderLights) : 0;
    context.checkMemory(ProbeSet::bytes(count, perLight) + double(count),  // and a found flag each
                        "the bake's " + std::to_string(n) + " probes");
    std::vector<Vec3> positions(count);
    std::vector<Rgb> first(count), second(count), direct(count);
    std::vector<Vec3> flux(count), lowFlux(count * perLight);
    std::vector<float> lowFluence(count * perLight);
    std::vector<char> found(count, 0);
    Progress progress(context, "calibrate", uint64_t(n));
    context.run([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, n, 8), [&](const tbb::blocked_range<int>& range) {
            ProbeTracer tracer(lights, settings, region, bounds, densityMax);
            for (int p = range.begin(); p != range.end(); ++p) {
                if (!progress.advance(1)) return;
                RandomStream rng(hashKey(settings.seed, kProbeSalt, uint64_t(p)));
                if (!tracer.drawPosition(rng, positions[size_t(p)])) continue;
                found[size_t(p)] = 1;
                RandomStream a = rng.split(1), b = rng.split(2), d = rng.split(3);
                Vec3 fluxA, fluxB;
                float* low = directional ? &lowFluence[size_t(p) * perLight] : nullptr;
                Vec3* lowF = directional ? &lowFlux[size_t(p) * perLight] : nullptr;
                first[size_t(p)] = tracer.walk(positions[size_t(p)], a, fluxA, low, lowF);
                second[size_t(p)] = tracer.walk(positions[size_t(p)], b, fluxB, low, lowF);
                flux[size_t(p)] = (fluxA + fluxB) * 0.5;
                direct[size_t(p)] = tracer.directFluence(positions[size_t(p)], d);
            }
        });
    });
    progress.throwIfCancelled();
    out.lights = perLight;
    for (size_t p = 0; p < count; ++p) {
        if (!found[p]) continue;
        out.positions.push_back(positions[p]);
        out.first.push_back(first[p]);
        out.second.push_back(second[p]);
        out.direct.push_back(direct[p]);
        if (!directional) continue;
        out.flux.push_back(flux[p]);
        out.lowFlux.insert(out.lowFlux.end(), lowFlux.begin() + p * perLight, lowFlux.begin() + (p + 1) * perLight);
        out.lowFluence.insert(out.lowFluence.end(), lowFluence.begin() + p * perLight,
                              lowFluence.begin() + (p + 1) * perLight);
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

double correctionKernelRadius(const Volume& volume, double probes, double kernelProbes) {
    if (!(probes > 0)) return 0;
    const double voxel = volume.voxelSize();
    const double activeVolume = double(volume.activeVoxels()) * voxel * voxel * voxel;
    return std::cbrt(3 * activeVolume * kernelProbes / probes / (4 * kPi));
}

void attachMeanDensity(const Context& context, const Scene& scene, MsgGrid& grid) {
    const double h = grid.grid->voxelSize().x();
    std::vector<openvdb::Coord> voxels;
    for (auto v = grid.grid->cbeginValueOn(); v; ++v)
        if (v.isVoxelValue()) voxels.push_back(v.getCoord());
    std::vector<float> mean(voxels.size());
    const openvdb::FloatGrid& density = *scene.volume->grids().density;
    context.run([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, voxels.size(), 256), [&](const tbb::blocked_range<size_t>& range) {
            const DensitySampler sampler(scene.volume->grids());
            for (size_t i = range.begin(); i != range.end(); ++i) {
                const openvdb::Vec3d centre = openvdb::Vec3d(voxels[i].x(), voxels[i].y(), voxels[i].z()) * h;
                double sum = 0;
                for (int a = -1; a <= 1; ++a)
                    for (int b = -1; b <= 1; ++b)
                        for (int c = -1; c <= 1; ++c) {
                            const openvdb::Vec3d x = centre + openvdb::Vec3d(a, b, c) * (h / 3);
                            sum += scene.shading.primaryDensity(sampler.sample(density.worldToIndex(x)));
                        }
                mean[i] = float(sum / 27);
            }
        });
    });
    auto out = openvdb::FloatGrid::create(0.0f);
    out->setTransform(grid.grid->transform().copy());
    auto accessor = out->getAccessor();
    for (size_t i = 0; i < voxels.size(); ++i) accessor.setValue(voxels[i], mean[i]);
    grid.meanDensity = out;
}

// The nodes the openness of an MSG is computed on at most: beyond, every stride-th voxel.
constexpr double kMaxOpennessNodes = 1 << 20;

// opennessToOutside of grid.meanDensity (attachMeanDensity) on the MSG's index lattice, over its
// active box and a node of empty medium around it, every voxel unless that holds over
// kMaxOpennessNodes (then every stride-th, the mean density trilinear between voxels).
Lattice<float> opennessOfGrid(const Context& context, const Scene& scene, const MsgGrid& grid) {
    const openvdb::CoordBBox box = grid.grid->evalActiveVoxelBoundingBox();
    const openvdb::Coord extent = box.dim();
    const double voxels = double(extent.x() + 2) * double(extent.y() + 2) * double(extent.z() + 2);
    const int stride = std::max(1, int(std::ceil(std::cbrt(voxels / kMaxOpennessNodes))));
    double origin[3];
    int dims[3];
    for (int a = 0; a < 3; ++a) {
        origin[a] = double(box.min()[a] - stride);
        dims[a] = (extent[a] + stride - 1) / stride + 3;
    }
    Lattice<float> mean(origin, double(stride), dims);
    context.run([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, dims[2]), [&](const tbb::blocked_range<int>& range) {
            GridSampler sampler(*grid.meanDensity);
            double x[3];
            for (int k = range.begin(); k != range.end(); ++k)
                for (int j = 0; j < dims[1]; ++j)
                    for (int i = 0; i < dims[0]; ++i) {
                        mean.node(i, j, k, x);
                        mean.at(i, j, k) = sampler.sample(openvdb::Vec3d(x[0], x[1], x[2]));
                    }
        });
    });
    const Rgb& sigma = scene.shading.extinction;
    const double extinction = double(sigma.r + sigma.g + sigma.b) / 3 * stride * grid.grid->voxelSize().x();
    return opennessToOutside(context, mean, extinction);
}

CalibrationReport calibrateMsg(const Context& context, const Scene& lights, const ProbeSet& raw, MsgGrid& grid,
                               const CalibrationSettings& settings) {
    const auto start = std::chrono::steady_clock::now();
    CalibrationReport report;
    const size_t n = raw.positions.size();
    if (n == 0) return report;
    const Shading& shading = lights.shading;

    // Kernel radius: a ball that holds kernelProbes of the probes on average over the active
    // region, and no less than an MSG voxel (a finer correction than the grid can hold is noise)
    // unless that ball would hold over kMaxBallProbes times as many: the sums cost n x (probes in
    // the ball), quadratic in n on a volume a few MSG voxels wide.
    constexpr double kMaxBallProbes = 8;
    const auto ballRadius = [&](double probesInBall) {
        return correctionKernelRadius(*lights.volume, double(n), probesInBall);
    };
    const double kernel = double(settings.kernelProbesFor(shading.phase));
    const double radius = std::max(ballRadius(kernel),
                                   std::min(grid.grid->voxelSize().x(), ballRadius(kMaxBallProbes * kernel)));
    // The voxels the correction is applied at, and a box holding them and the probes.
    std::vector<Vec3> centres;
    const double h = grid.grid->voxelSize().x();
    for (auto v = grid.grid->cbeginValueOn(); v; ++v)
        if (v.isVoxelValue()) centres.push_back(Vec3(v.getCoord().x(), v.getCoord().y(), v.getCoord().z()) * h);
    Vec3 lo = raw.positions[0], hi = lo;
    for (const std::vector<Vec3>* points : {&raw.positions, const_cast<const std::vector<Vec3>*>(&centres)})
        for (const Vec3& x : *points)
            for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);

    // The fit reads the probes with their heavy tails spread (smoothHeavyTails); the bake's
    // self-assessment compares it with the probes as traced, unbiased.
    context.checkMemory(ProbeSet::bytes(n, raw.lights), "a copy of the bake's " + std::to_string(n) + " probes");
    const ProbeSet probes = smoothHeavyTails(context, raw, radius, lo, hi);

    // What the renderer reads at each probe: the raw MSG under the density mask.
    const auto& densityGrid = *lights.volume->grids().density;
    // The noise is the probes' as traced: the correction's noise estimate below does not credit
    // the tails' spreading (an upper bound where the tails are heavy).
    std::vector<Rgb> fluence(n), base(n), graph(n), tracedFluence(n), tracedNoise(n);
    std::vector<float> rho(n);
    DensitySampler density(lights.volume->grids());
    for (size_t p = 0; p < n; ++p) {
        rho[p] = shading.primaryDensity(density.sample(densityGrid.worldToIndex(toVdb(probes.positions[p]))));
        fluence[p] = (probes.first[p] + probes.second[p]) * 0.5f;
        tracedFluence[p] = (raw.first[p] + raw.second[p]) * 0.5f;
        const Rgb d = raw.first[p] - raw.second[p];
        tracedNoise[p] = d * d * 0.25f;  // variance of the mean of the two walks
    }
    // The response's knots come from the probes' densities; the lookup's mask depends on them.
    DensityResponse response = initialResponse(rho, settings.densityKnots);
    {
        const auto accessor = grid.grid->getConstAccessor();
        const double inverseVoxel = 1.0 / grid.grid->voxelSize().x();
        const float floor = maskFloor(response);
        for (size_t p = 0; p < n; ++p) {
            const openvdb::Vec3s m = openvdb::tools::BoxSampler::sample(accessor, toVdb(probes.positions[p]) * inverseVoxel);
            base[p] = Rgb(m.x(), m.y(), m.z()) * densityMask(rho[p], shading.scatterMaskPower, floor, shading.scatterMaskDensity);
        }
    }

    // The field in space and the response in density, fitted in turn: each absorbs what the
    // other leaves of the ratio between the probes and the lookup. The kernel sums at the probes
    // are taken once, split by the response's knots; each round then costs O(probes x knots).
    const KnotWeights hats(response, rho);
    std::vector<float> noiseLuminance(n);
    for (size_t p = 0; p < n; ++p) noiseLuminance[p] = tracedNoise[p].luminance();
    context.checkMemory(double(n) * double(hats.count + 7) * sizeof(Rgb) + double(centres.size()) * sizeof(Vec3) +
                            KernelLattice::bytes(lo, hi, radius, 4, kMaxLatticeNodes),
                        "the calibration's kernel sums at " + std::to_string(n) + " probes");

    // Kernel sums at the probes that the fit's rounds share, so that refitting the density
    // response costs no further pass over the probes: the fluence, the lookup split by knot
    // (what each knot's factor multiplies), and Σ w² × the probes' noise (luminance).
    const double twoSigma2 = -radius * radius / std::log(kKernelTailWeight);
    ProbeSums sums;
    sums.knots = hats.count;
    sums.fluence.resize(n);
    sums.byKnot.resize(n * hats.count);
    sums.noise.resize(n);
    std::vector<double> selfWeight(n);
    {
        KernelLattice lattice(lo, hi, radius, twoSigma2, 3, kMaxLatticeNodes);
        for (size_t p = 0; p < n; ++p) selfWeight[p] = lattice.selfWeight(probes.positions[p]);
        gatherSums(context, lattice, probes.positions, [&](size_t q) { return fluence[q]; },
                   [&](size_t p, const Rgb& sum) { sums.fluence[p] = sum; });
        for (size_t k = 0; k < hats.count; ++k)
            gatherSums(context, lattice, probes.positions,
                       [&](size_t q) {
                           const float t = hats.t[q];
                           return hats.k[q] == k ? base[q] * (1 - t) : hats.k[q] + 1 == k ? base[q] * t : Rgb();
                       },
                       [&](size_t p, const Rgb& sum) { sums.byKnot[p * hats.count + k] = sum; });
    }
    {
        KernelLattice squared(lo, hi, radius, twoSigma2 / 2, 3, kMaxLatticeNodes);  // w²
        gatherSums(context, squared, probes.positions, [&](size_t q) { return Rgb(noiseLuminance[q], 0, 0); },
                   [&](size_t p, const Rgb& sum) { sums.noise[p] = double(sum.r); });
    }
    const int rounds = response.empty() ? 0 : 3;
    std::vector<float> predicted(n);
    for (int round = 0; round < rounds; ++round) {
        for (size_t p = 0; p < n; ++p) graph[p] = base[p] * response(rho[p]);
        const Shrinkage shrink(fluence, graph, settings.priorProbes);
        for (size_t p = 0; p < n; ++p)
            predicted[p] = (shrink(sums.fluence[p], sums.graph(p, response)) * graph[p]).luminance();
        refitResponse(response, hats, fluence, predicted, base, settings.priorProbes);
    }
    for (size_t p = 0; p < n; ++p) graph[p] = base[p] * response(rho[p]);
    report.response = response;

    // The contrast response (CalibrationReport::contrast) and the openness response (baked into
    // the voxels below), fitted after the density response, together, against the correction in
    // space refitted around the lookup of each round: a factor changes what each probe's lookup
    // weighs, so the kernel sums of the lookup at the probes are retaken every round.
    // graphSums: Σ w × the final lookup around each probe.
    std::vector<Rgb> graphSums(n);
    DensityResponse contrast, openness;
    std::vector<float> contrastAt(n), opennessAt(n);
    Lattice<float> openField;  // opennessOfGrid, where the openness response is fitted
    const int opennessKnots = settings.opennessKnotsFor(shading.phase);
    if (settings.contrastKnots >= 2 || opennessKnots >= 2) attachMeanDensity(context, lights, grid);
    if (settings.contrastKnots >= 2) {
        GridSampler mean(*grid.meanDensity);
        for (size_t p = 0; p < n; ++p) {
            const Vec3& x = probes.positions[p];
            contrastAt[p] = rho[p] / std::max(mean.sample(openvdb::Vec3d(x.x, x.y, x.z) / h), 1e-30f);
        }
        contrast = initialResponse(contrastAt, settings.contrastKnots);
    }
    if (opennessKnots >= 2) {
        openField = opennessOfGrid(context, lights, grid);
        for (size_t p = 0; p < n; ++p) {
            const Vec3 x = probes.positions[p] / h;
            opennessAt[p] = openField.sample(x.x, x.y, x.z);
        }
        openness = initialResponse(opennessAt, opennessKnots);
    }
    if (settings.keepProbes) {
        context.checkMemory(ProbeSet::bytes(n, raw.lights), "keeping the bake's " + std::to_string(n) + " probes (keep_probes)");
        auto record = std::make_shared<ProbeRecord>();
        record->probes = raw;
        if (!grid.meanDensity) attachMeanDensity(context, lights, grid);  // dropped below unless contrast needs it
        const Lattice<float> field = openField.size() ? openField : opennessOfGrid(context, lights, grid);
        record->openness.resize(n);
        for (size_t p = 0; p < n; ++p) {
            const Vec3 x = raw.positions[p] / h;
            record->openness[p] = field.sample(x.x, x.y, x.z);
        }
        report.record = std::move(record);
    }
    if (contrast.empty()) grid.meanDensity = nullptr;  // none fitted (off, or the probes saw one contrast)
    {
        struct Factor {
            DensityResponse& response;
            KnotWeights hats;
        };
        std::vector<Factor> factors;
        if (!contrast.empty()) factors.push_back({contrast, KnotWeights(contrast, contrastAt)});
        if (!openness.empty())
            factors.push_back({openness, KnotWeights::interpolated(openness, probes.positions, grid, [&](const openvdb::Coord& c) {
                                   return openField.sample(c.x(), c.y(), c.z());
                               })});
        // Each round: the kernel sums of the lookup (luminance) under the factors of the round
        // before, then every factor refitted against that one prediction.
        KernelLattice scalar(lo, hi, radius, twoSigma2, 1, kMaxLatticeNodes);
        std::vector<float> fluenceSum(n), lookup(n), lookupSum(n);
        double sumPhi = 0;
        for (size_t p = 0; p < n; ++p) {
            fluenceSum[p] = sums.fluence[p].luminance();
            sumPhi += fluence[p].luminance();
        }
        std::vector<Rgb> rest(n);
        std::vector<std::vector<float>> value(factors.size(), std::vector<float>(n));  // each factor at each probe
        const auto evaluate = [&] {
            for (size_t i = 0; i < factors.size(); ++i)
                for (size_t p = 0; p < n; ++p) value[i][p] = factors[i].hats.factor(factors[i].response, p);
        };
        // Probe p's product of the factors but factor `skip` (none: factors.size()).
        const auto valuesBut = [&](size_t skip, size_t p) {
            float f = 1;
            for (size_t i = 0; i < factors.size(); ++i)
                if (i != skip) f *= value[i][p];
            return f;
        };
        for (int round = 0; round < (factors.empty() ? 0 : kFactorRounds); ++round) {
            evaluate();
            double sumLookup = 0;
            for (size_t p = 0; p < n; ++p) sumLookup += lookup[p] = graph[p].luminance() * valuesBut(factors.size(), p);
            const double global = sumLookup > 0 ? sumPhi / sumLookup : 1, prior = settings.priorProbes * sumLookup / double(n);
            gatherScalarSums(context, scalar, probes.positions, [&](size_t q) { return lookup[q]; },
                             [&](size_t p, float sum) { lookupSum[p] = sum; });
            for (size_t p = 0; p < n; ++p)
                predicted[p] = float((fluenceSum[p] + global * prior) / (lookupSum[p] + prior) * lookup[p]);
            for (size_t i = 0; i < factors.size(); ++i) {
                for (size_t p = 0; p < n; ++p) rest[p] = graph[p] * valuesBut(i, p);
                refitResponse(factors[i].response, factors[i].hats, fluence, predicted, rest, settings.priorProbes,
                              kFactorRelaxation);
            }
        }
        if (factors.empty()) {
            for (size_t p = 0; p < n; ++p) graphSums[p] = sums.graph(p, response);
        } else {
            evaluate();
            for (size_t p = 0; p < n; ++p) graph[p] = graph[p] * valuesBut(factors.size(), p);
            KernelLattice lattice(lo, hi, radius, twoSigma2, 3, kMaxLatticeNodes);
            gatherSums(context, lattice, probes.positions, [&](size_t q) { return graph[q]; },
                       [&](size_t p, const Rgb& sum) { graphSums[p] = sum; });
        }
    }
    report.contrast = contrast;
    const Shrinkage shrink(fluence, graph, settings.priorProbes);

    // Self-assessment: leave-one-out residuals at the probes as traced (luminance), net of their
    // own noise.
    double sumFluence = 0, sumNoise = 0, sumGraphSq = 0, sumFittedSq = 0, sumDirect = 0;
    Rgb sumRawFluence, sumBase;  // the uncorrected graph estimate's ratio
    for (size_t p = 0; p < n; ++p) {
        sumRawFluence += tracedFluence[p];
        sumBase += base[p];
    }
    Rgb global(1.0f);
    for (int c = 0; c < 3; ++c)
        if (sumBase[c] > 0) global[c] = sumRawFluence[c] / sumBase[c];
    // Leave-one-out: the probe's own weight (about 1) out of its sums. The correction's noise there:
    // the relative standard error of the sum of fluence under the kernel.
    std::vector<double> fitted(n), correctionNoise(n);
    for (size_t p = 0; p < n; ++p) {
        const float self = float(selfWeight[p]);
        const Rgb own = shrink(sums.fluence[p] - fluence[p] * self, graphSums[p] - graph[p] * self);
        fitted[p] = (own * graph[p]).luminance();
        const double under = sums.fluence[p].luminance();
        correctionNoise[p] = under > 0 ? std::sqrt(sums.noise[p]) / under : 0.0;
    }
    double sumCorrectionNoise = 0;  // Σ φ (relative noise)², for the fluence-weighted mean
    for (size_t p = 0; p < n; ++p) {
        const double phi = tracedFluence[p].luminance(), scaled = (global * base[p]).luminance();
        sumFluence += phi;
        sumNoise += tracedNoise[p].luminance();
        sumGraphSq += (phi - scaled) * (phi - scaled);
        sumFittedSq += (phi - fitted[p]) * (phi - fitted[p]);
        sumCorrectionNoise += phi * correctionNoise[p] * correctionNoise[p];
        sumDirect += probes.direct[p].luminance();
    }
    report.probes = int(n);
    report.graphRatio = global;
    report.graphError = netRelativeRms(sumGraphSq, sumNoise, sumFluence, n);
    // The leave-one-out misfit is what the correction cannot follow below its kernel; the
    // correction's own noise comes on top (independent of it, so in quadrature).
    const double misfit = netRelativeRms(sumFittedSq, sumNoise, sumFluence, n);
    const double correction = sumFluence > 0 ? std::sqrt(sumCorrectionNoise / sumFluence) : 0;
    report.estimatedError = std::sqrt(misfit * misfit + correction * correction);
    report.energyError = sumFluence > 0 ? std::sqrt(sumNoise) / sumFluence : 0;
    report.msToSingle = sumDirect > 0 ? sumFluence / sumDirect : 0;

    // The correction's and the directional term's kernel sums at the voxels' centres.
    const size_t lowLights = probes.lights;
    const bool directional = probes.flux.size() == n && probes.lowFlux.size() == n * lowLights;
    const double priorFluence = settings.priorProbes * sumFluence / double(n);
    // The flux is smoothed over kFluxKernelScale times the correction's radius (its probes' flux
    // estimates are noisier than their fluence), with the prior scaled to the larger kernel.
    const double priorFlux = priorFluence * kFluxKernelScale * kFluxKernelScale * kFluxKernelScale;
    std::vector<Rgb> underFluence(centres.size()), underGraph(centres.size());
    {  // the lattice of the probes' sums again, cleared
        KernelLattice lattice(lo, hi, radius, twoSigma2, 3, kMaxLatticeNodes);
        gatherSums(context, lattice, centres, [&](size_t q) { return fluence[q]; },
                   [&](size_t v, const Rgb& sum) { underFluence[v] = sum; }, &probes.positions);
        gatherSums(context, lattice, centres, [&](size_t q) { return graph[q]; },
                   [&](size_t v, const Rgb& sum) { underGraph[v] = sum; }, &probes.positions);
    }
    // The directional term's sums (luminance) at each voxel, 4 (1 + lowLights) values: the fluence
    // and flux of all the light, then of each light's low orders.
    const size_t channels = 4 * (1 + lowLights);
    std::vector<float> underFlux(directional ? centres.size() * channels : 0);
    if (directional) {
        const double fluxRadius = radius * kFluxKernelScale;
        context.checkMemory(double(underFlux.size()) * sizeof(float) +
                                KernelLattice::bytes(lo, hi, fluxRadius, int(channels), kMaxLatticeNodes),
                            "the directional term's kernel sums for " + std::to_string(lowLights) + " lights");
        KernelLattice lattice(lo, hi, fluxRadius, twoSigma2 * kFluxKernelScale * kFluxKernelScale, int(channels),
                              kMaxLatticeNodes);
        std::vector<float> v(channels);
        for (size_t q = 0; q < n; ++q) {
            const Vec3& f = probes.flux[q];
            v[0] = fluence[q].luminance(), v[1] = float(f.x), v[2] = float(f.y), v[3] = float(f.z);
            for (size_t l = 0; l < lowLights; ++l) {
                const Vec3& g = probes.lowFlux[q * lowLights + l];
                float* c = &v[4 * (1 + l)];
                c[0] = probes.lowFluence[q * lowLights + l], c[1] = float(g.x), c[2] = float(g.y), c[3] = float(g.z);
            }
            lattice.splat(probes.positions[q], v.data());
        }
        lattice.blur(context);
        forEachProbe(context, centres.size(), [&](size_t i) { lattice.gather(centres[i], &underFlux[i * channels]); });
    }
    // Each light's low orders' share of the fluence over all probes, which the local shares shrink to.
    std::vector<double> globalLowShare(directional ? lowLights : 0, 0.0);
    for (size_t l = 0; l < globalLowShare.size(); ++l) {
        double sumLow = 0;
        for (size_t q = 0; q < n; ++q) sumLow += probes.lowFluence[q * lowLights + l];
        globalLowShare[l] = sumFluence > 0 ? std::clamp(sumLow / sumFluence, 0.0, 1.0) : 0;
    }
    double globalHighShare = 1;
    for (double share : globalLowShare) globalHighShare -= share;
    globalHighShare = std::max(globalHighShare, 0.0);

    // Apply: every active MSG voxel times the correction at its centre. With the probes' flux,
    // the directional term's grids on the same voxels (MsgGrid::flux, low): each light's low
    // orders' share of the fluence and their net flux over their fluence, and the same ratio of
    // the rest (the higher orders and emission), each shrunk (the shares to the global shares,
    // the fluxes to no direction) by priorProbes probes' worth of the mean fluence where few
    // probes are near.
    const auto onVoxels = [&](auto g) {
        g->setTransform(grid.grid->transform().copy());
        g->tree().topologyUnion(grid.grid->tree());
        return g;
    };
    if (directional) {
        grid.flux = onVoxels(openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f)));
        grid.low.resize(lowLights);
        for (MsgGrid::LowOrders& low : grid.low)
            low = {onVoxels(openvdb::FloatGrid::create(0.0f)), onVoxels(openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f)))};
    }
    // F / φ with |F| <= φ.
    const auto ratio = [](const Vec3& flux, double fluence) {
        Vec3 r = fluence > 0 ? flux / fluence : Vec3();
        const double magnitude = length(r);
        if (magnitude > 1) r = r / magnitude;
        return openvdb::Vec3s(float(r.x), float(r.y), float(r.z));
    };
    {
        std::unique_ptr<openvdb::Vec3SGrid::Accessor> fluxValues;
        std::vector<openvdb::Vec3SGrid::Accessor> lowFluxValues;
        std::vector<openvdb::FloatGrid::Accessor> shareValues;
        if (directional) {
            fluxValues = std::make_unique<openvdb::Vec3SGrid::Accessor>(grid.flux->getAccessor());
            for (const MsgGrid::LowOrders& low : grid.low) {
                lowFluxValues.push_back(low.flux->getAccessor());
                shareValues.push_back(low.share->getAccessor());
            }
        }
        size_t index = 0;  // the voxels in the order `centres` holds them
        for (auto v = grid.grid->beginValueOn(); v; ++v) {
            if (!v.isVoxelValue()) continue;
            const size_t i = index++;
            const openvdb::Coord c = v.getCoord();
            const Rgb k = shrink(underFluence[i], underGraph[i]) *
                          (openness.empty() ? 1.0f : openness(openField.sample(c.x(), c.y(), c.z())));
            const openvdb::Vec3s m = *v;
            v.setValue(openvdb::Vec3s(m.x() * k.r, m.y() * k.g, m.z() * k.b));
            if (!directional) continue;
            const float* u = &underFlux[i * channels];
            const double total = priorFlux + double(u[0]);
            Vec3 highFlux(u[1], u[2], u[3]);
            double highFluence = priorFlux * globalHighShare + double(u[0]);
            for (size_t l = 0; l < lowLights; ++l) {
                const float* c = &u[4 * (1 + l)];
                const double lowFluence = priorFlux * globalLowShare[l] + double(c[0]);
                const Vec3 lowFlux(c[1], c[2], c[3]);
                shareValues[l].setValueOnly(v.getCoord(), float(std::clamp(total > 0 ? lowFluence / total : 0.0, 0.0, 1.0)));
                lowFluxValues[l].setValueOnly(v.getCoord(), ratio(lowFlux, lowFluence));
                highFlux = highFlux - lowFlux;
                highFluence -= double(c[0]);
            }
            fluxValues->setValueOnly(v.getCoord(), ratio(highFlux, highFluence));
        }
    }
    report.seconds = probes.seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
}

}  // namespace lg
