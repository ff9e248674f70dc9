// create-graph, per iteration: adaptive dart throwing inside active voxels with a hash grid for
// collisions, nearest-first edges, edge optical depth by ray marching, all-pairs Dijkstra.
#include <algorithm>
#include <chrono>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/params.h"
#include "core/rng.h"
#include "graph/graph.h"
#include "graph/point_grid.h"
#include "volume/active_region.h"
#include "volume/march.h"

namespace lg {

GraphSettings GraphSettings::fromParams(const ParamReader& p) {
    GraphSettings s;
    s.iterations = int(p.getInt("iterations"));
    s.firstIteration = p.getInt("first_iteration");
    s.seed = uint32_t(p.getInt("seed"));
    s.points = int(p.getInt("points"));
    s.maxEdges = int(p.getInt("max_edges"));
    s.connectionRadius = p.getFloat("connection_radius");
    s.initialSpacing = p.getFloat("initial_spacing");
    s.dartDensity = float(p.getFloat("dart_density"));
    s.dartsPerPoint = int(p.getInt("darts_per_point"));
    s.growthPower = p.getFloat("growth_power");
    s.growthChecks = int(p.getInt("growth_checks"));
    s.step = p.getFloat("step");
    s.scatterDensityScale = float(p.getFloat("scatter_density_scale"));
    s.scatterDensityMin = float(p.getFloat("scatter_density_min"));
    s.pathCacheMegabytes = p.getInt("path_cache_mb");
    s.pathCutoff = p.getFloat("path_cutoff");
    s.legacyQuadrature = p.getChoice("quadrature", {"unbiased", "legacy"}) == "legacy";
    s.indexOrderEdges = p.getChoice("edge_order", {"nearest", "index"}) == "index";
    s.ratioSpacingUpdate = p.getChoice("spacing_update", {"tempered", "ratio"}) == "ratio";
    s.boxDarts = p.getChoice("dart_region", {"active", "box"}) == "box";
    if (int64_t(s.growthChecks) > int64_t(s.dartsPerPoint) * s.points)
        fail(Status::InvalidArgument, "parameter 'growth_checks' (" + std::to_string(s.growthChecks) +
                                          ") exceeds the darts thrown (darts_per_point x points = " +
                                          std::to_string(int64_t(s.dartsPerPoint) * s.points) + ")");
    return s;
}

void GraphIteration::depthsFrom(int source, std::vector<float>& out, DijkstraScratch& scratch) const {
    if (paths.empty()) {
        shortestDepths(adjacency, source, out, scratch, maxDepth);
        return;
    }
    const size_t n = points.size(), s = size_t(source);
    out.resize(n);
    for (size_t i = 0; i < n; ++i) out[i] = i == s ? 0.0f : paths[i < s ? pairIndex(i, s) : pairIndex(s, i)];
}

size_t GraphIteration::retainedBytes() const {
    return points.size() * sizeof(Vec3) + edges.size() * sizeof(GraphEdge) +
           adjacency.neighbours().size() * (sizeof(int32_t) + sizeof(float)) + points.size() * sizeof(int32_t) +
           paths.size() * sizeof(float);
}

namespace {

double squaredDistance(const Vec3& a, const Vec3& b) {
    const Vec3 d = a - b;
    return dot(d, d);
}

// Darts uniform in the box of the active voxels' centres (dart_region box), as the original threw
// them. Only those in the cells of the density's filter mask (its active voxels dilated by one:
// where the trilinear density can be above zero) can be accepted, so they are drawn there, and
// `hitChance` is the share of the box those cells cover.
struct BoxDarts {
    openvdb::CoordBBox box;  // of the active voxels' centres
    MaskRegion reachable;
    double hitChance = 1;

    BoxDarts(const openvdb::FloatGrid& density, const openvdb::BoolGrid& mask)
        : box(density.evalActiveVoxelBoundingBox()), reachable(mask) {
        const openvdb::Vec3d lo = box.min().asVec3d(), hi = box.max().asVec3d();
        double inside = 0;  // volume of the mask's cells within the box, in voxels
        for (auto v = mask.cbeginValueOn(); v; ++v) {
            openvdb::CoordBBox cells;
            v.getBoundingBox(cells);
            double overlap = 1;
            for (int a = 0; a < 3; ++a)
                overlap *= std::max(0.0, std::min(hi[a], cells.max()[a] + 0.5) - std::max(lo[a], cells.min()[a] - 0.5));
            inside += overlap;
        }
        double volume = 1;
        for (int a = 0; a < 3; ++a) volume *= hi[a] - lo[a];
        hitChance = volume > 0 ? std::clamp(inside / volume, 1e-9, 1.0) : 1.0;
    }

    // A uniform position in the mask's cells within the box.
    openvdb::Vec3d draw(RandomStream& rng) const {
        const openvdb::Vec3d lo = box.min().asVec3d(), hi = box.max().asVec3d();
        for (int attempt = 0; attempt < 10000; ++attempt) {
            const openvdb::Vec3d p = reachable.draw(rng);
            if (p.x() >= lo.x() && p.y() >= lo.y() && p.z() >= lo.z() && p.x() <= hi.x() && p.y() <= hi.y() &&
                p.z() <= hi.z())
                return p;
        }
        return (lo + hi) * 0.5;  // a degenerate box: its centre
    }
};

// Everything one worker needs to build iterations: per-thread accessors and walkers.
struct IterationBuilder {
    const Volume& volume;
    const Shading& shading;
    const GraphSettings& settings;
    const ActiveRegion& region;
    const openvdb::FloatGrid& densityGrid;
    DensitySampler density;
    SpanWalker spans;
    IndexMap map;
    AllPairsScratch paths;
    const BoxDarts* boxDarts;  // dart_region box; null: darts in the active voxels

    IterationBuilder(const Volume& v, const Shading& s, const GraphSettings& g, const ActiveRegion& r,
                     const BoxDarts* box)
        : volume(v), shading(s), settings(g), region(r), densityGrid(*v.grids().density), density(v.grids()),
          spans(v.grids().densitySpans.get()), map(densityGrid), boxDarts(box) {}

    // SPEC §3.3 with candidates inside active voxels: the minimum spacing adapts so that about
    // `points` darts are accepted by the end of the budget; stops once `points` are placed.
    void throwPoints(GraphIteration& it, uint64_t iteration) {
        RandomStream rng(hashKey(settings.seed, iteration, 0x706f696e7473ULL));
        const Vec3 lo = volume.boundsMin(), hi = volume.boundsMax(), e = hi - lo;
        const double meanExtent = (e.x + e.y + e.z) / 3;
        const double spacing0 = meanExtent > 0 ? settings.initialSpacing * meanExtent : volume.voxelSize();
        const Vec3 margin = Vec3(1, 1, 1) * volume.voxelSize();
        PointGrid occupied(lo - margin, hi + margin, spacing0);
        double q = spacing0 * spacing0, qLast = q;
        const int64_t darts = int64_t(settings.dartsPerPoint) * settings.points;  // up to 10^10
        const int64_t batch = darts / settings.growthChecks;
        int spacingRejections = 0, accepted = 0;  // in the current batch
        // The growth check at dart t, before that dart is tested (SPEC §3.3 step 3).
        const auto growthCheck = [&](int64_t t) {
            const double expected = std::floor(settings.points * std::pow(double(t) / darts, settings.growthPower));
            const double ratio = expected > 0 ? double(it.points.size()) / expected : 1.0;
            // Shrink only as far as the spacing is what turned darts away (the share of
            // spacing rejections among darts that passed the density test): when the
            // density rejects them a smaller spacing adds nothing, and compounding the
            // shrink would collapse it, and the connection radius, towards 0 as the
            // original's did (SPEC §8 B10). With no point yet, keep it too.
            if (!it.points.empty()) {
                const int tested = spacingRejections + accepted;
                const double binding = tested > 0 ? double(spacingRejections) / tested : 0.0;
                q *= ratio >= 1 || settings.ratioSpacingUpdate ? ratio : std::pow(ratio, binding);
            }
            spacingRejections = accepted = 0;
            // Keep cells one to two spacings wide: a collision check then reads the 27 cells
            // around the dart, never 125 (which points it finds does not depend on the cells).
            const double spacing = std::sqrt(q);
            if (spacing < 0.5 * occupied.cell() || spacing > occupied.cell()) {
                occupied = PointGrid(lo - margin, hi + margin, spacing);
                for (size_t i = 0; i < it.points.size(); ++i) occupied.insert(it.points[i], int32_t(i));
            }
        };
        // Darts in the box (dart_region box) that miss where the density can be above zero are
        // rejected whatever they hit, so only their count matters: a geometric draw skips them
        // (the chance of a hit is boxDarts->hitChance), the checks they pass are still made.
        const double missLog = boxDarts && boxDarts->hitChance < 1 ? std::log1p(-boxDarts->hitChance) : 0.0;
        for (int64_t t = -1; int(it.points.size()) < settings.points;) {
            int64_t next = t + 1;
            if (missLog < 0) {
                const double skip = std::floor(std::log1p(-double(rng.uniform())) / missLog);
                next = skip < double(darts) ? t + 1 + int64_t(skip) : darts;
            }
            for (int64_t c = (t + 1) / batch * batch + batch - 1; c <= next && c < darts; c += batch)
                if (c > t) growthCheck(c);
            if (next >= darts) break;
            t = next;
            const openvdb::Vec3d index = boxDarts ? boxDarts->draw(rng) : region.draw(rng);
            if (density.sample(index) < settings.dartDensity) continue;
            const openvdb::Vec3d w = densityGrid.transform().indexToWorld(index);
            const Vec3 p(w.x(), w.y(), w.z());
            if (occupied.any(p, std::sqrt(q), [&](int32_t i) { return squaredDistance(p, it.points[i]) < q; })) {
                ++spacingRejections;
                continue;
            }
            occupied.insert(p, int32_t(it.points.size()));
            it.points.push_back(p);
            ++accepted;
            qLast = q;
        }
        it.spacing = std::sqrt(qLast);
    }

    // Pairs within connection_radius x spacing, nearest first (or in index order), at most
    // max_edges per vertex.
    void connect(GraphIteration& it) {
        const double radius = settings.connectionRadius * it.spacing, r2 = radius * radius;
        const Vec3 lo = volume.boundsMin() - Vec3(1, 1, 1) * volume.voxelSize();
        const Vec3 hi = volume.boundsMax() + Vec3(1, 1, 1) * volume.voxelSize();
        PointGrid grid(lo, hi, std::max(radius, 1e-12));
        for (size_t i = 0; i < it.points.size(); ++i) grid.insert(it.points[i], int32_t(i));
        struct Candidate {
            double d2;
            int32_t a, b;
        };
        std::vector<Candidate> pairs;
        for (size_t i = 0; i < it.points.size(); ++i)
            grid.near(it.points[i], radius, [&](int32_t j) {
                if (j <= int32_t(i)) return;
                const double d2 = squaredDistance(it.points[i], it.points[j]);
                if (d2 < r2) pairs.push_back({d2, int32_t(i), j});
            });
        // Nearest first; or, as the original, each vertex's first partners in acceptance order.
        const bool byIndex = settings.indexOrderEdges;
        std::sort(pairs.begin(), pairs.end(), [byIndex](const Candidate& x, const Candidate& y) {
            if (byIndex) return x.a != y.a ? x.a < y.a : x.b < y.b;
            return x.d2 != y.d2 ? x.d2 < y.d2 : (x.a != y.a ? x.a < y.a : x.b < y.b);
        });
        std::vector<int> degree(it.points.size(), 0);
        for (const Candidate& c : pairs) {
            if (degree[c.a] >= settings.maxEdges || degree[c.b] >= settings.maxEdges) continue;
            ++degree[c.a];
            ++degree[c.b];
            it.edges.push_back({c.a, c.b, 0.0f});
        }
    }

    // Density depth of a segment: midpoint rule on equal sub-steps no longer than `step`, with
    // the scatter-density floor applied inside the volume's active bricks (SPEC §3.5).
    float segmentDepth(const Vec3& from, const Vec3& to) {
        const double length = lg::length(to - from);
        if (!(length > 0)) return 0;
        const Vec3 dir = (to - from) / length;
        const openvdb::Vec3d index = map.position(from), perWorld = map.direction(dir);
        if (!spans.start(index, perWorld, map.worldPerIndex, 0, length)) return 0;
        const double stepWorld = settings.step * volume.voxelSize();
        if (settings.legacyQuadrature) return legacyDepth(index, perWorld, length, stepWorld);
        const int steps = std::max(1, int(std::ceil(length / stepWorld)));
        const double dt = length / steps;
        double depth = 0, t0, t1;
        while (spans.next(t0, t1)) {
            const int k0 = std::max(0, int(std::ceil(t0 / dt - 0.5)));
            for (int k = k0; k < steps; ++k) {
                const double t = (k + 0.5) * dt;
                if (t > t1) break;
                depth += std::max(settings.scatterDensity(shading, density.sample(index + perWorld * t)),
                                  settings.scatterDensityMin) * dt;
            }
            if (t1 >= length) break;
        }
        return float(depth);
    }

    // The original's edge depth (GraphSettings::legacyQuadrature), the spans already started: a
    // sample every step from one step off the start (legacyFirstSample), each weighing a step.
    float legacyDepth(const openvdb::Vec3d& index, const openvdb::Vec3d& perWorld, double length, double step) {
        double depth = 0, t0, t1;
        while (spans.next(t0, t1)) {
            t1 = std::min(t1, length);
            for (double t = legacyFirstSample(t0, step); t <= t1; t += step)
                depth += std::max(settings.scatterDensity(shading, density.sample(index + perWorld * t)),
                                  settings.scatterDensityMin) * step;
            if (t1 >= length) break;
        }
        return float(depth);
    }

    // Builds one iteration, advancing `progress` by points + 10 units in all; returns early
    // (leaving the iteration incomplete) once the progress callback cancels.
    void build(GraphIteration& it, uint64_t iteration, Progress& progress, double& secondsPoints, double& secondsEdges,
               double& secondsPaths) {
        using clock = std::chrono::steady_clock;
        const auto t0 = clock::now();
        throwPoints(it, iteration);
        if (!progress.advance(5)) return;
        const auto t1 = clock::now();
        connect(it);
        for (GraphEdge& e : it.edges) e.depth = segmentDepth(it.points[e.a], it.points[e.b]);
        it.adjacency = SparseGraph(int(it.points.size()), it.edges);
        it.components = connectedComponents(it.adjacency);
        // The most transmissive channel decides how far light can usefully travel.
        const float minExtinction = minPositiveComponent(shading.extinction);
        it.maxDepth = settings.pathCutoff > 0 && std::isfinite(minExtinction)
                          ? -std::log(settings.pathCutoff) / minExtinction
                          : std::numeric_limits<double>::infinity();
        const auto t2 = clock::now();
        if (!progress.advance(5)) return;
        size_t done = 0;  // progress units of this iteration's paths
        if (cachePaths(it.points.size())) {
            const bool finished = allPairsDepths(it.adjacency, it.maxDepth, it.paths, paths, [&](size_t sources) {
                if (sources % 16 != 0) return true;
                done += 16;
                return progress.advance(16);
            });
            if (!finished) return;
        }
        progress.advance(uint64_t(settings.points) - std::min<uint64_t>(done, uint64_t(settings.points)));
        const auto t3 = clock::now();
        secondsPoints = std::chrono::duration<double>(t1 - t0).count();
        secondsEdges = std::chrono::duration<double>(t2 - t1).count();
        secondsPaths = std::chrono::duration<double>(t3 - t2).count();
    }

    bool cachePaths(size_t n) const {
        const double bytes = double(n) * double(n) / 2 * sizeof(float) * settings.iterations;
        return n > 1 && bytes <= double(settings.pathCacheMegabytes) * 1024 * 1024;
    }
};

}  // namespace

std::shared_ptr<const Graph> createGraph(const Context& context, std::shared_ptr<const Scene> scene,
                                         const GraphSettings& settings) {
    const Volume& volume = *scene->volume;
    if (volume.empty()) fail(Status::InvalidArgument, "the volume has no active voxels: nothing to build a graph in");
    auto graph = std::make_shared<Graph>();
    graph->scene = scene;
    graph->settings = settings;
    graph->iterations.resize(size_t(settings.iterations));
    const ActiveRegion region(*volume.grids().density);
    std::unique_ptr<BoxDarts> boxDarts;
    if (settings.boxDarts && volume.grids().densityMask)
        boxDarts = std::make_unique<BoxDarts>(*volume.grids().density, *volume.grids().densityMask);
    std::vector<double> seconds(size_t(settings.iterations) * 3, 0.0);
    // Memory the graph keeps: the cached path depths dominate; while they are solved, each worker
    // also holds one iteration's triangle in double.
    const double n = settings.points, pathBytes = n * n / 2 * sizeof(float) * settings.iterations;
    const bool cached = pathBytes <= double(settings.pathCacheMegabytes) * 1024 * 1024;
    const double workers = std::min(context.concurrency(), settings.iterations);
    const double keptBytes = (cached ? pathBytes + workers * n * n / 2 * sizeof(double) : 0) +
                             settings.iterations * n * (sizeof(Vec3) + settings.maxEdges * 12.0);
    context.checkMemory(keptBytes, "a graph of " + std::to_string(settings.iterations) + " iterations of " +
                                       std::to_string(settings.points) + " points");
    Progress progress(context, "graph", uint64_t(settings.iterations) * uint64_t(settings.points + 10));
    context.run([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, settings.iterations), [&](const tbb::blocked_range<int>& range) {
            IterationBuilder builder(volume, scene->shading, settings, region, boxDarts.get());
            for (int i = range.begin(); i != range.end(); ++i) {
                if (progress.cancelled()) return;
                double* s = &seconds[size_t(i) * 3];
                // Keyed by the global index, so a piece of a split bake equals the same iterations of a whole one.
                builder.build(graph->iterations[size_t(i)], uint64_t(settings.firstIteration + i), progress, s[0], s[1],
                              s[2]);
            }
        });
    });
    progress.throwIfCancelled();
    for (int i = 0; i < settings.iterations; ++i) {
        graph->secondsPoints += seconds[size_t(i) * 3];
        graph->secondsEdges += seconds[size_t(i) * 3 + 1];
        graph->secondsPaths += seconds[size_t(i) * 3 + 2];
    }
    return graph;
}

}  // namespace lg
