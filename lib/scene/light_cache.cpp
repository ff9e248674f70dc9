#include "scene/light_cache.h"

#include <chrono>
#include <memory>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/context.h"
#include "core/error.h"
#include "scene/scene.h"
#include "volume/march.h"

namespace lg {

namespace {

// Cache slabs a distant light's sweep marches exactly before it reads the depth found upstream:
// each read is a bilinear interpolation, which blurs; fewer reads, less blur, more samples.
constexpr int kSweepSlabs = 8;
// Density samples per density voxel along the cache's own marches (midpoint rule, no jitter:
// the caches are deterministic and noise-free).
constexpr double kSamplesPerVoxel = 1.0;
// Index-space step of the environment cache's sweeps (one per direction), in density voxels.
constexpr double kEnvironmentStep = 2.0;
// Directions of an environment cache under auto. Its quadrature's error is a share of the sky's
// light, so of the image it is that error times the sky's share of the light. Measured under a
// sky alone (the Mantaflow plume, bench/shadow_cache.py, 2026-12-24), the single scattering's
// in-volume RMSE against the exact path: below the render's noise at 32 directions, 1.4% at 16,
// 4.2% at 8 (~ D^-1.6). Auto keeps the image's share of that error at most what 32 directions
// give a sky alone: D = 32 · share^(1/1.6), never below 16 (at 8 the thick cloud's mean moved
// -0.24% -> -0.47%), so a sun with a sky of under a third of the light takes 16.
constexpr int kEnvironmentDirectionsMax = 32, kEnvironmentDirectionsMin = 16;
constexpr double kEnvironmentQuadratureOrder = 1.6;

// A lattice over the density's support (active voxels dilated by one, plus a voxel of margin, so
// that the border nodes see no density) with at most `resolution` nodes along its longest axis.
struct LatticeShape {
    double lo[3];
    double spacing;
    int dims[3];
    size_t nodes() const { return size_t(dims[0]) * size_t(dims[1]) * size_t(dims[2]); }
};

LatticeShape shapeOver(const openvdb::FloatGrid& density, int resolution) {
    const openvdb::CoordBBox box = density.evalActiveVoxelBoundingBox();
    double lo[3], hi[3], extent = 0;
    for (int a = 0; a < 3; ++a) {
        lo[a] = double(box.min()[a]) - 2;
        hi[a] = double(box.max()[a]) + 2;
        extent = std::max(extent, hi[a] - lo[a]);
    }
    LatticeShape s;
    s.spacing = std::max(1.0, extent / double(std::max(resolution - 1, 1)));
    for (int a = 0; a < 3; ++a) {
        s.lo[a] = lo[a];
        s.dims[a] = std::max(2, int(std::ceil((hi[a] - lo[a]) / s.spacing)) + 1);
    }
    return s;
}

// Nodes whose trilinear support (the cells around them) holds a voxel of the dilated density
// mask: the only ones a lookup at a point with density reads.
std::vector<uint8_t> nodesNearDensity(const openvdb::BoolGrid& mask, const LatticeShape& s) {
    std::vector<uint8_t> near(s.nodes(), 0);
    const auto mark = [&](const openvdb::CoordBBox& b) {
        int from[3], to[3];
        for (int a = 0; a < 3; ++a) {
            from[a] = std::max(0, int(std::floor((b.min()[a] - s.lo[a]) / s.spacing)));
            to[a] = std::min(s.dims[a] - 1, int(std::ceil((b.max()[a] - s.lo[a]) / s.spacing)));
        }
        for (int k = from[2]; k <= to[2]; ++k)
            for (int j = from[1]; j <= to[1]; ++j)
                for (int i = from[0]; i <= to[0]; ++i) near[(size_t(k) * s.dims[1] + j) * s.dims[0] + i] = 1;
    };
    for (auto it = mask.cbeginValueOn(); it; ++it) {
        openvdb::CoordBBox b;
        it.getBoundingBox(b);
        mark(b);
    }
    return near;
}

// Counts of nodes near the density (nodesNearDensity) in any box of nodes, in O(1): a summed
// table over (i, j, k). The distant sweep asks it whether a node's march can meet density.
class NearNodeCounts {
public:
    NearNodeCounts(const std::vector<uint8_t>& near, const LatticeShape& s) {
        for (int a = 0; a < 3; ++a) dims_[a] = s.dims[a] + 1;  // a row and column of zeros in front
        sums_.assign(size_t(dims_[0]) * dims_[1] * dims_[2], 0);
        for (int k = 1; k < dims_[2]; ++k)
            for (int j = 1; j < dims_[1]; ++j)
                for (int i = 1; i < dims_[0]; ++i) {
                    const uint32_t own = near[(size_t(k - 1) * s.dims[1] + (j - 1)) * s.dims[0] + (i - 1)];
                    at(i, j, k) = own + at(i - 1, j, k) + at(i, j - 1, k) + at(i, j, k - 1) - at(i - 1, j - 1, k) -
                                  at(i - 1, j, k - 1) - at(i, j - 1, k - 1) + at(i - 1, j - 1, k - 1);
                }
    }
    // Whether a node in [from, to] (inclusive, clamped to the lattice) is near the density.
    bool any(const int from[3], const int to[3]) const {
        int lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::max(from[a], 0);
            hi[a] = std::min(to[a], dims_[a] - 2) + 1;
            if (lo[a] >= hi[a]) return false;
        }
        const uint32_t n = at(hi[0], hi[1], hi[2]) - at(lo[0], hi[1], hi[2]) - at(hi[0], lo[1], hi[2]) -
                           at(hi[0], hi[1], lo[2]) + at(lo[0], lo[1], hi[2]) + at(lo[0], hi[1], lo[2]) +
                           at(hi[0], lo[1], lo[2]) - at(lo[0], lo[1], lo[2]);
        return n > 0;
    }

private:
    uint32_t& at(int i, int j, int k) { return sums_[(size_t(k) * dims_[1] + j) * dims_[0] + i]; }
    uint32_t at(int i, int j, int k) const { return sums_[(size_t(k) * dims_[1] + j) * dims_[0] + i]; }
    int dims_[3];
    std::vector<uint32_t> sums_;
};

// Where the ray p + d t (index space) leaves the box [lo, hi]: the largest t, or 0 when outside.
double exitDistance(const double p[3], const openvdb::Vec3d& d, const double lo[3], const double hi[3]) {
    double tExit = kFarDistance;
    for (int a = 0; a < 3; ++a) {
        if (d[a] > 0) tExit = std::min(tExit, (hi[a] - p[a]) / d[a]);
        else if (d[a] < 0) tExit = std::min(tExit, (lo[a] - p[a]) / d[a]);
        else if (p[a] < lo[a] || p[a] > hi[a]) return 0;
    }
    return std::max(tExit, 0.0);
}

// World length x shadow density along p + d t (index space, t in index units) for t in
// [0, length], by the midpoint rule; `worldPerIndex` converts lengths. Stops early (returning
// what it has) once the depth passes `stopDepth`.
double marchDepth(DensitySampler& density, const DensityMapping& mapping, const double p[3], const openvdb::Vec3d& d,
                  double length, double step, double worldPerIndex, double stopDepth = kFarDistance) {
    if (!(length > 0)) return 0;
    const int n = std::max(1, int(std::ceil(length / step)));
    const double h = length / n;
    double depth = 0;
    for (int s = 0; s < n && depth < stopDepth; ++s) {
        const double t = (s + 0.5) * h;
        const float rho = mapping(density.sample(openvdb::Vec3d(p[0] + d[0] * t, p[1] + d[1] * t, p[2] + d[2] * t)));
        depth += double(rho) * h * worldPerIndex;
    }
    return depth;
}

class Builder {
public:
    Builder(const Context& context, const Scene& scene, const LightCacheSettings& settings, Progress& progress)
        : context_(context), scene_(scene), settings_(settings), progress_(progress),
          grids_(scene.volume->grids()), map_(*grids_.density),
          mapping_{scene.shading.densityScale * scene.shading.shadowDensityScale, scene.shading.densityMax} {}

    // A distant light: slabs swept from the light's side along the dominant index axis of its
    // direction; each node marches kSweepSlabs slabs exactly (samples `sampleStep` density voxels
    // apart), then reads the depth upstream. A march whose nodes around it (one more on every side:
    // a density voxel's trilinear reach is under one node spacing) hold no node near the density
    // would sample only zeros, and is skipped: its depth is 0 either way, bit for bit.
    void sweepDistant(Lattice<float>& depth, Vec3 toLight, const NearNodeCounts& near,
                      double sampleStep = 1.0 / kSamplesPerVoxel, bool reportProgress = true) {
        openvdb::Vec3d d = map_.direction(toLight);
        d.normalize();
        int a = 0;
        for (int c = 1; c < 3; ++c)
            if (std::fabs(d[c]) > std::fabs(d[a])) a = c;
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        const int na = depth.dim(a);
        const int upstream = d[a] > 0 ? 1 : -1;
        const double h = depth.spacing();
        for (int step = 0; step < na; ++step) {
            if (progress_.cancelled()) return;
            const int slab = upstream > 0 ? na - 1 - step : step;
            const int remaining = upstream > 0 ? na - 1 - slab : slab;
            const int k = std::min(kSweepSlabs, remaining);
            const double length = k * h / std::fabs(d[a]);  // index units
            const int target = slab + upstream * k;
            context_.run([&] {
                tbb::parallel_for(tbb::blocked_range<int>(0, depth.dim(c)), [&](const tbb::blocked_range<int>& rows) {
                    DensitySampler density(grids_);
                    for (int jc = rows.begin(); jc != rows.end(); ++jc) {
                        for (int jb = 0; jb < depth.dim(b); ++jb) {
                            int node[3];
                            node[a] = slab;
                            node[b] = jb;
                            node[c] = jc;
                            double p[3];
                            depth.node(node[0], node[1], node[2], p);
                            float value = 0;
                            if (k > 0) {
                                if (meetsDensity(depth, p, d, length, near))
                                    value = float(marchDepth(density, mapping_, p, d, length, sampleStep,
                                                             map_.worldPerIndex));
                                value += upstreamDepth(depth, p, d, length, a, b, c, target);
                            }
                            depth.at(node[0], node[1], node[2]) = value;
                        }
                    }
                });
            });
            if (reportProgress) progress_.advance(uint64_t(depth.dim(b)) * uint64_t(depth.dim(c)));
        }
    }

    // A point light: every node near the density marches to the light (clipped to the lattice).
    void marchPoint(Lattice<float>& depth, const Light& light, const std::vector<uint8_t>& near) {
        const auto& xform = grids_.density->transform();
        double hi[3], lo[3];
        for (int a = 0; a < 3; ++a) {
            lo[a] = depth.lo(a);
            hi[a] = depth.lo(a) + depth.spacing() * (depth.dim(a) - 1);
        }
        forEachNode(depth.dim(0), depth.dim(1), depth.dim(2), [&](DensitySampler& density, int i, int j, int k) {
            if (!near[depth.offset(i, j, k)]) return;
            double p[3];
            depth.node(i, j, k, p);
            const openvdb::Vec3d world = xform.indexToWorld(openvdb::Vec3d(p[0], p[1], p[2]));
            const LightSample ls = light.sample(Vec3(world.x(), world.y(), world.z()), 0, 0);
            openvdb::Vec3d d = map_.direction(ls.toLight);
            const double indexPerWorld = d.length();
            d /= indexPerWorld;
            const double length = std::min(ls.distance * indexPerWorld, exitDistance(p, d, lo, hi));
            depth.at(i, j, k) = float(marchDepth(density, mapping_, p, d, length, 1.0 / kSamplesPerVoxel,
                                                 map_.worldPerIndex));
        });
    }

    // An environment light: `count` fixed directions (importance-sampled by the light through a
    // 2D Fibonacci lattice; a distant light's radiance does not depend on the point), each swept
    // over the lattice like a distant light, its transmittance added at every node. One sweep per
    // direction costs about one pass over the lattice, where a march per node and direction
    // costs the lattice's width: that is what affords a lattice fine enough for thin smoke.
    // The directions estimate the share of the sky's light that arrives; its total ∫ L dω is
    // known exactly, so an unshadowed node gets it exactly whatever the number of directions.
    // Only the nodes near the density (the ones lookups read) are summed; the others stay 0.
    void gatherEnvironment(Lattice<Rgb>& incident, const EnvironmentLight& light, int count,
                           const std::vector<uint8_t>& near, const NearNodeCounts& nearCounts) {
        const Rgb& sigmaT = scene_.shading.extinction;
        const int dims[3] = {incident.dim(0), incident.dim(1), incident.dim(2)};
        const double lo[3] = {incident.lo(0), incident.lo(1), incident.lo(2)};
        Lattice<float> depth(lo, incident.spacing(), dims);
        std::vector<Rgb>& sum = incident.values();  // zero as constructed
        std::vector<uint32_t> summed;  // the nodes near the density
        for (size_t n = 0; n < near.size(); ++n)
            if (near[n]) summed.push_back(uint32_t(n));
        const bool grey = sigmaT.r == sigmaT.g && sigmaT.r == sigmaT.b;
        // The directions through a 2D Fibonacci lattice (a distant light: any point will do).
        const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
        std::vector<LightSample> directions;
        Rgb unshadowed;
        for (int s = 0; s < count; ++s) {
            directions.push_back(light.sample({0, 0, 0}, float((s + 0.5) / count), float(std::fmod(s * golden, 1.0))));
            unshadowed += directions.back().value;
        }
        Rgb weight;
        for (int c = 0; c < 3; ++c) weight[c] = unshadowed[c] > 0 ? light.integral()[c] / unshadowed[c] : 0.0f;
        for (const LightSample& ls : directions) {
            if (progress_.cancelled()) return;
            if (!ls.value.isBlack()) {
                sweepDistant(depth, ls.toLight, nearCounts, kEnvironmentStep, false);
                const Rgb value = ls.value * weight;
                const std::vector<float>& d = depth.values();
                context_.run([&] {
                    tbb::parallel_for(tbb::blocked_range<size_t>(0, summed.size(), 4096),
                                      [&](const tbb::blocked_range<size_t>& r) {
                                          for (size_t i = r.begin(); i != r.end(); ++i) {
                                              const uint32_t n = summed[i];
                                              sum[n] += grey ? value * std::exp(-sigmaT.r * d[n])
                                                             : value * Rgb(std::exp(-sigmaT.r * d[n]),
                                                                           std::exp(-sigmaT.g * d[n]),
                                                                           std::exp(-sigmaT.b * d[n]));
                                          }
                                      });
                });
            }
            progress_.advance(uint64_t(incident.size()) / uint64_t(count));
        }
    }

private:
    // Whether the segment p + d t, t in [0, length] (index space), has a node near the density
    // within one node of the lattice cells it crosses.
    static bool meetsDensity(const Lattice<float>& depth, const double p[3], const openvdb::Vec3d& d, double length,
                             const NearNodeCounts& near) {
        int from[3], to[3];
        for (int a = 0; a < 3; ++a) {
            const double u0 = (p[a] - depth.lo(a)) / depth.spacing();
            const double u1 = (p[a] + d[a] * length - depth.lo(a)) / depth.spacing();
            from[a] = int(std::floor(std::min(u0, u1))) - 1;
            to[a] = int(std::ceil(std::max(u0, u1))) + 1;
        }
        return near.any(from, to);
    }

    // The depth at the point where the ray from node p reaches slab `target`: bilinear in that
    // slab, 0 when the ray has left the lattice (no density lies beyond it).
    static float upstreamDepth(const Lattice<float>& depth, const double p[3], const openvdb::Vec3d& d, double length,
                               int a, int b, int c, int target) {
        const double ub = (p[b] + d[b] * length - depth.lo(b)) / depth.spacing();
        const double uc = (p[c] + d[c] * length - depth.lo(c)) / depth.spacing();
        if (!(ub >= 0 && uc >= 0 && ub <= depth.dim(b) - 1 && uc <= depth.dim(c) - 1)) return 0;
        const int ib = std::min(int(ub), depth.dim(b) - 2), ic = std::min(int(uc), depth.dim(c) - 2);
        const float fb = float(ub - ib), fc = float(uc - ic);
        int n[3];
        n[a] = target;
        const auto at = [&](int db, int dc) {
            n[b] = ib + db;
            n[c] = ic + dc;
            return depth.at(n[0], n[1], n[2]);
        };
        return (at(0, 0) * (1 - fb) + at(1, 0) * fb) * (1 - fc) + (at(0, 1) * (1 - fb) + at(1, 1) * fb) * fc;
    }

    template <typename F>
    void forEachNode(int nx, int ny, int nz, F&& f) {
        context_.run([&] {
            tbb::parallel_for(tbb::blocked_range<int>(0, ny * nz), [&](const tbb::blocked_range<int>& rows) {
                DensitySampler density(grids_);
                for (int row = rows.begin(); row != rows.end(); ++row) {
                    if (progress_.cancelled()) return;
                    for (int i = 0; i < nx; ++i) f(density, i, row % ny, row / ny);
                    progress_.advance(uint64_t(nx));
                }
            });
        });
    }

    const Context& context_;
    const Scene& scene_;
    const LightCacheSettings& settings_;
    Progress& progress_;
    const VolumeGrids& grids_;
    IndexMap map_;
    DensityMapping mapping_;
};

std::string megabytes(double bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f MB", bytes / 1e6);
    return text;
}

}  // namespace

int environmentDirections(const Scene& scene, const EnvironmentLight& sky, const LightCacheSettings& settings) {
    if (settings.environmentSamples > 0) return settings.environmentSamples;
    // Each light's unshadowed fluence over the volume, the mean at its box's centre and corners:
    // a sky's ∫L dω, a distant light's irradiance, a point light's intensity / d² (which the
    // corners keep finite for a light inside the volume).
    const Vec3 lo = scene.volume->boundsMin(), hi = scene.volume->boundsMax();
    std::vector<Vec3> points{(lo + hi) * 0.5};
    for (int corner = 0; corner < 8; ++corner)
        points.push_back({corner & 1 ? hi.x : lo.x, corner & 2 ? hi.y : lo.y, corner & 4 ? hi.z : lo.z});
    double total = 0;
    for (const auto& light : scene.lights) {
        if (const auto* environment = dynamic_cast<const EnvironmentLight*>(light.get())) {
            total += environment->integral().luminance();
            continue;
        }
        for (const Vec3& x : points) total += light->sample(x, 0.5f, 0.5f).value.luminance() / double(points.size());
    }
    double share = sky.integral().luminance() / total;
    if (!(share >= 0 && share <= 1)) share = std::isinf(total) ? 0.0 : 1.0;  // a light at a corner; no light
    const double directions = kEnvironmentDirectionsMax * std::pow(share, 1.0 / kEnvironmentQuadratureOrder);
    return std::clamp(int(std::lround(directions)), kEnvironmentDirectionsMin, kEnvironmentDirectionsMax);
}

std::shared_ptr<const LightCaches> LightCaches::build(const Context& context, const Scene& scene,
                                                      const LightCacheSettings& settings) {
    const auto start = std::chrono::steady_clock::now();
    auto out = std::shared_ptr<LightCaches>(new LightCaches());
    const VolumeGrids& grids = scene.volume->grids();
    if (scene.volume->empty() || !grids.densityMask) return out;

    // Plan: one lattice per light, sized before anything is allocated.
    const LatticeShape shadowShape = shapeOver(*grids.density, settings.resolution);
    const LatticeShape environmentShape = shapeOver(*grids.density, settings.environmentResolution);
    double bytes = 0, work = 0;
    bool needsShadowMask = false, needsEnvironmentMask = false, needsCounts = false;
    for (const auto& light : scene.lights) {
        if (dynamic_cast<const EnvironmentLight*>(light.get())) {
            bytes += double(environmentShape.nodes()) * sizeof(Rgb);
            work += double(environmentShape.nodes());
            needsEnvironmentMask = true;
        } else {
            bytes += double(shadowShape.nodes()) * sizeof(float);
            work += double(shadowShape.nodes());
            needsShadowMask = true;
            needsCounts = needsCounts || dynamic_cast<const DistantLight*>(light.get()) != nullptr;
        }
    }
    if (needsShadowMask) bytes += double(shadowShape.nodes());
    if (needsCounts) bytes += double(shadowShape.nodes()) * sizeof(uint32_t);  // about, while building
    // While building: the near mask, its counts and one direction's depths.
    if (needsEnvironmentMask) bytes += double(environmentShape.nodes()) * (1 + sizeof(uint32_t) + sizeof(float));
    context.checkMemory(bytes, "the light caches (" + std::to_string(scene.lights.size()) + " lights, " +
                                   megabytes(bytes) + "; shadow_cache = off, a render and bake parameter, works without them)");

    Progress progress(context, "light cache", uint64_t(work));
    Builder builder(context, scene, settings, progress);
    std::vector<uint8_t> shadowNear, environmentNear;
    if (needsShadowMask) shadowNear = nodesNearDensity(*grids.densityMask, shadowShape);
    if (needsEnvironmentMask) environmentNear = nodesNearDensity(*grids.densityMask, environmentShape);
    std::unique_ptr<NearNodeCounts> shadowCounts, environmentCounts;
    if (needsCounts) shadowCounts = std::make_unique<NearNodeCounts>(shadowNear, shadowShape);
    if (needsEnvironmentMask) environmentCounts = std::make_unique<NearNodeCounts>(environmentNear, environmentShape);
    std::string skyDirections;  // for the log line: what auto chose
    for (const auto& light : scene.lights) {
        auto cache = std::make_unique<LightCache>();
        if (const auto* sky = dynamic_cast<const EnvironmentLight*>(light.get())) {
            const int directions = environmentDirections(scene, *sky, settings);
            skyDirections += (skyDirections.empty() ? "" : ", ") + std::to_string(directions);
            cache->kind = LightCache::Kind::Environment;
            cache->incident = Lattice<Rgb>(environmentShape.lo, environmentShape.spacing, environmentShape.dims);
            builder.gatherEnvironment(cache->incident, *sky, directions, environmentNear, *environmentCounts);
            out->bytes_ += cache->incident.bytes();
        } else {
            cache->depth = Lattice<float>(shadowShape.lo, shadowShape.spacing, shadowShape.dims);
            if (dynamic_cast<const DistantLight*>(light.get()))
                builder.sweepDistant(cache->depth, light->sample({0, 0, 0}, 0, 0).toLight, *shadowCounts);
            else
                builder.marchPoint(cache->depth, *light, shadowNear);
            out->bytes_ += cache->depth.bytes();
        }
        progress.throwIfCancelled();
        out->caches_.push_back(std::move(cache));
    }
    out->seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    char text[200];
    std::snprintf(text, sizeof text, "light caches: %zu lights%s%s%s, %s, built in %.3f s", scene.lights.size(),
                  skyDirections.empty() ? "" : " (sky directions ", skyDirections.c_str(), skyDirections.empty() ? "" : ")",
                  megabytes(double(out->bytes_)).c_str(), out->seconds_);
    context.log(LogLevel::Info, text);
    return out;
}

LightCaches::Shape LightCaches::shapeOf(const Scene& scene, const LightCacheSettings& settings, size_t index) {
    const bool environment = dynamic_cast<const EnvironmentLight*>(scene.lights.at(index).get()) != nullptr;
    const LatticeShape lattice = shapeOver(*scene.volume->grids().density,
                                           environment ? settings.environmentResolution : settings.resolution);
    Shape shape{environment ? LightCache::Kind::Environment : LightCache::Kind::Depth, {}, lattice.spacing, {}};
    for (int a = 0; a < 3; ++a) {
        shape.lo[a] = lattice.lo[a];
        shape.dims[a] = lattice.dims[a];
    }
    return shape;
}

namespace {
std::string describe(const LightCacheSettings& s) {
    return "shadow_cache_resolution=" + std::to_string(s.resolution) +
           " environment_cache_resolution=" + std::to_string(s.environmentResolution) +
           " environment_cache_samples=" + std::to_string(s.environmentSamples);
}
}  // namespace

void LightCacheStore::adopt(const LightCacheSettings& settings, std::shared_ptr<const LightCaches> caches) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (std::find(adopted_.begin(), adopted_.end(), settings) == adopted_.end()) adopted_.push_back(settings);
    kept_.erase(std::remove_if(kept_.begin(), kept_.end(), [&](const auto& kept) { return kept.first == settings; }),
                kept_.end());
    if (kept_.size() >= kKept) kept_.erase(kept_.begin());
    kept_.emplace_back(settings, std::move(caches));
}

std::shared_ptr<const LightCaches> LightCacheStore::get(const Context& context, const Scene& scene,
                                                        const LightCacheSettings& settings) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (size_t i = 0; i < kept_.size(); ++i)
        if (kept_[i].first == settings) {
            std::rotate(kept_.begin() + long(i), kept_.begin() + long(i) + 1, kept_.end());  // now the newest
            return kept_.back().second;
        }
    // Caches read from a file but built with other settings are not these: say so, or a user who
    // keeps a cache file (the command line's render.light_cache) would rebuild on every run.
    for (const LightCacheSettings& read : adopted_)
        context.log(LogLevel::Warning, "light caches read from a file were built with " + describe(read) +
                                           "; these are for " + describe(settings) +
                                           " (0: auto): building them (write the file again to keep them)");
    if (kept_.size() >= kKept) kept_.erase(kept_.begin());  // release the oldest before building others
    kept_.emplace_back(settings, LightCaches::build(context, scene, settings));
    return kept_.back().second;
}

}  // namespace lg
