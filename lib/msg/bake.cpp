// bake-MSG: vertex lighting (SPEC §3.7), diffusion with exact energy normalisation (§3.8),
// aggregation and the point-grid voxel size (§3.9), MSG topology (§3.10) and the Gaussian
// kernel estimate at every active MSG voxel (§3.11).
#include <chrono>
#include <cmath>
#include <sstream>

#include <openvdb/points/PointConversion.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/params.h"
#include "core/rng.h"
#include "graph/point_grid.h"
#include "msg/msg_grid.h"
#include "scene/medium_walk.h"
#include "volume/march.h"

namespace lg {

BakeSettings BakeSettings::fromParams(const ParamReader& p) {
    BakeSettings s;
    s.gridFactor = int(p.getInt("grid_factor"));
    s.pointsPerKernel = int(p.getInt("points_per_kernel"));
    s.kernelTailWeight = p.getFloat("kernel_tail_weight");
    s.pointsPerCell = int(p.getInt("points_per_cell"));
    s.lightSampleScale = int(p.getInt("light_sample_scale"));
    s.cutoff = float(p.getFloat("cutoff"));
    s.seed = uint32_t(p.getInt("seed"));
    const std::string model = p.getString("energy_model");
    if (model != "escape" && model != "conserve")
        fail(Status::InvalidArgument, "parameter 'energy_model' is '" + model + "': use 'escape' or 'conserve'");
    s.escapeEnergy = model == "escape";
    s.escapeDirections = int(p.getInt("escape_directions"));
    s.calibration = CalibrationSettings::fromParams(p, s.escapeEnergy);
    s.skipBelow = p.getFloat("skip_below");
    const std::string similarity = p.getString("phase_similarity");
    if (similarity != "on" && similarity != "off")
        fail(Status::InvalidArgument, "parameter 'phase_similarity' is '" + similarity + "'; expected on or off");
    s.phaseSimilarity = similarity == "on";
    const std::string cache = p.getString("shadow_cache");
    if (cache != "on" && cache != "off")
        fail(Status::InvalidArgument, "parameter 'shadow_cache' is '" + cache + "'; expected on or off");
    s.lightCache.enabled = cache == "on";
    s.legacyQuadrature = p.getChoice("quadrature", {"unbiased", "legacy"}) == "legacy";
    if (s.legacyQuadrature) s.lightCache.enabled = false;
    return s;
}

Msg::Msg(std::shared_ptr<const Scene> scene, std::unique_ptr<MsgGrid> grid)
    : scene_(std::move(scene)), grid_(std::move(grid)) {}
Msg::~Msg() = default;
double Msg::voxelSize() const { return grid_->grid->voxelSize().x(); }
uint64_t Msg::activeVoxels() const { return grid_->grid->activeVoxelCount(); }

// Grid spacings per radius of the probes' correction kernel (msg.h). Measured 2026-12-24
// (docs/trade.md): the 64^3 volumes at 1.2-1.6 spacings per radius lost 3-27% of their in-volume
// MS error when the grid was halved (cloud_dark 6% more from 2.3 to 4.7); the 128^3 clouds, at
// 2.3, moved within the seeds' noise, and again from 4.6 to 9.
constexpr double kGridSpacingsPerCorrectionRadius = 3;
constexpr int kUncalibratedGridFactor = 4;  // SPEC-lightgraph.md §3.10, the original's

int msgGridFactor(const Scene& scene, const BakeSettings& settings) {
    if (settings.gridFactor > 0) return settings.gridFactor;
    if (!settings.calibration.enabled) return kUncalibratedGridFactor;
    const Phase& phase = scene.shading.phase;
    const double radius = correctionKernelRadius(*scene.volume, settings.calibration.probesFor(phase),
                                                 settings.calibration.kernelProbesFor(phase));
    const double spacing = radius / kGridSpacingsPerCorrectionRadius / scene.volume->voxelSize();
    return int(std::clamp(std::floor(spacing), 1.0, 64.0));
}

namespace {

// Light arriving at graph vertices. One instance per thread.
class VertexLighter {
public:
    // `caches` (may be null) serve the lights when the vertices' shadow medium is the render's
    // (scatter_density_scale 1); otherwise shadow rays are marched.
    // `transport`: the medium light diffuses through after its first scattering (the shading, or
    // its similarity-reduced form), which the later orders' escape chance and albedo use.
    VertexLighter(const Scene& lights, const Shading& transport, const GraphSettings& graph, const BakeSettings& bake,
                  const LightCaches* caches)
        : scene_(lights), shading_(lights.shading), transport_(transport), graph_(graph), bake_(bake),
          caches_(graph.scatterDensityScale == 1 && !bake.legacyQuadrature ? caches : nullptr),
          map_(*lights.volume->grids().density),
          shadows_(*lights.volume, shadowMedium(), graph.step * lights.volume->voxelSize(),
                   minPositiveComponent(shading_.extinction), bake.cutoff),
          density_(lights.volume->grids()) {
        if (lights.emits()) emission_ = std::make_unique<GridSampler>(*lights.volume->grids().emission);
        if (bake.legacyQuadrature)
            legacyShadows_ = std::make_unique<LegacyShadowMarcher>(*lights.volume, shadowMedium(),
                                                                    graph.step * lights.volume->voxelSize(),
                                                                    shading_.extinction, bake.cutoff, /*jitter=*/false);
    }

    // L_v = albedo · Σ_lights mean(value · T) + emission, T through the scatter density.
    Rgb light(const Vec3& p, RandomStream& rng) {
        const openvdb::Vec3d index = map_.position(p);
        const double at[3] = {index.x(), index.y(), index.z()};
        Rgb sum;
        for (size_t l = 0; l < scene_.lights.size(); ++l) {
            const auto& light = scene_.lights[l];
            if (const LightCache* cache = caches_ ? caches_->of(l) : nullptr) {
                sum += cache->incidentAt(*light, p, at, shading_.extinction);
                continue;
            }
            const int samples = light->samples() > 1 ? light->samples() * bake_.lightSampleScale : light->samples();
            Rgb lightSum;
            for (int s = 0; s < samples; ++s) {
                const float u1 = rng.uniform(), u2 = rng.uniform();
                const LightSample ls = light->sample(p, u1, u2);
                if (ls.value.isBlack()) continue;
                if (legacyShadows_) {
                    lightSum += ls.value * legacyShadows_->transmittance(index, map_.direction(ls.toLight), ls.distance, rng);
                    continue;
                }
                const auto r = shadows_.march(index, map_.direction(ls.toLight), ls.distance, rng);
                lightSum += ls.value * ShadowMarcher::transmittance(r, shading_.extinction);
            }
            sum += lightSum * (1.0f / float(samples));
        }
        Rgb result = sum * shading_.albedo;
        if (emission_) result += emitted(p, index);
        return result;
    }

    // The factor P/(1 − αP) per channel of the light that light scattered at p feeds in all later
    // orders, P = 1 − mean transmittance to outside over stratified uniform directions.
    Rgb laterOrders(const Vec3& p, RandomStream& rng) {
        const openvdb::Vec3d index = map_.position(p);
        const int n = bake_.escapeDirections;
        Rgb escaped;
        for (int d = 0; d < n; ++d) {
            const double z = 1 - 2 * (d + double(rng.uniform())) / n;  // stratified in cos θ
            const double phi = 2 * kPi * double(rng.uniform()), s = std::sqrt(std::max(0.0, 1 - z * z));
            const Vec3 direction(s * std::cos(phi), s * std::sin(phi), z);
            const auto r = shadows_.march(index, map_.direction(direction), kFarDistance, rng);
            escaped += ShadowMarcher::transmittance(r, transport_.extinction);
        }
        Rgb factor;
        for (int c = 0; c < 3; ++c) {
            const float meets = std::clamp(1.0f - escaped[c] / float(n), 0.0f, 1.0f);
            factor[c] = meets / std::max(1.0f - transport_.albedo[c] * meets, 1e-3f);
        }
        return factor;
    }

private:
    // The medium of the vertices' shadow rays: the shadow density, times scatter_density_scale.
    DensityMapping shadowMedium() const {
        return {shading_.densityScale * shading_.shadowDensityScale * graph_.scatterDensityScale, shading_.densityMax};
    }

    // An emitter of j per length in a medium of extinction σ glows with radiance j/σ; as light
    // arriving from every direction that is 4π j/σ (σ floored by the scatter-density minimum).
    // With emission_model "opacity" the ramp gives that radiance directly.
    Rgb emitted(const Vec3& p, const openvdb::Vec3d& index) {
        const openvdb::Vec3d e = scene_.volume->grids().emissionSharesIndexSpace
                                     ? index
                                     : scene_.volume->grids().emission->transform().worldToIndex(toVdb(p));
        const Rgb j = shading_.emission(emission_->sample(e));
        if (shading_.emissionIsRadiance) return emittedFluence(shading_, j, 0);  // already a radiance
        const float rho = std::max(graph_.scatterDensity(shading_, density_.sample(index)), graph_.scatterDensityMin);
        return emittedFluence(shading_, j, rho);
    }

    const Scene& scene_;
    const Shading& shading_;
    const Shading& transport_;
    const GraphSettings& graph_;
    const BakeSettings& bake_;
    const LightCaches* caches_;
    IndexMap map_;
    ShadowMarcher shadows_;
    std::unique_ptr<LegacyShadowMarcher> legacyShadows_;  // null: unbiased marching
    DensitySampler density_;
    std::unique_ptr<GridSampler> emission_;
};

// D_i = Σ_j T_ij / S_j · L_j with T_ij = exp(-σ_t · depth_ij) and S_j = Σ_i T_ij, per channel:
// every column sums to one, so diffusion moves light and never creates or loses any.
// Returns false (diffusion incomplete) once the progress callback cancels.
bool diffuse(const GraphIteration& it, const Rgb& extinction, const std::vector<Rgb>& received,
             std::vector<Rgb>& diffused, DijkstraScratch& scratch, Progress& progress) {
    const size_t n = it.points.size();
    diffused.assign(n, Rgb());
    std::vector<float> depth;
    std::vector<Rgb> t(n);
    const bool grey = extinction.r == extinction.g && extinction.g == extinction.b;  // one exp per pair
    for (size_t j = 0; j < n; ++j) {
        if (j % 16 == 15 && !progress.advance(16)) return false;
        if (received[j].isBlack()) continue;
        it.depthsFrom(int(j), depth, scratch);
        Rgb sum;
        for (size_t i = 0; i < n; ++i) {
            if (depth[i] == kUnreachable) {
                t[i] = Rgb();
                continue;
            }
            t[i] = grey ? Rgb(std::exp(-extinction.r * depth[i]))
                        : Rgb(std::exp(-extinction.r * depth[i]), std::exp(-extinction.g * depth[i]),
                              std::exp(-extinction.b * depth[i]));
            sum += t[i];
        }
        // sum >= 1 per channel: T_jj = 1.
        const Rgb share(received[j].r / sum.r, received[j].g / sum.g, received[j].b / sum.b);
        for (size_t i = 0; i < n; ++i) diffused[i] += t[i] * share;
    }
    progress.advance(n % 16);
    return true;
}

// Adapts the aggregated points to OpenVDB's PositionWrapper concept.
struct PointPositions {
    const std::vector<Vec3>& points;
    size_t size() const { return points.size(); }
    void getPos(size_t n, openvdb::Vec3d& xyz) const { xyz = {points[n].x, points[n].y, points[n].z}; }
};

// Active MSG voxels: every MSG voxel holding an active density voxel centre, dilated once in
// all 26 directions (SPEC §3.10).
openvdb::Vec3SGrid::Ptr msgTopology(const openvdb::FloatGrid& density, double voxelSize) {
    auto mask = openvdb::BoolGrid::create(false);
    const double inverse = 1.0 / voxelSize;
    const auto toMsg = [&](const openvdb::Coord& c) {
        return openvdb::Coord::floor(density.indexToWorld(c) * inverse + openvdb::Vec3d(1e-9));
    };
    for (auto it = density.cbeginValueOn(); it; ++it) {
        if (it.isVoxelValue()) {
            mask->tree().setValueOn(toMsg(it.getCoord()), true);
        } else {  // active tile: its box in MSG index space
            openvdb::CoordBBox box;
            it.getBoundingBox(box);
            openvdb::Coord lo = toMsg(box.min()), hi = toMsg(box.max());
            mask->tree().fill(openvdb::CoordBBox(openvdb::Coord::minComponent(lo, hi), openvdb::Coord::maxComponent(lo, hi)),
                              true, true);
        }
    }
    openvdb::tools::dilateActiveValues(mask->tree(), 1, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                       openvdb::tools::PRESERVE_TILES);
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setName("ms");
    grid->setTransform(openvdb::math::Transform::createLinearTransform(voxelSize));
    grid->tree().topologyUnion(mask->tree());
    grid->tree().voxelizeActiveTiles();
    return grid;
}

// "grid_factor=F", marked when msgGridFactor chose F.
std::string describeGridFactor(const Scene& scene, const BakeSettings& b) {
    return "grid_factor=" + std::to_string(msgGridFactor(scene, b)) + (b.gridFactor == 0 ? " (auto)" : "");
}

std::string describeSettings(const GraphSettings& g, const BakeSettings& b, const Scene& scene) {
    std::ostringstream out;
    out << "iterations=" << g.iterations << " graph_seed=" << g.seed << " points=" << g.points
        << " max_edges=" << g.maxEdges << " connection_radius=" << g.connectionRadius
        << " initial_spacing=" << g.initialSpacing << " dart_density=" << g.dartDensity << " darts_per_point=" << g.dartsPerPoint
        << " step=" << g.step << " scatter_density_scale=" << g.scatterDensityScale
        << " scatter_density_min=" << g.scatterDensityMin << " " << describeGridFactor(scene, b)
        << " points_per_kernel=" << b.pointsPerKernel << " kernel_tail_weight=" << b.kernelTailWeight
        << " points_per_cell=" << b.pointsPerCell << " light_sample_scale=" << b.lightSampleScale
        << " cutoff=" << b.cutoff << " msg_seed=" << b.seed
        << " energy_model=" << (b.escapeEnergy ? "escape" : "conserve") << " escape_directions=" << b.escapeDirections
        << " calibration=" << (b.calibration.enabled ? "probes" : "off") << " probes=" << b.calibration.probes
        << " probe_kernel=" << b.calibration.kernelProbes << " probe_step=" << b.calibration.step
        << " skip_below=" << b.skipBelow << " phase_similarity=" << (b.phaseSimilarity ? "on" : "off");
    return out.str();
}

void checkCompatible(const Scene& graphScene, const Scene& lights) {
    if (lights.volume != graphScene.volume)
        fail(Status::InvalidArgument, "the scene to bake with has another volume than the graph's");
    const Shading &a = graphScene.shading, &b = lights.shading;
    const auto same = [](Rgb x, Rgb y) { return x.r == y.r && x.g == y.g && x.b == y.b; };
    if (a.densityScale != b.densityScale || a.densityMax != b.densityMax ||
        a.shadowDensityScale != b.shadowDensityScale || !same(a.absorption, b.absorption) ||
        !same(a.scattering, b.scattering))
        fail(Status::InvalidArgument,
             "the scene to bake with differs from the graph's in density_scale, density_max, shadow_density_scale, "
             "absorption or scattering; build a new graph for it");
}

// Bytes of the MSG grid: active density voxels over F^3, dilated (about x8), plus a leaf; four
// such grids with an anisotropic phase and probes (MsgGrid's angular moments).
double msgGridBytes(const Scene& scene, const BakeSettings& settings) {
    const double factor = msgGridFactor(scene, settings);
    const double voxels = double(scene.volume->activeVoxels()) / (factor * factor * factor) * 8 + 512;
    const bool moments = settings.calibration.enabled && !scene.shading.phase.isotropic();
    return voxels * sizeof(Rgb) * (moments ? 4 : 1);
}

// Aggregation in iteration order, then the kernel estimate at every active MSG voxel (§3.9–3.11).
std::unique_ptr<MsgGrid> rasterize(const Context& context, const Scene& scene, const std::vector<VertexLight>& vertices,
                                   const BakeSettings& settings, double& radius) {
    const Volume& volume = *scene.volume;
    const int iterations = int(vertices.size());
    std::vector<Vec3> points;
    std::vector<Rgb> values;
    for (const VertexLight& v : vertices) {
        points.insert(points.end(), v.positions.begin(), v.positions.end());
        values.insert(values.end(), v.diffused.begin(), v.diffused.end());
    }
    auto grid = std::make_unique<MsgGrid>();
    grid->grid = msgTopology(*volume.grids().density, msgGridFactor(scene, settings) * volume.voxelSize());
    radius = 0;
    if (!points.empty()) {
        const double cell = openvdb::points::computeVoxelSize(PointPositions{points}, uint32_t(settings.pointsPerCell));
        const double k = double(settings.pointsPerKernel) * iterations;
        radius = std::cbrt(3 * k * cell * cell * cell / (32 * kPi));
        const double twoSigma2 = -radius * radius / std::log(settings.kernelTailWeight);  // 2σ², weight(r) = tail
        Vec3 lo = points[0], hi = points[0];
        for (const Vec3& p : points)
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], p[a]);
                hi[a] = std::max(hi[a], p[a]);
            }
        PointGrid near(lo, hi, radius);
        for (size_t p = 0; p < points.size(); ++p) near.insert(points[p], int32_t(p));
        const double r2 = radius * radius, h = grid->grid->voxelSize().x();
        openvdb::tree::LeafManager<openvdb::Vec3STree> leaves(grid->grid->tree());
        context.run([&] {
            leaves.foreach([&](openvdb::Vec3STree::LeafNodeType& leaf, size_t) {
                for (auto v = leaf.beginValueOn(); v; ++v) {
                    const openvdb::Coord c = v.getCoord();
                    const Vec3 x(c.x() * h, c.y() * h, c.z() * h);
                    double weights = 0, sr = 0, sg = 0, sb = 0;
                    near.near(x, radius, [&](int32_t p) {
                        const Vec3 d = points[p] - x;
                        const double d2 = dot(d, d);
                        if (!(d2 < r2)) return;
                        const double w = std::exp(-d2 / twoSigma2);
                        weights += w;
                        sr += w * values[p].r;
                        sg += w * values[p].g;
                        sb += w * values[p].b;
                    });
                    if (weights > 0) v.setValue(openvdb::Vec3s(float(sr / weights), float(sg / weights), float(sb / weights)));
                }
            });
        });
    }
    return grid;
}

// The probes of a bake that calibrates (none otherwise), and whether they show multiple
// scattering too weak to be worth a bake.
struct BakeProbes {
    ProbeSet probes;
    bool skip = false;
};

// The scene's light caches for this bake (shared with renders of the same cache settings), or
// null when the bake marches its shadow rays.
std::shared_ptr<const LightCaches> bakeCaches(const Context& context, const Scene& scene, const BakeSettings& settings) {
    if (!settings.lightCache.enabled || !scene.lightCaches || scene.lights.empty()) return nullptr;
    return scene.lightCaches->get(context, scene, settings.lightCache);
}

// The probes march their shadow rays even when the vertices read the light caches: they are the
// bake's measure of the truth. With cached next-event estimation their multiple scattering came
// out 4-5% brighter on the thick clouds over four seeds (the coarse sky lattice smooths the
// steep fall of sky light below a thick medium's surface), against 1-2% from marched rays.
BakeProbes probeBake(const Context& context, const Scene& lights, const BakeSettings& settings) {
    BakeProbes out;
    if (!settings.calibration.enabled) return out;
    out.probes = traceProbes(context, lights, settings.calibration);
    const double ratio = out.probes.msToSingle();
    out.skip = !out.probes.positions.empty() && ratio < settings.skipBelow;
    if (out.skip) {
        std::ostringstream line;
        line << "bake: multiple scattering is " << 100 * ratio << "% of single scattering at the probes (skip_below "
             << 100 * settings.skipBelow << "%): no light diffused, the MSG is zero";
        context.log(LogLevel::Info, line.str());
    }
    return out;
}

// Corrects a rasterised grid with the bake's probes and records what they measured.
void applyProbes(const Context& context, const Scene& lights, const BakeProbes& probed, const BakeSettings& settings,
                 MsgGrid& grid, Msg& msg) {
    msg.skipped = probed.skip;
    if (probed.skip) {  // what the probes found is all there is to report
        msg.calibration.probes = int(probed.probes.positions.size());
        msg.calibration.msToSingle = probed.probes.msToSingle();
        msg.calibration.seconds = probed.probes.seconds;
        return;
    }
    if (probed.probes.positions.empty()) return;
    msg.calibration = calibrateMsg(context, lights, probed.probes, grid, settings.calibration);
    const CalibrationReport& r = msg.calibration;
    std::ostringstream line;
    line << "bake: " << r.probes << " probes in " << r.seconds << " s (walks " << probed.probes.seconds << " s); graph estimate x" << r.graphRatio.luminance()
         << " of the probes' multiple scattering (relative error " << r.graphError << "), corrected: relative error "
         << r.estimatedError << ", energy +/-" << r.energyError << "; multiple/single scattering " << r.msToSingle;
    context.log(LogLevel::Info, line.str());
}

}  // namespace

std::shared_ptr<const Msg> bakeMsg(const Context& context, const Graph& graph, std::shared_ptr<const Scene> lights,
                                   const BakeSettings& settings) {
    using clock = std::chrono::steady_clock;
    checkCompatible(*graph.scene, *lights);
    const auto caches = bakeCaches(context, *lights, settings);
    const Shading transport = settings.phaseSimilarity ? lights->shading.reduced() : lights->shading;
    const BakeProbes probed = probeBake(context, *lights, settings);
    const int iterations = int(graph.iterations.size());
    std::vector<VertexLight> vertices(static_cast<size_t>(iterations));
    std::vector<double> seconds(size_t(iterations) * 2, 0.0);
    size_t totalPoints = 0;
    for (const GraphIteration& it : graph.iterations) totalPoints += it.points.size();
    context.checkMemory(double(totalPoints) * (3 * sizeof(Rgb) + sizeof(Vec3)) + msgGridBytes(*lights, settings),
                        "baking " + std::to_string(totalPoints) + " graph vertices");
    // Units: one per vertex lit, one per vertex diffused, and the rasterisation as one pass.
    Progress progress(context, "bake", 2 * uint64_t(totalPoints) + 1);

    // Lighting and diffusion, per iteration in parallel; each keyed by (seed, global iteration, vertex).
    context.run([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, iterations), [&](const tbb::blocked_range<int>& range) {
            VertexLighter lighter(*lights, transport, graph.settings, settings, caches.get());
            DijkstraScratch scratch;
            for (int i = range.begin(); i != range.end(); ++i) {
                if (progress.cancelled()) return;
                const GraphIteration& it = graph.iterations[size_t(i)];
                VertexLight& v = vertices[size_t(i)];
                const auto t0 = clock::now();
                if (probed.skip) {
                    v.received.assign(it.points.size(), Rgb());
                    v.diffused.assign(it.points.size(), Rgb());
                    progress.advance(2 * it.points.size());
                    continue;
                }
                v.received.resize(it.points.size());
                for (size_t p = 0; p < it.points.size(); ++p) {
                    if (p % 64 == 63 && !progress.advance(64)) return;
                    RandomStream rng(hashKey(settings.seed, uint64_t(graph.settings.firstIteration + i), uint64_t(p)));
                    v.received[p] = lighter.light(it.points[p], rng);
                    if (settings.escapeEnergy && !v.received[p].isBlack())
                        v.received[p] = v.received[p] * lighter.laterOrders(it.points[p], rng);
                }
                progress.advance(it.points.size() % 64);
                const auto t1 = clock::now();
                if (!diffuse(it, transport.extinction, v.received, v.diffused, scratch, progress)) return;
                seconds[size_t(i) * 2] = std::chrono::duration<double>(t1 - t0).count();
                seconds[size_t(i) * 2 + 1] = std::chrono::duration<double>(clock::now() - t1).count();
            }
        });
    });
    progress.throwIfCancelled();

    for (int i = 0; i < iterations; ++i) vertices[size_t(i)].positions = graph.iterations[size_t(i)].points;
    const auto t2 = clock::now();
    double radius = 0;
    auto grid = rasterize(context, *lights, vertices, settings, radius);
    MsgGrid& raw = *grid;
    auto msg = std::make_shared<Msg>(lights, std::move(grid));
    applyProbes(context, *lights, probed, settings, raw, *msg);
    msg->vertices = std::move(vertices);
    msg->kernelRadius = radius;
    msg->parameters = describeSettings(graph.settings, settings, *lights);
    for (int i = 0; i < iterations; ++i) {
        msg->secondsLighting += seconds[size_t(i) * 2];
        msg->secondsDiffusion += seconds[size_t(i) * 2 + 1];
    }
    msg->secondsRasterization = std::chrono::duration<double>(clock::now() - t2).count();
    progress.advance(1);
    return msg;
}

std::shared_ptr<const Msg> msgFromVertices(const Context& context, std::shared_ptr<const Scene> scene,
                                           std::vector<VertexLight> vertices, const BakeSettings& settings) {
    using clock = std::chrono::steady_clock;
    if (vertices.empty()) fail(Status::InvalidArgument, "no iterations to rasterise");
    size_t totalPoints = 0;
    for (size_t i = 0; i < vertices.size(); ++i) {
        const VertexLight& v = vertices[i];
        if (v.positions.size() != v.diffused.size())
            fail(Status::InvalidArgument, "iteration " + std::to_string(i) + " has " + std::to_string(v.positions.size()) +
                                              " positions but " + std::to_string(v.diffused.size()) + " values");
        for (size_t p = 0; p < v.positions.size(); ++p) {
            const Vec3& x = v.positions[p];
            const Rgb& d = v.diffused[p];
            if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z) || !std::isfinite(d.r) ||
                !std::isfinite(d.g) || !std::isfinite(d.b) || d.r < 0 || d.g < 0 || d.b < 0)
                fail(Status::InvalidArgument, "vertex " + std::to_string(p) + " of iteration " + std::to_string(i) +
                                                  " has a non-finite position or a negative or non-finite value");
        }
        totalPoints += v.positions.size();
    }
    context.checkMemory(double(totalPoints) * (2 * sizeof(Rgb) + 2 * sizeof(Vec3)) + msgGridBytes(*scene, settings),
                        "rasterising " + std::to_string(totalPoints) + " graph vertices");
    Progress progress(context, "rasterize", 1);
    const auto t0 = clock::now();
    // The probes first: when they skip the bake, the whole bake's vertices carry no light, so
    // neither do these (pieces baked without probes, as a farm's are, merge into the same MSG).
    const BakeProbes probed = probeBake(context, *scene, settings);
    if (probed.skip)
        for (VertexLight& v : vertices) std::fill(v.diffused.begin(), v.diffused.end(), Rgb());
    double radius = 0;
    auto grid = rasterize(context, *scene, vertices, settings, radius);
    MsgGrid& raw = *grid;
    auto msg = std::make_shared<Msg>(scene, std::move(grid));
    applyProbes(context, *scene, probed, settings, raw, *msg);
    msg->kernelRadius = radius;
    std::ostringstream parameters;
    parameters << "iterations=" << vertices.size() << " (merged) " << describeGridFactor(*scene, settings)
               << " points_per_kernel=" << settings.pointsPerKernel << " kernel_tail_weight=" << settings.kernelTailWeight
               << " points_per_cell=" << settings.pointsPerCell;
    msg->parameters = parameters.str();
    msg->vertices = std::move(vertices);
    msg->secondsRasterization = std::chrono::duration<double>(clock::now() - t0).count();
    progress.advance(1);
    return msg;
}

}  // namespace lg
