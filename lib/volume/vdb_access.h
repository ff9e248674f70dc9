// OpenVDB-level access to a Volume for the code that marches rays: the grids, the dilated
// traversal masks, a per-thread span iterator (a DDA over the masks' 8³ bricks) and per-thread
// trilinear samplers. Include only where rays are marched: it pulls in OpenVDB.
#pragma once

#include <memory>
#include <mutex>
#include <vector>

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/RayIntersector.h>

#include "core/math.h"
#include "volume/brick_spans.h"
#include "volume/majorant.h"
#include "volume/volume.h"

namespace lg {

// Spans are produced at leaf-brick level (8^3 voxels).
using SpanIntersector = openvdb::tools::VolumeRayIntersector<openvdb::BoolGrid, 0>;

// A traversal mask's spans: its bricks' occupancy where its box is small enough (the flat walk
// of brick_spans.h), else OpenVDB's intersector over the tree; the same runs either way.
struct MaskSpans {
    static constexpr double kMaxBricks = 16e6;  // 16 MB
    std::unique_ptr<BrickOccupancy> bricks;
    std::unique_ptr<SpanIntersector> tree;  // null when `bricks` serves
};

class DenseFloatGrid;

struct VolumeGrids {
    openvdb::FloatGrid::Ptr density;       // never null
    openvdb::FloatGrid::Ptr emission;      // null when the volume has no emission
    bool emissionSharesIndexSpace = false;  // same transform as density: reuse index positions
    // Where density can be non-zero under trilinear filtering (its topology dilated by one
    // voxel in all 26 directions), and the same joined with the emission grid's. Null if empty.
    openvdb::BoolGrid::Ptr densityMask, renderMask;
    std::unique_ptr<MaskSpans> densitySpans, renderSpans;  // walked per thread (SpanWalker)
    std::unique_ptr<BrickMajorant> majorant;  // bound of the raw density for adaptive steps; may be empty

    // The density as a dense array (DenseFloatGrid), made on first use: read by every ray
    // (DensitySampler) and by hosts' lookups at points in no particular order, where each point
    // would walk the tree; null when its box holds more than kMaxDenseDensityVoxels, where both
    // read the tree. On the demo cloud (128^3) it took the whole frame 0.87x (docs/benchmarks.md).
    static constexpr double kMaxDenseDensityVoxels = 4 << 20;  // 16 MB of floats
    const DenseFloatGrid* denseDensity() const;

private:
    mutable std::once_flag denseOnce_;
    mutable std::unique_ptr<DenseFloatGrid> dense_;
};

// Walks one ray through the spans of a mask. World distance t maps to the index position
// indexOrigin + indexPerWorld * t of the density grid. One instance per thread.
class SpanWalker {
public:
    // `brickByBrick`: spans of one brick at a time where the mask has its bricks' occupancy (else
    // whole runs), for rays that often stop early; their spans may abut, so a caller must not
    // take a sample at a span's end twice.
    explicit SpanWalker(const MaskSpans* spans, bool brickByBrick = false);

    // Starts a ray (unit world direction) over world distances [tmin, tmax]. Returns false
    // when the ray misses the mask's bounding box or the mask is empty.
    bool start(const openvdb::Vec3d& indexOrigin, const openvdb::Vec3d& indexPerWorld,
               double worldPerIndex, double tmin, double tmax);
    // The next span [t0, t1] of world distance in which values may be non-zero.
    bool next(double& t0, double& t1);

private:
    std::unique_ptr<BrickSpanWalk> bricks_;
    bool brickByBrick_ = false;
    std::unique_ptr<SpanIntersector> intersector_;  // a shallow copy of the tree's, without bricks
    double worldPerIndex_ = 1;
};

// Trilinear lookups in one grid (float or vec3) by index position. One instance per thread.
// The common case, a stencil inside one leaf brick, reads the brick's buffer directly instead
// of making eight accessor lookups; anything else goes through OpenVDB's BoxSampler.
template <typename GridT>
class TrilinearSampler {
public:
    using Value = typename GridT::ValueType;
    using Leaf = typename GridT::TreeType::LeafNodeType;
    explicit TrilinearSampler(const GridT& grid) : accessor_(grid.getConstAccessor()) {}

    // Whether the stencil of the voxel ijk stays inside its leaf brick (the fast path).
    static bool stencilInBrick(const openvdb::Coord& ijk) {
        constexpr int kMask = int(Leaf::DIM) - 1;
        return (ijk.x() & kMask) != kMask && (ijk.y() & kMask) != kMask && (ijk.z() & kMask) != kMask;
    }

    Value sample(const openvdb::Vec3d& u) const {
        const openvdb::Coord ijk = openvdb::Coord::floor(u);
        return sampleFound(stencilInBrick(ijk) ? accessor_.probeConstLeaf(ijk) : nullptr, ijk, u);
    }
    // The same with the brick already found (prefetch below), ijk = floor(u).
    Value sampleFound(const Leaf* leaf, const openvdb::Coord& ijk, const openvdb::Vec3d& u) const {
        return stencilInBrick(ijk) ? sampleBrick(leaf, ijk, u) : openvdb::tools::BoxSampler::sample(accessor_, u);
    }

    // The same value for a stencil inside one brick, given that brick (null where there is none:
    // the stencil then lies in a tile or the background, of one value).
    Value sampleBrick(const Leaf* leaf, const openvdb::Coord& ijk, const openvdb::Vec3d& u) const {
        if (!leaf) return accessor_.getValue(ijk);
        constexpr size_t dx = 1u << (2 * Leaf::LOG2DIM), dy = 1u << Leaf::LOG2DIM, dz = 1;
        return lerpStencil(leaf->buffer().data() + Leaf::coordToOffset(ijk), dx, dy, dz, ijk, u);
    }

    // The in-brick arithmetic, on the stencil whose first value is v[0] (strides in values), in
    // float: shared by every sampler that must give these values bit for bit (DenseFloatGrid).
    static Value lerpStencil(const Value* v, size_t dx, size_t dy, size_t dz, const openvdb::Coord& ijk,
                             const openvdb::Vec3d& u) {
        const float fx = float(u.x() - ijk.x()), fy = float(u.y() - ijk.y()), fz = float(u.z() - ijk.z());
        const auto lerp = [](const Value& a, const Value& b, float t) { return a + (b - a) * t; };
        const Value c00 = lerp(v[0], v[dz], fz), c01 = lerp(v[dy], v[dy + dz], fz);
        const Value c10 = lerp(v[dx], v[dx + dz], fz), c11 = lerp(v[dx + dy], v[dx + dy + dz], fz);
        return lerp(lerp(c00, c01, fy), lerp(c10, c11, fy), fx);
    }

    // Starts loading the stencil of u into the cache and returns its brick (null: no brick, or a
    // stencil across bricks), for sampleBrick a little later: a batch of random points finds
    // and prefetches all its bricks first, so their cache misses overlap instead of queueing.
    // The tree is walked without the accessor, whose cache would chain every walk to the last.
    static const Leaf* prefetch(const typename GridT::TreeType& tree, const openvdb::Coord& ijk) {
        if (!stencilInBrick(ijk)) return nullptr;
        const Leaf* leaf = tree.probeConstLeaf(ijk);
        if (leaf) {
            const Value* v = leaf->buffer().data() + Leaf::coordToOffset(ijk);
            constexpr openvdb::Index dx = 1u << (2 * Leaf::LOG2DIM), dy = 1u << Leaf::LOG2DIM;
            __builtin_prefetch(v);
            __builtin_prefetch(v + dy);
            __builtin_prefetch(v + dx);
            __builtin_prefetch(v + dx + dy);
        }
        return leaf;
    }

private:
    typename GridT::ConstAccessor accessor_;
};

using GridSampler = TrilinearSampler<openvdb::FloatGrid>;

// A float grid's values as a dense array over the box of its bricks and active tiles, with a
// voxel of background around it: trilinear lookups by index arithmetic instead of a tree walk,
// and the same values as GridSampler bit for bit (the same brick test picks the same
// arithmetic: a stencil inside one brick lerps in float, one across bricks as BoxSampler does).
class DenseFloatGrid {
public:
    // Null when the box holds more than maxVoxels.
    static std::unique_ptr<DenseFloatGrid> make(const openvdb::FloatGrid& grid, double maxVoxels);

    // The stencil's first value (null: the stencil leaves the box, where all is background),
    // with its four cache lines requested: find the stencils of a batch first, then sample.
    const float* prefetch(const openvdb::Coord& ijk) const {
        const float* v = stencil(ijk);
        if (!v) return nullptr;
        __builtin_prefetch(v);
        __builtin_prefetch(v + nz_);
        __builtin_prefetch(v + dx_);
        __builtin_prefetch(v + dx_ + nz_);
        return v;
    }

    // The same without the prefetches, for points that come along rays (their stencils are
    // mostly in cache already).
    const float* stencil(const openvdb::Coord& ijk) const {
        const int x = ijk.x() - lo_.x(), y = ijk.y() - lo_.y(), z = ijk.z() - lo_.z();
        if (unsigned(x) >= unsigned(nx_ - 1) || unsigned(y) >= unsigned(ny_ - 1) || unsigned(z) >= unsigned(nz_ - 1))
            return nullptr;
        return &values_[(size_t(x) * ny_ + size_t(y)) * nz_ + size_t(z)];
    }

    // The trilinear value at index position u, ijk = floor(u), v = prefetch(ijk) or stencil(ijk).
    float sample(const float* v, const openvdb::Coord& ijk, const openvdb::Vec3d& u) const {
        if (!v) return background_;
        const size_t dy = nz_, dx = dx_, dz = 1;
        if (GridSampler::stencilInBrick(ijk)) return GridSampler::lerpStencil(v, dx, dy, dz, ijk, u);
        float data[2][2][2];  // BoxSampler's, weights in double
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                for (int k = 0; k < 2; ++k) data[i][j][k] = v[i * dx + j * dy + k * dz];
        return openvdb::tools::BoxSampler::trilinearInterpolation(data, u - openvdb::Vec3d(ijk.x(), ijk.y(), ijk.z()));
    }

    size_t bytes() const { return values_.size() * sizeof(float); }

private:
    openvdb::Coord lo_;
    size_t nx_ = 0, ny_ = 0, nz_ = 0, dx_ = 0;  // z fastest, as in a brick
    float background_ = 0;
    std::vector<float> values_;
};

// Trilinear lookups of a volume's density by index position, for its rays (shadow rays, walks,
// camera rays, the light caches' marches): from the dense copy where the volume has one
// (VolumeGrids::denseDensity), else the tree, with the same values bit for bit. The dense copy
// reads eight values of one array where a third of the tree's stencils straddle two bricks and
// take eight accessor lookups. One instance per thread.
class DensitySampler {
public:
    explicit DensitySampler(const VolumeGrids& grids) : tree_(*grids.density), dense_(grids.denseDensity()) {}
    float sample(const openvdb::Vec3d& u) const {
        if (!dense_) return tree_.sample(u);
        const openvdb::Coord ijk = openvdb::Coord::floor(u);
        return dense_->sample(dense_->stencil(ijk), ijk, u);
    }

private:
    GridSampler tree_;
    const DenseFloatGrid* dense_;  // null: the tree
};

}  // namespace lg
