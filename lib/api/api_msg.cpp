// Entry points of multiple scattering: graphs, MSG bakes, lookups, the MSG cache.
#include <string>
#include <vector>

#include <openvdb/tools/Interpolation.h>

#include "api/handles.h"
#include "msg/msg_grid.h"

using lg::Status;
using lg::api::dictOf;
using lg::api::guard;
using lg::api::require;

namespace {

const lg::GraphIteration& iterationAt(const lg_graph* graph, size_t iteration) {
    const auto& its = graph->graph->iterations;
    if (iteration >= its.size())
        lg::fail(Status::InvalidArgument, "iteration " + std::to_string(iteration) + " is out of range (the graph has " +
                                              std::to_string(its.size()) + ")");
    return its[iteration];
}

lg::MsgQuantity quantityOf(lg_msg_quantity q) {
    if (q < LG_MSG_RAW || q > LG_MSG_EMISSION)
        lg::fail(Status::InvalidArgument, "quantity " + std::to_string(q) +
                                              " is not LG_MSG_RAW, LG_MSG_RADIANCE or LG_MSG_EMISSION");
    return lg::MsgQuantity(q);
}

void checkFinite(const double* p, const char* what) {
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(p[i])) lg::fail(Status::InvalidArgument, std::string(what) + " is not finite");
}

// The probes an MSG kept (lg_msg_probes); NOT_FOUND without them.
const lg::ProbeRecord& keptProbes(const lg::Msg& msg) {
    const lg::ProbeRecord* record = msg.calibration.record.get();
    if (!record)
        lg::fail(Status::NotFound, "the MSG kept no probes: bake it with the msg parameter keep_probes 'on' "
                                   "(and calibration on; a skipped bake keeps none)");
    return *record;
}

// One field of the probes an MSG kept (lg_msg_probes): returns its floats per probe and, when
// `out` is not null, writes them there, probe after probe (a size query computes nothing else).
size_t probeField(const lg::Msg& msg, const std::string& field, float* out) {
    const lg::ProbeRecord& record = keptProbes(msg);
    const lg::ProbeSet& probes = record.probes;
    const lg::MsgGrid& grid = msg.grid();
    const size_t n = probes.positions.size(), lights = grid.low.size();
    const auto put = [&](const auto& x) {
        for (int c = 0; c < 3; ++c) *out++ = float(x[c]);
    };
    // The directional grids, trilinear at each probe.
    const double inverseVoxel = 1.0 / grid.grid->voxelSize().x();
    const auto sample = [&](const auto& g, size_t p) {
        return openvdb::tools::BoxSampler::sample(g->tree(), lg::toVdb(probes.positions[p]) * inverseVoxel);
    };
    const auto needDirectional = [&] {
        if (!grid.flux) lg::fail(Status::NotFound, "probe field '" + field + "' exists only with an anisotropic phase");
    };
    if (field == "position") {
        if (out) for (const lg::Vec3& x : probes.positions) put(x);
        return 3;
    }
    if (field == "fluence") {
        if (out) for (size_t p = 0; p < n; ++p) put((probes.first[p] + probes.second[p]) * 0.5f);
        return 3;
    }
    if (field == "fluence_variance") {
        for (size_t p = 0; out && p < n; ++p) {
            const lg::Rgb d = probes.first[p] - probes.second[p];
            put(d * d * 0.25f);
        }
        return 3;
    }
    if (field == "direct") {
        if (out) for (const lg::Rgb& x : probes.direct) put(x);
        return 3;
    }
    if (field == "openness") {
        if (out) std::copy(record.openness.begin(), record.openness.end(), out);
        return 1;
    }
    if (field == "flux" || field == "lookup_flux") {
        needDirectional();
        for (size_t p = 0; out && p < n; ++p) field == "flux" ? put(probes.flux[p]) : put(sample(grid.flux, p));
        return 3;
    }
    if (field == "low_fluence" || field == "lookup_low_share") {
        needDirectional();
        for (size_t p = 0; out && p < n; ++p)
            for (size_t l = 0; l < lights; ++l)
                *out++ = field == "low_fluence" ? probes.lowFluence[p * lights + l] : sample(grid.low[l].share, p);
        return lights;
    }
    if (field == "low_flux" || field == "lookup_low_flux") {
        needDirectional();
        for (size_t p = 0; out && p < n; ++p)
            for (size_t l = 0; l < lights; ++l)
                field == "low_flux" ? put(probes.lowFlux[p * lights + l]) : put(sample(grid.low[l].flux, p));
        return 3 * lights;
    }
    lg::fail(Status::InvalidArgument, "unknown probe field '" + field +
                                          "' (position, fluence, fluence_variance, direct, openness, flux, "
                                          "low_fluence, low_flux, lookup_flux, lookup_low_share, lookup_low_flux)");
}

}  // namespace

extern "C" {

lg_status lg_graph_create(lg_context* context, const lg_scene* scene, const lg_params* params, lg_graph** out) {
    return guard(__func__, [&] {
        require(context, "context");
        require(scene, "scene");
        require(out, "out");
        const lg::GraphSettings settings = lg::GraphSettings::fromParams(lg::ParamReader(dictOf(params), LG_SCOPE_GRAPH));
        auto handle = std::make_unique<lg_graph>();
        handle->graph = lg::createGraph(context->context, scene->scene, settings);
        *out = handle.release();
    });
}

lg_status lg_graph_retain(lg_graph* graph) { return lg::api::retain(__func__, graph); }
lg_status lg_graph_release(lg_graph* graph) { return lg::api::release(__func__, graph); }

lg_status lg_graph_iteration_count(const lg_graph* graph, size_t* out) {
    return guard(__func__, [&] {
        require(graph, "graph");
        require(out, "out");
        *out = graph->graph->iterations.size();
    });
}

lg_status lg_graph_iteration_stats(const lg_graph* graph, size_t iteration, uint64_t* points, uint64_t* edges,
                                   uint64_t* components, double* spacing) {
    return guard(__func__, [&] {
        require(graph, "graph");
        const lg::GraphIteration& it = iterationAt(graph, iteration);
        if (points) *points = it.points.size();
        if (edges) *edges = it.edges.size();
        if (components) *components = uint64_t(it.components);
        if (spacing) *spacing = it.spacing;
    });
}

lg_status lg_graph_stage_seconds(const lg_graph* graph, const char* stage, double* seconds) {
    return guard(__func__, [&] {
        require(graph, "graph");
        require(stage, "stage");
        require(seconds, "seconds");
        const std::string s = stage;
        const lg::Graph& g = *graph->graph;
        if (s == "points") *seconds = g.secondsPoints;
        else if (s == "edges") *seconds = g.secondsEdges;
        else if (s == "paths") *seconds = g.secondsPaths;
        else lg::fail(Status::InvalidArgument, "unknown stage '" + s + "'; expected points, edges or paths");
    });
}

lg_status lg_graph_retained_bytes(const lg_graph* graph, uint64_t* bytes) {
    return guard(__func__, [&] {
        require(graph, "graph");
        require(bytes, "bytes");
        uint64_t total = 0;
        for (const auto& it : graph->graph->iterations) total += it.retainedBytes();
        *bytes = total;
    });
}

lg_status lg_graph_write_ply(const lg_graph* graph, const lg_msg* msg, size_t iteration, const char* path) {
    return guard(__func__, [&] {
        require(graph, "graph");
        require(path, "path");
        iterationAt(graph, iteration);
        lg::writeGraphPly(*graph->graph, msg ? msg->msg.get() : nullptr, int(iteration), path);
    });
}

lg_status lg_msg_bake(lg_context* context, const lg_graph* graph, const lg_scene* scene, const lg_params* params,
                      lg_msg** out) {
    return guard(__func__, [&] {
        require(context, "context");
        require(graph, "graph");
        require(out, "out");
        const lg::BakeSettings settings = lg::BakeSettings::fromParams(lg::ParamReader(dictOf(params), LG_SCOPE_MSG));
        auto handle = std::make_unique<lg_msg>();
        handle->msg = lg::bakeMsg(context->context, *graph->graph, scene ? scene->scene : graph->graph->scene, settings);
        *out = handle.release();
    });
}

lg_status lg_msg_iteration_vertices(const lg_msg* msg, size_t iteration, size_t* count, double* positions,
                                    float* diffused) {
    return guard(__func__, [&] {
        require(msg, "msg");
        require(count, "count");
        const auto& v = msg->msg->vertices;
        if (iteration >= v.size())
            lg::fail(Status::InvalidArgument, "iteration " + std::to_string(iteration) + " is out of range (" +
                                                  std::to_string(v.size()) + " iterations with vertices)");
        const lg::VertexLight& it = v[iteration];
        *count = it.positions.size();
        if (positions)
            for (size_t p = 0; p < it.positions.size(); ++p) {
                positions[3 * p] = it.positions[p].x;
                positions[3 * p + 1] = it.positions[p].y;
                positions[3 * p + 2] = it.positions[p].z;
            }
        if (diffused)
            for (size_t p = 0; p < it.diffused.size(); ++p) {
                diffused[3 * p] = it.diffused[p].r;
                diffused[3 * p + 1] = it.diffused[p].g;
                diffused[3 * p + 2] = it.diffused[p].b;
            }
    });
}

lg_status lg_msg_from_vertices(lg_context* context, const lg_scene* scene, size_t iteration_count,
                               const uint64_t* counts, const double* positions, const float* diffused,
                               const lg_params* params, lg_msg** out) {
    return guard(__func__, [&] {
        require(context, "context");
        require(scene, "scene");
        require(counts, "counts");
        require(out, "out");
        if (iteration_count == 0 || iteration_count > 1000000)
            lg::fail(Status::InvalidArgument, "iteration_count " + std::to_string(iteration_count) +
                                                  " is outside [1, 1000000]");
        uint64_t total = 0;
        for (size_t i = 0; i < iteration_count; ++i) {
            if (counts[i] > 100000)
                lg::fail(Status::InvalidArgument, "counts[" + std::to_string(i) + "] = " + std::to_string(counts[i]) +
                                                      " is above the 100000 points an iteration can have");
            total += counts[i];
        }
        if (total > 0) {
            require(positions, "positions");
            require(diffused, "diffused");
        }
        const lg::BakeSettings settings = lg::BakeSettings::fromParams(lg::ParamReader(dictOf(params), LG_SCOPE_MSG));
        context->context.checkMemory(double(total) * 48, "importing " + std::to_string(total) + " vertices");
        std::vector<lg::VertexLight> vertices(iteration_count);
        size_t offset = 0;
        for (size_t i = 0; i < iteration_count; ++i) {
            lg::VertexLight& v = vertices[i];
            v.positions.resize(size_t(counts[i]));
            v.diffused.resize(size_t(counts[i]));
            for (size_t p = 0; p < size_t(counts[i]); ++p, ++offset) {
                v.positions[p] = {positions[3 * offset], positions[3 * offset + 1], positions[3 * offset + 2]};
                v.diffused[p] = {diffused[3 * offset], diffused[3 * offset + 1], diffused[3 * offset + 2]};
            }
        }
        auto handle = std::make_unique<lg_msg>();
        handle->msg = lg::msgFromVertices(context->context, scene->scene, std::move(vertices), settings);
        *out = handle.release();
    });
}

lg_status lg_msg_retain(lg_msg* msg) { return lg::api::retain(__func__, msg); }
lg_status lg_msg_release(lg_msg* msg) { return lg::api::release(__func__, msg); }

lg_status lg_msg_info(const lg_msg* msg, double* voxel_size, uint64_t* active_voxels) {
    return guard(__func__, [&] {
        require(msg, "msg");
        if (voxel_size) *voxel_size = msg->msg->voxelSize();
        if (active_voxels) *active_voxels = msg->msg->activeVoxels();
    });
}

lg_status lg_msg_stage_seconds(const lg_msg* msg, const char* stage, double* seconds) {
    return guard(__func__, [&] {
        require(msg, "msg");
        require(stage, "stage");
        require(seconds, "seconds");
        const std::string s = stage;
        const lg::Msg& m = *msg->msg;
        if (s == "lighting") *seconds = m.secondsLighting;
        else if (s == "diffusion") *seconds = m.secondsDiffusion;
        else if (s == "rasterization") *seconds = m.secondsRasterization;
        else lg::fail(Status::InvalidArgument, "unknown stage '" + s + "'; expected lighting, diffusion or rasterization");
    });
}

lg_status lg_msg_quality(const lg_msg* msg, const char* figure, double* value) {
    return guard(__func__, [&] {
        require(msg, "msg");
        require(figure, "figure");
        require(value, "value");
        const std::string f = figure;
        const lg::Msg& m = *msg->msg;
        const lg::CalibrationReport& r = m.calibration;
        if (f == "probes") *value = r.probes;
        else if (f == "estimated_error") *value = r.estimatedError;
        else if (f == "energy_error") *value = r.energyError;
        else if (f == "graph_ratio") *value = r.graphRatio.luminance();
        else if (f == "graph_error") *value = r.graphError;
        else if (f == "ms_to_single") *value = r.msToSingle;
        else if (f == "skipped") *value = m.skipped ? 1 : 0;
        else if (f == "seconds") *value = r.seconds;
        else
            lg::fail(Status::InvalidArgument, "unknown figure '" + f +
                                                  "'; expected probes, estimated_error, energy_error, graph_ratio, "
                                                  "graph_error, ms_to_single, skipped or seconds");
    });
}

lg_status lg_msg_density_response(const lg_msg* msg, size_t* count, float* log_density, float* factor) {
    return guard(__func__, [&] {
        require(msg, "msg");
        require(count, "count");
        const lg::DensityResponse& r = msg->msg->calibration.response;
        if (log_density && factor) {
            const size_t n = std::min(*count, r.factor.size());
            std::copy(r.logDensity.begin(), r.logDensity.begin() + long(n), log_density);
            std::copy(r.factor.begin(), r.factor.begin() + long(n), factor);
        }
        *count = r.factor.size();
    });
}

lg_status lg_msg_probes(const lg_msg* msg, const char* field, size_t* count, size_t* components, float* out) {
    return guard(__func__, [&] {
        require(msg, "msg");
        require(field, "field");
        require(count, "count");
        require(components, "components");
        const size_t n = keptProbes(*msg->msg).probes.positions.size();
        const size_t perProbe = probeField(*msg->msg, field, nullptr);  // validates the field
        if (out) {
            if (*count != n || *components != perProbe)
                lg::fail(Status::InvalidArgument, "probe field '" + std::string(field) + "' holds " + std::to_string(n) +
                                                      " x " + std::to_string(perProbe) + " floats; the call passed " +
                                                      std::to_string(*count) + " x " + std::to_string(*components));
            probeField(*msg->msg, field, out);
        }
        *count = n;
        *components = perProbe;
    });
}

lg_status lg_msg_vertex_energy(const lg_msg* msg, size_t iteration, double received[3], double diffused[3]) {
    return guard(__func__, [&] {
        require(msg, "msg");
        require(received, "received");
        require(diffused, "diffused");
        const auto& v = msg->msg->vertices;
        if (iteration >= v.size())
            lg::fail(Status::InvalidArgument, "iteration " + std::to_string(iteration) + " is out of range (" +
                                                  std::to_string(v.size()) + " baked iterations)");
        for (int c = 0; c < 3; ++c) {
            received[c] = diffused[c] = 0;
            for (const lg::Rgb& x : v[iteration].received) received[c] += x[c];
            for (const lg::Rgb& x : v[iteration].diffused) diffused[c] += x[c];
        }
    });
}

lg_status lg_msg_sample(const lg_msg* msg, lg_msg_quantity quantity, const double position[3], float rgb_out[3]) {
    return guard(__func__, [&] {
        require(msg, "msg");
        require(position, "position");
        require(rgb_out, "rgb_out");
        checkFinite(position, "position");
        const lg::MsgSampler sampler(*msg->msg, lg::LookupOrder::Any);
        const lg::Rgb v = sampler.lookup({position[0], position[1], position[2]}, quantityOf(quantity));
        rgb_out[0] = v.r;
        rgb_out[1] = v.g;
        rgb_out[2] = v.b;
    });
}

lg_status lg_msg_sample_batch(const lg_msg* msg, lg_msg_quantity quantity, size_t count, const float* positions,
                              int64_t position_stride, float* rgb_out, int64_t rgb_stride) {
    return guard(__func__, [&] {
        require(msg, "msg");
        if (count == 0) return;
        require(positions, "positions");
        require(rgb_out, "rgb_out");
        if (position_stride < 3 || rgb_stride < 3)
            lg::fail(Status::InvalidArgument, "strides must be at least 3 floats");
        const lg::MsgSampler sampler(*msg->msg, lg::LookupOrder::Any);
        const auto positionAt = [&](size_t k) {
            const float* p = positions + int64_t(k) * position_stride;
            const double x[3] = {p[0], p[1], p[2]};
            if (!(std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2])))  // named only on failure
                checkFinite(x, ("positions[" + std::to_string(k) + "]").c_str());
            return openvdb::Vec3d(x[0], x[1], x[2]);
        };
        const auto storeAt = [&](size_t k, const lg::Rgb& v) {
            float* o = rgb_out + int64_t(k) * rgb_stride;
            o[0] = v.r;
            o[1] = v.g;
            o[2] = v.b;
        };
        sampler.lookupBatch(count, quantityOf(quantity), positionAt, storeAt);
    });
}

lg_status lg_msg_write(const lg_msg* msg, const char* path) {
    return guard(__func__, [&] {
        require(msg, "msg");
        require(path, "path");
        lg::writeMsg(*msg->msg, path);
    });
}

lg_status lg_msg_write_with_volume(const lg_msg* msg, const char* path) {
    return guard(__func__, [&] {
        require(msg, "msg");
        require(path, "path");
        lg::writeMsg(*msg->msg, path, lg::MsgFile::WithVolume);
    });
}

lg_status lg_msg_write_with_emission(const lg_msg* msg, const char* path) {
    return guard(__func__, [&] {
        require(msg, "msg");
        require(path, "path");
        lg::writeMsg(*msg->msg, path, lg::MsgFile::WithEmission);
    });
}

lg_status lg_msg_read(lg_context* context, const lg_scene* scene, const char* path, lg_msg** out) {
    return guard(__func__, [&] {
        require(context, "context");
        require(scene, "scene");
        require(path, "path");
        require(out, "out");
        auto handle = std::make_unique<lg_msg>();
        handle->msg = lg::readMsg(context->context, scene->scene, path);
        *out = handle.release();
    });
}

}  // extern "C"
