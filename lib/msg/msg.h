// bake-MSG: light the vertices of a graph, diffuse that light along the least-occluded paths,
// and splat it into a sparse low-resolution RGB grid (the multiple-scattering grid, MSG) that
// renderers read as an in-scattering source. Immutable once baked; lookups are thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/context.h"
#include "core/math.h"
#include "graph/graph.h"
#include "msg/calibration.h"
#include "scene/light_cache.h"
#include "scene/scene.h"

namespace lg {

class ParamReader;

// SPEC-lightgraph.md §3.7–3.11 constants, as parameters (scope "msg").
struct BakeSettings {
    int gridFactor = 0;          // MSG voxel = gridFactor x density voxel; 0: msgGridFactor decides
    int pointsPerKernel = 3;     // k: the kernel holds about k x iterations points
    double kernelTailWeight = 0.1;  // Gaussian weight at the kernel radius
    int pointsPerCell = 8;       // target of the point-grid voxel-size heuristic
    int lightSampleScale = 10;   // environment samples per vertex = scale x samples (if samples > 1)
    float cutoff = 0.005f;       // vertex shadow rays: Russian roulette below this transmittance
    uint32_t seed = 0;
    // How much light diffusion carries. Conserve (the original): all light a vertex receives,
    // as if none escaped the volume. Escape: the light of every order after the first that a
    // vertex's scattered light feeds, L·P/(1 − αP), with P the probability that light scattered
    // there meets the medium again (1 − mean transmittance to outside over escapeDirections).
    bool escapeEnergy = true;
    int escapeDirections = 16;
    // Diffusion and later orders in the similarity relation's reduced medium (Shading::reduced)
    // when the phase is anisotropic; the probes sample the phase itself either way. Off by
    // default: the grid holds light scattered once or more, which the reduced medium counts
    // partly as unscattered (its estimate came out x4-11 low against the probes, the true
    // medium's x1.1-1.8; after calibration the two are within ±0.02 in error).
    bool phaseSimilarity = false;
    CalibrationSettings calibration;  // path-traced probes that correct the grid (calibration.h)
    // The light caches vertex lighting reads (the render's defaults, so that one build serves
    // both); disabled: shadow rays are marched.
    LightCacheSettings lightCache;
    // The bake is skipped (an MSG of zeros) when the probes find multiple scattering below this
    // fraction of single scattering; 0 never skips.
    double skipBelow = 0.01;
    // Vertex shadow rays by the original LightGraph's fixed-step quadrature (LegacyShadowMarcher,
    // legacy mode), never the light caches.
    bool legacyQuadrature = false;

    static BakeSettings fromParams(const ParamReader& params);
};

// The MSG voxel in density voxels for a bake of `scene` (BakeSettings::gridFactor unless it is
// 0). With 0 the grid is as fine as what the bake resolves: the probes' correction, a Gaussian
// whose weight falls to 0.1 at its radius r (σ = r / 2.15), needs a spacing of at most r / 3
// (0.7σ) to survive trilinear interpolation; a coarser grid blurs it, a finer one only costs.
// Without probes it is the original's 4.
int msgGridFactor(const Scene& scene, const BakeSettings& settings);

struct MsgGrid;  // the OpenVDB grid (msg/msg_grid.h)

// What a lookup returns (see lightgraph.h, LG_MSG_*).
enum class MsgQuantity : int32_t { Raw = 0, Radiance = 1, Emission = 2 };

// Per-iteration vertex values: what rasterisation reads (positions, diffused), kept for
// statistics, debug output and merging bakes split across processes.
struct VertexLight {
    std::vector<Vec3> positions;  // world positions (the graph's points)
    std::vector<Rgb> received;    // L_v: light arriving at each vertex (albedo-weighted) + emission;
                                  // empty for vertices imported by msgFromVertices
    std::vector<Rgb> diffused;    // D_v: after diffusion along the paths
};

class Msg {
public:
    Msg(std::shared_ptr<const Scene> scene, std::unique_ptr<MsgGrid> grid);
    ~Msg();

    const Scene& scene() const { return *scene_; }
    const MsgGrid& grid() const { return *grid_; }
    double voxelSize() const;
    uint64_t activeVoxels() const;

    std::vector<VertexLight> vertices;  // empty for an MSG read from a file
    double secondsLighting = 0, secondsDiffusion = 0, secondsRasterization = 0;
    std::string parameters;  // "name=value ..." of the graph and bake, for the file's metadata
    double kernelRadius = 0;
    CalibrationReport calibration;  // probes == 0: not calibrated
    bool skipped = false;           // multiple scattering negligible: no light was diffused

private:
    std::shared_ptr<const Scene> scene_;
    std::unique_ptr<MsgGrid> grid_;
};

// Bakes an MSG from a graph, lighting it with `lights`' lights (a scene over the same volume
// and extinction as the graph's). Throws Cancelled, InvalidArgument.
std::shared_ptr<const Msg> bakeMsg(const Context& context, const Graph& graph, std::shared_ptr<const Scene> lights,
                                   const BakeSettings& settings);

// Rasterises per-iteration vertex results (in iteration order) into an MSG for `scene`, exactly as
// bakeMsg does after lighting and diffusion: a bake split across processes and merged here equals
// the whole bake bit for bit. Throws InvalidArgument, Cancelled.
std::shared_ptr<const Msg> msgFromVertices(const Context& context, std::shared_ptr<const Scene> scene,
                                           std::vector<VertexLight> vertices, const BakeSettings& settings);

// What a file of writeMsg holds besides the MSG (the vec3 grid "ms", its metadata and, with an
// anisotropic phase, "ms_flux"): the volume's density and emission grids, and with them the
// grid "ms_emission" (LG_MSG_EMISSION at the density's active voxels) for hosts' shaders.
enum class MsgFile { Msg, WithVolume, WithEmission };
// Throws Io, InvalidArgument (the volume has a grid of one of the MSG's names).
void writeMsg(const Msg& msg, const std::string& path, MsgFile contents = MsgFile::Msg);
// Reads an MSG written by writeMsg for `scene` (whose volume must have the bounds recorded).
// Throws Io, Format, NotFound, InvalidArgument.
std::shared_ptr<const Msg> readMsg(const Context& context, std::shared_ptr<const Scene> scene, const std::string& path);

// Writes iteration `iteration` of a graph as an ASCII PLY: vertices (with received and
// diffused light when `msg` has them) and edges (with their density depth).
void writeGraphPly(const Graph& graph, const Msg* msg, int iteration, const std::string& path);

}  // namespace lg
