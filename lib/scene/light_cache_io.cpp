// The light caches on disk (LightCaches::write / read, light_cache.h): so that the processes of
// a render farm, or the renders of a shot that change only the camera, build them once.
#include <chrono>
#include <cmath>
#include <cstdio>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>

#include "core/context.h"
#include "core/error.h"
#include "core/hash.h"
#include "lightgraph.h"
#include "scene/light_cache.h"
#include "scene/scene.h"
#include "volume/vdb_access.h"
#include "volume/vdb_layout.h"

namespace lg {

namespace {

// 2: environment caches swept direction by direction on the finer lattice (356f8b4). Format 1's
// environment caches came from a coarser gather, up to 3% bright in thin smoke under a sky, and
// are refused; its distant and point caches are the same as today's and still read.
constexpr int kFormatVersion = 2;
constexpr int kFirstSweptEnvironmentFormat = 2;
constexpr const char* kFormatKey = "lightgraph_light_cache_format";

std::string gridName(size_t light) { return "light_cache_" + std::to_string(light); }

std::string hex(uint64_t v) {
    char text[20];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
    return text;
}

// How many caches build() makes for the scene: none over an empty volume, else one per light.
size_t expectedCaches(const Scene& scene) {
    return scene.volume->empty() || !scene.volume->grids().densityMask ? 0 : scene.lights.size();
}

// The lattice's layout, x fastest, as OpenVDB's Dense calls it.
template <typename T>
using DenseXyz = openvdb::tools::Dense<T, openvdb::tools::LayoutXYZ>;

openvdb::CoordBBox nodeBox(const int dims[3]) {
    return openvdb::CoordBBox(openvdb::Coord(0, 0, 0), openvdb::Coord(dims[0] - 1, dims[1] - 1, dims[2] - 1));
}

// The most nodes a grid with values only on the lattice's nodes holds.
VdbLayout::Nodes nodesOnLattice(const int dims[3]) {
    const int64_t lo[3] = {0, 0, 0}, hi[3] = {dims[0] - 1, dims[1] - 1, dims[2] - 1};
    return VdbLayout::covering(lo, hi);
}

template <typename GridT, typename T>
typename GridT::Ptr toGrid(const Lattice<T>& lattice, const T* values) {
    const int dims[3] = {lattice.dim(0), lattice.dim(1), lattice.dim(2)};
    // Dense takes a mutable pointer; copyFromDense only reads it.
    DenseXyz<typename GridT::ValueType> dense(nodeBox(dims), const_cast<typename GridT::ValueType*>(
                                                                 reinterpret_cast<const typename GridT::ValueType*>(values)));
    auto grid = GridT::create();
    openvdb::tools::copyFromDense(dense, grid->tree(), typename GridT::ValueType(0));
    // Node (i, j, k) sits at density index position lo + spacing (i, j, k).
    auto transform = openvdb::math::Transform::createLinearTransform(lattice.spacing());
    transform->postTranslate(openvdb::Vec3d(lattice.lo(0), lattice.lo(1), lattice.lo(2)));
    grid->setTransform(transform);
    return grid;
}

}  // namespace

LightCacheKey LightCacheKey::of(const Scene& scene) {
    LightCacheKey key;
    const openvdb::FloatGrid& density = *scene.volume->grids().density;
    Hasher volume;
    volume.add(density.background()).add(density.transform().baseMap()->getAffineMap()->getMat4());
    for (auto leaf = density.tree().cbeginLeaf(); leaf; ++leaf) {
        volume.add(leaf->origin());
        const auto& mask = leaf->getValueMask();
        for (openvdb::Index w = 0; w < mask.WORD_COUNT; ++w) volume.add(mask.template getWord<uint64_t>(w));
        volume.bytes(leaf->buffer().data(), sizeof(float) * leaf->SIZE);
    }
    for (auto tile = density.cbeginValueOn(); tile; ++tile) {
        if (tile.isVoxelValue()) continue;
        openvdb::CoordBBox box;
        tile.getBoundingBox(box);
        volume.add(box.min()).add(box.max()).add(*tile);
    }
    key.volume = volume.value();
    Hasher lights;
    lights.add(scene.lights.size());
    for (const auto& light : scene.lights) light->fingerprint(lights);
    key.lights = lights.value();
    const Shading& s = scene.shading;
    key.medium = Hasher().add(s.densityScale * s.shadowDensityScale).add(s.densityMax).add(s.extinction).value();
    return key;
}

void LightCaches::write(const std::string& path, const Scene& scene, const LightCacheSettings& settings) const {
    openvdb::initialize();
    const LightCacheKey key = LightCacheKey::of(scene);
    openvdb::GridPtrVec grids;
    for (size_t l = 0; l < caches_.size(); ++l) {
        const LightCache& cache = *caches_[l];
        openvdb::GridBase::Ptr grid;
        if (cache.kind == LightCache::Kind::Environment)
            grid = toGrid<openvdb::Vec3SGrid>(cache.incident, &cache.incident.at(0, 0, 0));
        else
            grid = toGrid<openvdb::FloatGrid>(cache.depth, &cache.depth.at(0, 0, 0));
        grid->setName(gridName(l));
        grid->insertMeta(kFormatKey, openvdb::Int32Metadata(kFormatVersion));
        grids.push_back(grid);
    }
    openvdb::MetaMap meta;
    meta.insertMeta(kFormatKey, openvdb::Int32Metadata(kFormatVersion));
    meta.insertMeta("lightgraph_version", openvdb::StringMetadata(lg_version_string()));
    meta.insertMeta("lightgraph_volume_key", openvdb::StringMetadata(hex(key.volume)));
    meta.insertMeta("lightgraph_lights_key", openvdb::StringMetadata(hex(key.lights)));
    meta.insertMeta("lightgraph_medium_key", openvdb::StringMetadata(hex(key.medium)));
    meta.insertMeta("lightgraph_lights", openvdb::Int32Metadata(int(caches_.size())));
    meta.insertMeta("lightgraph_shadow_cache_resolution", openvdb::Int32Metadata(settings.resolution));
    meta.insertMeta("lightgraph_environment_cache_resolution", openvdb::Int32Metadata(settings.environmentResolution));
    meta.insertMeta("lightgraph_environment_cache_samples", openvdb::Int32Metadata(settings.environmentSamples));
    try {
        openvdb::io::File file(path);
        file.write(grids, meta);
        file.close();
    } catch (const std::exception& e) {
        fail(Status::Io, "cannot write '" + path + "': " + e.what());
    }
}

std::shared_ptr<const LightCaches> LightCaches::read(const Context& context, const Scene& scene,
                                                     const std::string& path, LightCacheSettings& settings) {
    const auto start = std::chrono::steady_clock::now();
    openvdb::initialize();
    const VdbLayout layout = checkVdbLayout(path);  // before OpenVDB parses anything
    openvdb::io::File file(path);
    openvdb::MetaMap::Ptr meta;
    try {
        file.open(false);
        meta = file.getMetadata();
    } catch (const std::exception& e) {
        fail(Status::Format, "'" + path + "' is not a readable OpenVDB file: " + e.what());
    }
    const auto integer = [&](const char* key) {
        const auto m = meta->getMetadata<openvdb::Int32Metadata>(key);
        if (!m) fail(Status::Format, "'" + path + "' is not a LightGraph light-cache file (no '" + key + "')");
        return m->value();
    };
    const auto text = [&](const char* key) {
        const auto m = meta->getMetadata<openvdb::StringMetadata>(key);
        if (!m) fail(Status::Format, "'" + path + "' is not a LightGraph light-cache file (no '" + key + "')");
        return m->value();
    };
    const int format = integer(kFormatKey);
    if (format > kFormatVersion)
        fail(Status::Unsupported, "'" + path + "' is light-cache format " + std::to_string(format) +
                                      ", newer than this library reads (" + std::to_string(kFormatVersion) + ")");
    settings.enabled = true;
    settings.resolution = integer("lightgraph_shadow_cache_resolution");
    settings.environmentResolution = integer("lightgraph_environment_cache_resolution");
    settings.environmentSamples = integer("lightgraph_environment_cache_samples");
    if (settings.resolution < 8 || settings.resolution > 1024 || settings.environmentResolution < 4 ||
        settings.environmentResolution > 256 || settings.environmentSamples < 0)
        fail(Status::Format, "'" + path + "' records cache settings out of their ranges");

    // Built for this scene? Each part named, so a user sees what changed.
    const LightCacheKey key = LightCacheKey::of(scene);
    const auto refuse = [&](const std::string& what) {
        fail(Status::InvalidArgument, "the light caches in '" + path + "' were built for another " + what +
                                          " than this scene's (rebuild them: lg_scene_write_light_caches)");
    };
    if (text("lightgraph_volume_key") != hex(key.volume)) refuse("density grid");
    if (text("lightgraph_lights_key") != hex(key.lights)) refuse("set of lights");
    if (text("lightgraph_medium_key") != hex(key.medium)) refuse("shadow medium (density scale, clamp or extinction)");
    const size_t count = expectedCaches(scene);
    if (integer("lightgraph_lights") != int(count))
        fail(Status::Format, "'" + path + "' holds " + std::to_string(integer("lightgraph_lights")) +
                                 " light caches; the scene needs " + std::to_string(count));

    double bytes = 0;
    std::vector<Shape> shapes;
    for (size_t l = 0; l < count; ++l) {
        shapes.push_back(shapeOf(scene, settings, l));
        if (shapes.back().kind == LightCache::Kind::Environment && format < kFirstSweptEnvironmentFormat)
            fail(Status::Unsupported, "'" + path + "' holds an environment light cache of light-cache format " +
                                          std::to_string(format) + ", from an earlier, coarser sky gather (rebuild "
                                          "it: lg_scene_write_light_caches)");
        bytes += double(shapes.back().nodes()) *
                 (shapes.back().kind == LightCache::Kind::Environment ? sizeof(Rgb) : sizeof(float));
    }
    context.checkMemory(bytes, "the light caches of '" + path + "'");

    auto out = std::shared_ptr<LightCaches>(new LightCaches());
    for (size_t l = 0; l < count; ++l) {
        const std::string name = gridName(l), where = "grid '" + name + "' of '" + path + "'";
        const Shape& shape = shapes[l];
        const bool environment = shape.kind == LightCache::Kind::Environment;
        openvdb::GridBase::Ptr base;
        try {
            if (!file.hasGrid(name)) fail(Status::Format, "'" + path + "' has no grid '" + name + "'");
            if (!layout.checked(name)) fail(Status::Format, where + " is not a grid LightGraph can check");
            // Refused before it is read: more nodes than any grid on this lattice holds.
            const VdbLayout::Nodes most = nodesOnLattice(shape.dims), held = layout.nodes.at(name);
            if (held.leaves > most.leaves || held.internal > most.internal)
                fail(Status::Format, where + " holds " + std::to_string(held.leaves) + " leaf and " +
                                         std::to_string(held.internal) + " internal nodes, more than a grid on its " +
                                         std::to_string(shape.dims[0]) + "x" + std::to_string(shape.dims[1]) + "x" +
                                         std::to_string(shape.dims[2]) + " lattice can (" + std::to_string(most.leaves) +
                                         " and " + std::to_string(most.internal) + ")");
            base = file.readGrid(name);
        } catch (const Error&) {
            throw;
        } catch (const std::exception& e) {  // corrupt files also surface as bad_alloc or I/O errors
            fail(Status::Format, "'" + path + "' is not a readable OpenVDB file: " + e.what());
        }
        // The lattice must be the one this scene's caches have: same nodes, same place.
        const openvdb::CoordBBox box = base->evalActiveVoxelBoundingBox();
        const openvdb::CoordBBox nodes = nodeBox(shape.dims);
        if (!base->empty() && !nodes.isInside(box)) fail(Status::Format, where + " has values outside its lattice");
        const openvdb::Vec3d origin = base->transform().indexToWorld(openvdb::Vec3d(0, 0, 0));
        const openvdb::Vec3d step = base->transform().indexToWorld(openvdb::Vec3d(1, 1, 1)) - origin;
        for (int a = 0; a < 3; ++a)
            if (std::fabs(origin[a] - shape.lo[a]) > 1e-9 * (1 + std::fabs(shape.lo[a])) ||
                std::fabs(step[a] - shape.spacing) > 1e-9 * shape.spacing)
                fail(Status::Format, where + " is not on the lattice of this scene's caches");
        auto cache = std::make_unique<LightCache>();
        cache->kind = shape.kind;
        if (environment) {
            const auto grid = openvdb::gridPtrCast<openvdb::Vec3SGrid>(base);
            if (!grid) fail(Status::Format, where + " is a " + base->valueType() + " grid; an environment cache is vec3s");
            cache->incident = Lattice<Rgb>(shape.lo, shape.spacing, shape.dims);
            DenseXyz<openvdb::Vec3s> dense(nodes, reinterpret_cast<openvdb::Vec3s*>(&cache->incident.at(0, 0, 0)));
            openvdb::tools::copyToDense(*grid, dense);
            for (size_t i = 0; i < shape.nodes(); ++i) {
                const openvdb::Vec3s v = dense.data()[i];
                if (!(v.x() >= 0 && v.y() >= 0 && v.z() >= 0 && std::isfinite(v.x() + v.y() + v.z())))
                    fail(Status::Format, where + " has a negative or non-finite value");
            }
            out->bytes_ += cache->incident.bytes();
        } else {
            const auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
            if (!grid) fail(Status::Format, where + " is a " + base->valueType() + " grid; a shadow cache is float");
            cache->depth = Lattice<float>(shape.lo, shape.spacing, shape.dims);
            DenseXyz<float> dense(nodes, &cache->depth.at(0, 0, 0));
            openvdb::tools::copyToDense(*grid, dense);
            for (size_t i = 0; i < shape.nodes(); ++i)
                if (!(dense.data()[i] >= 0 && std::isfinite(dense.data()[i])))
                    fail(Status::Format, where + " has a negative or non-finite depth");
            out->bytes_ += cache->depth.bytes();
        }
        out->caches_.push_back(std::move(cache));
    }
    file.close();
    out->seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    char line[200];
    std::snprintf(line, sizeof line, "light caches: %zu lights read from '%s' in %.3f s", count, path.c_str(),
                  out->seconds_);
    context.log(LogLevel::Info, line);
    return out;
}

}  // namespace lg
