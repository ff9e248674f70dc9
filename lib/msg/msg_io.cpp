// The MSG cache (.vdb with a vec3 grid "ms" and metadata) and PLY debug output of graphs.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/error.h"
#include "lightgraph.h"
#include "msg/calibration.h"
#include "msg/msg_grid.h"
#include "volume/vdb_access.h"
#include "volume/vdb_layout.h"

namespace lg {

namespace {

// Reads "log_feature:factor ..." with increasing knots and finite, non-negative factors; `what`
// names the response in errors ("density response", "contrast response").
DensityResponse parseResponse(const std::string& text, const std::string& path, const std::string& what) {
    DensityResponse r;
    std::istringstream in(text);
    std::string item;
    while (in >> item) {
        const size_t colon = item.find(':');
        char* end = nullptr;
        const float x = colon == std::string::npos ? NAN : std::strtof(item.c_str(), &end);
        const float f = colon == std::string::npos ? NAN : std::strtof(item.c_str() + colon + 1, &end);
        if (!std::isfinite(x) || !std::isfinite(f) || f < 0 || (!r.logDensity.empty() && !(x > r.logDensity.back())) ||
            r.factor.size() >= 1024)
            fail(Status::Format, "grid 'ms' in '" + path + "' has a malformed " + what + " ('" + item + "')");
        r.logDensity.push_back(x);
        r.factor.push_back(f);
    }
    if (r.factor.size() == 1) fail(Status::Format, "grid 'ms' in '" + path + "' has a " + what + " of one knot");
    return r;
}

constexpr const char* kGridName = "ms";
constexpr const char* kFluxGridName = "ms_flux";  // MsgGrid::flux, with an anisotropic phase
// MsgGrid::low[l], with it: "ms_low_share_<l>" and "ms_flux_low_<l>", l = 0, 1, ...
std::string lowShareGridName(size_t l) { return "ms_low_share_" + std::to_string(l); }
std::string lowFluxGridName(size_t l) { return "ms_flux_low_" + std::to_string(l); }
constexpr const char* kEmissionGridName = "ms_emission";  // MsgFile::WithEmission
constexpr const char* kFormatKey = "lightgraph_msg_format";
// 2: the directional term in parts (each light's ms_low_share_<l> and ms_flux_low_<l>; ms_flux is
// then the higher orders' alone). Isotropic MSGs are still written as 1, which every version reads.
constexpr int kFormatVersion = 2;
constexpr const char* kUnrecordedWorkingSpace = "Linear Rec.709";  // the built-in config's

openvdb::Vec3d vdbBounds(Vec3 v) { return {v.x, v.y, v.z}; }

// LG_MSG_EMISSION at the centre of every active voxel of the density, on its topology and
// transform: a host's shader reads this one attribute instead of rebuilding the lookup's density
// mask and response from nodes (which Cycles evaluates at every step of its volume tracking).
// One thread: the call has no context to say how many.
openvdb::Vec3SGrid::Ptr emissionGrid(const Msg& msg) {
    const openvdb::FloatGrid& density = *msg.scene().volume->grids().density;
    auto tree = std::make_shared<openvdb::Vec3STree>(density.tree(), openvdb::Vec3s(0.0f), openvdb::TopologyCopy());
    tree->voxelizeActiveTiles();
    const MsgSampler sampler(msg, LookupOrder::Any);
    const openvdb::math::Transform& xform = density.transform();
    for (auto leaf = tree->beginLeaf(); leaf; ++leaf)
        for (auto v = leaf->beginValueOn(); v; ++v) {
            const Rgb e = sampler.lookup(xform.indexToWorld(v.getCoord()), MsgQuantity::Emission);
            v.setValue(openvdb::Vec3s(e.r, e.g, e.b));
        }
    auto grid = openvdb::Vec3SGrid::create(tree);
    grid->setTransform(density.transform().copy());
    grid->setName(kEmissionGridName);
    return grid;
}

}  // namespace

void writeMsg(const Msg& msg, const std::string& path, MsgFile contents) {
    openvdb::initialize();
    auto grid = msg.grid().grid->deepCopy();
    grid->setName(kGridName);
    grid->insertMeta(kFormatKey, openvdb::Int32Metadata(msg.grid().low.empty() ? 1 : kFormatVersion));
    grid->insertMeta("lightgraph_version", openvdb::StringMetadata(lg_version_string()));
    grid->insertMeta("lightgraph_parameters", openvdb::StringMetadata(msg.parameters));
    grid->insertMeta("lightgraph_volume", openvdb::StringMetadata(msg.scene().volume->description()));
    grid->insertMeta("lightgraph_working_space", openvdb::StringMetadata(msg.scene().workingSpace));
    grid->insertMeta("lightgraph_bounds_min", openvdb::Vec3DMetadata(vdbBounds(msg.scene().volume->boundsMin())));
    grid->insertMeta("lightgraph_bounds_max", openvdb::Vec3DMetadata(vdbBounds(msg.scene().volume->boundsMax())));
    grid->insertMeta("lightgraph_kernel_radius", openvdb::DoubleMetadata(msg.kernelRadius));
    const CalibrationReport& q = msg.calibration;  // what lg_msg_quality reports
    grid->insertMeta("lightgraph_probes", openvdb::Int32Metadata(q.probes));
    grid->insertMeta("lightgraph_skipped", openvdb::Int32Metadata(msg.skipped ? 1 : 0));
    grid->insertMeta("lightgraph_graph_ratio", openvdb::Vec3DMetadata(openvdb::Vec3d(q.graphRatio.r, q.graphRatio.g, q.graphRatio.b)));
    grid->insertMeta("lightgraph_estimated_error", openvdb::DoubleMetadata(q.estimatedError));
    grid->insertMeta("lightgraph_energy_error", openvdb::DoubleMetadata(q.energyError));
    grid->insertMeta("lightgraph_graph_error", openvdb::DoubleMetadata(q.graphError));
    grid->insertMeta("lightgraph_ms_to_single", openvdb::DoubleMetadata(q.msToSingle));
    grid->insertMeta("lightgraph_probe_seconds", openvdb::DoubleMetadata(q.seconds));
    // "log_density:factor ..." (the lookup's density response; its contrast response likewise, in
    // log contrast, whose mean density a read recomputes from the volume: attachMeanDensity).
    const auto responseText = [](const DensityResponse& r) {
        std::ostringstream out;
        out << std::setprecision(9);
        for (size_t k = 0; k < r.factor.size(); ++k) out << (k ? " " : "") << r.logDensity[k] << ':' << r.factor[k];
        return out.str();
    };
    grid->insertMeta("lightgraph_density_response", openvdb::StringMetadata(responseText(q.response)));
    if (!q.contrast.empty())
        grid->insertMeta("lightgraph_contrast_response", openvdb::StringMetadata(responseText(q.contrast)));
    openvdb::GridPtrVec grids{grid};
    const auto named = [&](openvdb::GridBase::Ptr part, const char* name) {
        if (!part) return;
        part = part->deepCopyGrid();
        part->setName(name);
        grids.push_back(part);
    };
    named(msg.grid().flux, kFluxGridName);
    for (size_t l = 0; l < msg.grid().low.size(); ++l) {
        named(msg.grid().low[l].share, lowShareGridName(l).c_str());
        named(msg.grid().low[l].flux, lowFluxGridName(l).c_str());
    }
    if (contents != MsgFile::Msg) {
        // One file a host loads as a volume object: its density (and emission) with the ms grids.
        const VolumeGrids& volume = msg.scene().volume->grids();
        std::vector<std::string> names{kGridName, kFluxGridName, kEmissionGridName};
        for (size_t l = 0; l < msg.grid().low.size(); ++l) {
            names.push_back(lowShareGridName(l));
            names.push_back(lowFluxGridName(l));
        }
        for (const std::string& name : names)
            if (volume.density->getName() == name || (volume.emission && volume.emission->getName() == name))
                fail(Status::InvalidArgument, "the volume has a grid named '" + name + "' already");
        grids.push_back(volume.density);
        if (volume.emission) grids.push_back(volume.emission);
        if (contents == MsgFile::WithEmission) grids.push_back(emissionGrid(msg));
    }
    try {
        openvdb::io::File file(path);
        file.write(grids);
        file.close();
    } catch (const std::exception& e) {
        fail(Status::Io, "cannot write '" + path + "': " + e.what());
    }
}

namespace {

// Refuses grid `name` of `file` before its tree is read when it holds more nodes (counted by the
// layout check) than a grid at its voxel size over the volume's bounds, with a margin for the
// MSG's dilation, can: what reading allocates is then bounded by the scene, not by the file.
void checkNodesWithinVolume(openvdb::io::File& file, const std::string& name, const VdbLayout& layout,
                            const Volume& volume, const std::string& path) {
    const openvdb::GridBase::ConstPtr meta = file.readGridMetadata(name);
    const openvdb::math::Transform& xform = meta->transform();
    if (!xform.isLinear() || !meta->hasUniformVoxels())
        fail(Status::Format, "grid '" + name + "' in '" + path + "' does not have uniform voxels");
    const openvdb::Vec3d lo = xform.worldToIndex(vdbBounds(volume.boundsMin()));
    const openvdb::Vec3d hi = xform.worldToIndex(vdbBounds(volume.boundsMax()));
    int64_t from[3], to[3];
    for (int a = 0; a < 3; ++a) {
        const double f = std::floor(std::min(lo[a], hi[a])) - 2, t = std::ceil(std::max(lo[a], hi[a])) + 2;
        if (!(f > -1e9 && t < 1e9)) fail(Status::Format, "grid '" + name + "' in '" + path + "' has a degenerate transform");
        from[a] = int64_t(f);
        to[a] = int64_t(t);
    }
    const VdbLayout::Nodes most = VdbLayout::covering(from, to), held = layout.nodes.at(name);
    if (held.leaves > most.leaves || held.internal > most.internal)
        fail(Status::Format, "grid '" + name + "' in '" + path + "' holds " + std::to_string(held.leaves) + " leaf and " +
                                 std::to_string(held.internal) + " internal nodes, more than a grid of its voxels over the "
                                 "volume's bounds can (" + std::to_string(most.leaves) + " and " +
                                 std::to_string(most.internal) + ")");
}

// One of an MSG file's directional grids: of type GridT, on the 'ms' grid's voxels, every active
// value `valid` (else the error says it `invalid`).
template <typename GridT, typename Valid>
typename GridT::Ptr directionalGrid(const openvdb::GridBase::Ptr& base, const std::string& name, const std::string& path,
                                    const openvdb::Vec3SGrid& ms, Valid&& valid, const char* invalid) {
    const std::string where = "grid '" + name + "' in '" + path + "'";
    auto grid = openvdb::gridPtrCast<GridT>(base);
    if (!grid)
        fail(Status::Format, where + " is a " + base->valueType() + " grid, not " +
                                 openvdb::typeNameAsString<typename GridT::ValueType>());
    if (grid->transform() != ms.transform()) fail(Status::Format, where + " does not share the 'ms' grid's voxels");
    for (auto it = grid->cbeginValueOn(); it; ++it)
        if (!valid(*it)) fail(Status::Format, where + " has a value that " + invalid);
    return grid;
}

}  // namespace

std::shared_ptr<const Msg> readMsg(const Context& context, std::shared_ptr<const Scene> scene, const std::string& path) {
    openvdb::initialize();
    openvdb::GridBase::Ptr base, fluxBase;
    std::vector<std::pair<openvdb::GridBase::Ptr, openvdb::GridBase::Ptr>> lowBases;  // share, flux by light
    std::vector<std::string> names{kGridName, kFluxGridName};
    for (size_t l = 0; l < MsgGrid::kMaxLowOrderLights; ++l) {
        names.push_back(lowShareGridName(l));
        names.push_back(lowFluxGridName(l));
    }
    const VdbLayout layout = checkVdbLayout(path, names);  // before OpenVDB parses anything
    try {
        openvdb::io::File file(path);
        file.open(false);
        if (!file.hasGrid(kGridName))
            fail(Status::NotFound, "'" + path + "' has no grid named 'ms': not a LightGraph multiple-scattering grid");
        if (!layout.checked(kGridName))
            fail(Status::Format, "grid 'ms' in '" + path + "' is not a vec3s grid LightGraph can check");
        checkNodesWithinVolume(file, kGridName, layout, *scene->volume, path);
        base = file.readGrid(kGridName);
        const auto optional = [&](const std::string& name) -> openvdb::GridBase::Ptr {
            if (!file.hasGrid(name)) return nullptr;
            if (!layout.checked(name))
                fail(Status::Format, "grid '" + name + "' in '" + path + "' is not a grid LightGraph can check");
            checkNodesWithinVolume(file, name, layout, *scene->volume, path);
            return file.readGrid(name);
        };
        fluxBase = optional(kFluxGridName);
        for (size_t l = 0; l < MsgGrid::kMaxLowOrderLights; ++l) {
            auto share = optional(lowShareGridName(l)), flux = optional(lowFluxGridName(l));
            if (!share && !flux) break;
            if (!share || !flux || !fluxBase)
                fail(Status::Format, "'" + path + "' has only part of the directional term (grids 'ms_flux', "
                                     "'ms_low_share_<l>' and 'ms_flux_low_<l>' come together)");
            lowBases.emplace_back(share, flux);
        }
        file.close();
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {  // corrupt files also surface as bad_alloc or I/O errors
        fail(Status::Format, "'" + path + "' is not a readable OpenVDB file: " + e.what());
    }
    auto grid = openvdb::gridPtrCast<openvdb::Vec3SGrid>(base);
    if (!grid) fail(Status::Format, "grid 'ms' in '" + path + "' is a " + base->valueType() + " grid, not vec3s");
    const auto format = grid->getMetadata<openvdb::Int32Metadata>(kFormatKey);
    if (!format) fail(Status::Format, "grid 'ms' in '" + path + "' has no LightGraph metadata");
    if (format->value() > kFormatVersion)
        fail(Status::Unsupported, "'" + path + "' is MSG format " + std::to_string(format->value()) +
                                      ", newer than this library reads (" + std::to_string(kFormatVersion) + ")");
    if (!grid->transform().isLinear() || !grid->hasUniformVoxels())
        fail(Status::Format, "grid 'ms' in '" + path + "' does not have uniform voxels");
    const auto lo = grid->getMetadata<openvdb::Vec3DMetadata>("lightgraph_bounds_min");
    const auto hi = grid->getMetadata<openvdb::Vec3DMetadata>("lightgraph_bounds_max");
    const Volume& volume = *scene->volume;
    const double tolerance = 1e-6 * (1 + length(volume.boundsMax() - volume.boundsMin()));
    if (!lo || !hi || (lo->value() - vdbBounds(volume.boundsMin())).length() > tolerance ||
        (hi->value() - vdbBounds(volume.boundsMax())).length() > tolerance)
        fail(Status::InvalidArgument, "'" + path + "' was baked for a volume with other bounds than the scene's");
    // Files from before colour management were all in linear Rec.709, the built-in working space.
    const auto space = grid->getMetadata<openvdb::StringMetadata>("lightgraph_working_space");
    const std::string fileSpace = space ? space->value() : std::string(kUnrecordedWorkingSpace);
    if (fileSpace != scene->workingSpace)
        fail(Status::InvalidArgument, "'" + path + "' holds light in working space '" + fileSpace +
                                          (space ? "'" : "' (it records none: written before colour management)") +
                                          ", the scene renders in '" + scene->workingSpace + "'");
    for (auto it = grid->cbeginValueOn(); it; ++it) {
        const openvdb::Vec3s v = *it;
        if (!std::isfinite(v.x()) || !std::isfinite(v.y()) || !std::isfinite(v.z()))
            fail(Status::Format, "grid 'ms' in '" + path + "' has a non-finite value");
    }
    auto msgGrid = std::make_unique<MsgGrid>();
    msgGrid->grid = grid;
    // The directional term's grids: on the 'ms' grid's voxels, flux ratios of length at most 1
    // and shares in [0, 1] (each light's two together, and only beside ms_flux: checked above).
    const auto isRatio = [](const openvdb::Vec3s& r) { return r.lengthSqr() <= 1.0001f; };  // F/φ, finite
    const char* notRatio = "is not a flux ratio (|F/phi| > 1)";
    if (fluxBase) msgGrid->flux = directionalGrid<openvdb::Vec3SGrid>(fluxBase, kFluxGridName, path, *grid, isRatio, notRatio);
    for (size_t l = 0; l < lowBases.size(); ++l)
        msgGrid->low.push_back(
            {directionalGrid<openvdb::FloatGrid>(lowBases[l].first, lowShareGridName(l), path, *grid,
                                                 [](float v) { return v >= 0 && v <= 1; }, "is not a share (outside [0, 1])"),
             directionalGrid<openvdb::Vec3SGrid>(lowBases[l].second, lowFluxGridName(l), path, *grid, isRatio, notRatio)});
    DensityResponse contrast;
    if (const auto m = grid->getMetadata<openvdb::StringMetadata>("lightgraph_contrast_response"))
        contrast = parseResponse(m->value(), path, "contrast response");
    if (!contrast.empty()) attachMeanDensity(context, *scene, *msgGrid);
    auto msg = std::make_shared<Msg>(std::move(scene), std::move(msgGrid));
    if (const auto p = grid->getMetadata<openvdb::StringMetadata>("lightgraph_parameters")) msg->parameters = p->value();
    if (const auto r = grid->getMetadata<openvdb::DoubleMetadata>("lightgraph_kernel_radius")) msg->kernelRadius = r->value();
    CalibrationReport& q = msg->calibration;
    const auto number = [&](const char* key, double& out) {
        if (const auto m = grid->getMetadata<openvdb::DoubleMetadata>(key)) out = m->value();
    };
    if (const auto m = grid->getMetadata<openvdb::Int32Metadata>("lightgraph_probes")) q.probes = std::max(0, m->value());
    if (const auto m = grid->getMetadata<openvdb::Int32Metadata>("lightgraph_skipped")) msg->skipped = m->value() != 0;
    if (const auto m = grid->getMetadata<openvdb::Vec3DMetadata>("lightgraph_graph_ratio"))
        q.graphRatio = Rgb(float(m->value().x()), float(m->value().y()), float(m->value().z()));
    number("lightgraph_estimated_error", q.estimatedError);
    number("lightgraph_energy_error", q.energyError);
    number("lightgraph_graph_error", q.graphError);
    number("lightgraph_ms_to_single", q.msToSingle);
    number("lightgraph_probe_seconds", q.seconds);
    if (const auto m = grid->getMetadata<openvdb::StringMetadata>("lightgraph_density_response"))
        q.response = parseResponse(m->value(), path, "density response");
    q.contrast = std::move(contrast);
    return msg;
}

void writeGraphPly(const Graph& graph, const Msg* msg, int iteration, const std::string& path) {
    if (iteration < 0 || iteration >= int(graph.iterations.size()))
        fail(Status::InvalidArgument, "iteration " + std::to_string(iteration) + " is out of range (the graph has " +
                                          std::to_string(graph.iterations.size()) + ")");
    const GraphIteration& it = graph.iterations[size_t(iteration)];
    const bool withLight = msg && size_t(iteration) < msg->vertices.size();
    std::ofstream out(path);
    if (!out) fail(Status::Io, "cannot write '" + path + "'");
    out << "ply\nformat ascii 1.0\ncomment LightGraph graph, iteration " << iteration << "\n";
    out << "element vertex " << it.points.size() << "\nproperty float x\nproperty float y\nproperty float z\n";
    if (withLight)
        out << "property float received_r\nproperty float received_g\nproperty float received_b\n"
               "property float diffused_r\nproperty float diffused_g\nproperty float diffused_b\n";
    out << "element edge " << it.edges.size() << "\nproperty int vertex1\nproperty int vertex2\nproperty float depth\n"
        << "end_header\n"
        << std::setprecision(9);
    for (size_t v = 0; v < it.points.size(); ++v) {
        out << it.points[v].x << ' ' << it.points[v].y << ' ' << it.points[v].z;
        if (withLight) {
            const Rgb& r = msg->vertices[size_t(iteration)].received[v];
            const Rgb& d = msg->vertices[size_t(iteration)].diffused[v];
            out << ' ' << r.r << ' ' << r.g << ' ' << r.b << ' ' << d.r << ' ' << d.g << ' ' << d.b;
        }
        out << '\n';
    }
    for (const GraphEdge& e : it.edges) out << e.a << ' ' << e.b << ' ' << e.depth << '\n';
    if (!out) fail(Status::Io, "writing '" + path + "' failed");
}

}  // namespace lg
