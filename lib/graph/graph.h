// create-graph: λ independent random graphs thrown into a volume, with the optical depth of
// every edge through the multiple-scattering density and the least-occluded paths between all
// vertex pairs. The graph depends on the volume and shading only, never on a light, so one
// graph serves every bake while only the lights change. Immutable once built.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/context.h"
#include "core/math.h"
#include "graph/shortest_paths.h"
#include "scene/scene.h"

namespace lg {

class ParamReader;

// SPEC-lightgraph.md §2–3 constants, as parameters (scope "graph").
struct GraphSettings {
    int iterations = 10;
    int64_t firstIteration = 0;   // global index of iteration 0: a piece of a bake split across processes
    uint32_t seed = 0;
    int points = 750;             // target vertices per iteration
    int maxEdges = 12;            // per vertex
    double connectionRadius = 1.7;  // x final minimum spacing
    double initialSpacing = 0.13;   // x mean extent of the active bounding box
    float dartDensity = 0.001f;     // raw density a candidate needs
    int dartsPerPoint = 27;         // candidates per iteration = dartsPerPoint x points
    double growthPower = 0.17;
    int growthChecks = 100;
    double step = 3;                // edge and vertex-light shadow steps, in voxels
    float scatterDensityScale = 1.0f;
    float scatterDensityMin = 0.025f;
    int64_t pathCacheMegabytes = 1024;
    double pathCutoff = 1e-6;       // paths whose transmittance falls below this carry no light
    // Edge depth by the original LightGraph's quadrature (legacy mode): samples every `step` from
    // one step off the edge's start, each standing for a whole step, instead of the midpoint rule.
    bool legacyQuadrature = false;
    // Edges to each vertex's first partners in acceptance order (the original's greedy loop,
    // SPEC §3.4) instead of the nearest ones.
    bool indexOrderEdges = false;
    // The spacing's squared scale by the whole count ratio at every growth check, as the
    // original (which shrinks it even where the density, not the spacing, turned darts away).
    bool ratioSpacingUpdate = false;
    // Darts uniform in the box of the active voxels' centres, as the original threw them (they
    // also reach the half-voxel shell around active voxels where the trilinear density is above
    // dart_density), instead of in the active voxels' cells.
    bool boxDarts = false;

    static GraphSettings fromParams(const ParamReader& params);
    // The density the multiple-scattering medium sees: ρ · s_d · s_sh · s_ms, clamped.
    float scatterDensity(const Shading& shading, float raw) const {
        return std::clamp(raw * shading.densityScale * shading.shadowDensityScale * scatterDensityScale, 0.0f,
                          shading.densityMax);
    }
};

// One iteration's graph. Vertex order is acceptance order.
struct GraphIteration {
    std::vector<Vec3> points;       // world positions
    std::vector<GraphEdge> edges;   // density depth (world length x density) per edge
    SparseGraph adjacency;
    double spacing = 0;             // final minimum distance between points
    int components = 0;
    // Least density depth for every pair i < j, packed by rows (empty: recomputed on demand).
    std::vector<float> paths;
    double maxDepth = 0;  // density depth beyond which paths are dropped (see pathCutoff)

    size_t pairIndex(size_t i, size_t j) const { return packedPairIndex(points.size(), i, j); }  // i < j
    // Least density depth from `source` to every vertex (0 at the source).
    void depthsFrom(int source, std::vector<float>& out, DijkstraScratch& scratch) const;
    size_t retainedBytes() const;
};

class Graph {
public:
    std::shared_ptr<const Scene> scene;
    GraphSettings settings;
    std::vector<GraphIteration> iterations;
    double secondsPoints = 0, secondsEdges = 0, secondsPaths = 0;  // summed over iterations (CPU time)
};

// Builds a graph. Throws Status::Cancelled if the progress callback cancels, InvalidArgument
// for an empty volume.
std::shared_ptr<const Graph> createGraph(const Context& context, std::shared_ptr<const Scene> scene,
                                         const GraphSettings& settings);

}  // namespace lg
