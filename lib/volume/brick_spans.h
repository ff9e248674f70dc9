// Which 8³ bricks of a traversal mask hold anything, as a dense array over the mask's box, and
// the spans of a ray through them: the runs of consecutive occupied bricks it crosses, the same
// runs OpenVDB's leaf-level VolumeRayIntersector finds (a brick is occupied where the mask has a
// leaf or an active tile), by a flat 3D DDA instead of a hierarchical one through the tree.
// Immutable; one walk per thread.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <openvdb/openvdb.h>

#include "volume/bricks.h"

namespace lg {

class BrickOccupancy {
public:
    // Null for an empty mask, or one whose box holds more than maxBricks bricks (a sparse volume
    // spread over a huge box), where the tree's own intersector is used instead.
    static std::unique_ptr<BrickOccupancy> make(const openvdb::BoolGrid& mask, double maxBricks) {
        const auto& tree = mask.constTree();
        openvdb::CoordBBox box;
        tree.evalLeafBoundingBox(box);
        openvdb::CoordBBox active;
        tree.evalActiveVoxelBoundingBox(active);
        box.expand(active);
        if (box.empty()) return nullptr;
        auto out = std::unique_ptr<BrickOccupancy>(new BrickOccupancy);
        double bricks = 1;
        for (int a = 0; a < 3; ++a) {
            out->lo_[a] = brickOf(box.min()[a]);
            out->dims_[a] = brickOf(box.max()[a]) - out->lo_[a] + 1;
            bricks *= out->dims_[a];
        }
        if (bricks > maxBricks) return nullptr;
        out->cells_.assign(size_t(bricks), 0);
        for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) out->mark(leaf->origin());
        for (auto tile = tree.cbeginValueOn(); tile; ++tile) {  // active tiles above the leaves
            if (tile.isVoxelValue()) continue;
            openvdb::CoordBBox b;
            tile.getBoundingBox(b);
            forEachBrickIn(b, [&](const openvdb::Coord& voxel) { out->mark(voxel); });
        }
        return out;
    }

    // Brick (i, j, k) relative to the box's first brick; inside the box.
    bool occupied(int i, int j, int k) const { return cells_[offset(i, j, k)] != 0; }
    int lo(int axis) const { return lo_[axis]; }
    int dim(int axis) const { return dims_[axis]; }

private:
    BrickOccupancy() = default;
    size_t offset(int i, int j, int k) const { return (size_t(k) * size_t(dims_[1]) + size_t(j)) * size_t(dims_[0]) + size_t(i); }
    void mark(const openvdb::Coord& voxel) {
        int c[3];
        for (int a = 0; a < 3; ++a) {
            c[a] = brickOf(voxel[a]) - lo_[a];
            if (c[a] < 0 || c[a] >= dims_[a]) return;  // a tile reaching beyond the box
        }
        cells_[offset(c[0], c[1], c[2])] = 1;
    }

    int lo_[3] = {0, 0, 0}, dims_[3] = {0, 0, 0};
    std::vector<uint8_t> cells_;
};

// The runs of occupied bricks along one ray o + d t (index space, t in index units). One per thread.
class BrickSpanWalk {
public:
    explicit BrickSpanWalk(const BrickOccupancy& bricks) : bricks_(bricks) {}

    // Starts the ray over t in [tmin, tmax]; false when it misses the box (or is not finite).
    bool start(const openvdb::Vec3d& o, const openvdb::Vec3d& d, double tmin, double tmax) {
        constexpr double kBrick = kBrickVoxels;
        if (!(std::isfinite(o[0]) && std::isfinite(o[1]) && std::isfinite(o[2]) && std::isfinite(d[0]) &&
              std::isfinite(d[1]) && std::isfinite(d[2]) && std::isfinite(tmin) && !std::isnan(tmax)))
            return false;
        double t0 = tmin, t1 = tmax;
        for (int a = 0; a < 3; ++a) {  // clip to the box of bricks
            const double lo = double(bricks_.lo(a)) * kBrick, hi = double(bricks_.lo(a) + bricks_.dim(a)) * kBrick;
            if (d[a] == 0) {
                if (o[a] < lo || o[a] >= hi) return false;
                continue;
            }
            double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
        }
        if (!(t0 < t1)) return false;
        t_ = t0;
        end_ = t1;
        for (int a = 0; a < 3; ++a) {
            const double p = o[a] + d[a] * t0;
            cell_[a] = std::clamp(int(std::floor(p / kBrick)) - bricks_.lo(a), 0, bricks_.dim(a) - 1);
            if (d[a] > 0) {
                step_[a] = 1;
                delta_[a] = kBrick / d[a];
                next_[a] = ((double(bricks_.lo(a) + cell_[a] + 1) * kBrick) - o[a]) / d[a];
            } else if (d[a] < 0) {
                step_[a] = -1;
                delta_[a] = -kBrick / d[a];
                next_[a] = ((double(bricks_.lo(a) + cell_[a]) * kBrick) - o[a]) / d[a];
            } else {
                step_[a] = 0;
                delta_[a] = next_[a] = std::numeric_limits<double>::infinity();
            }
        }
        done_ = false;
        return true;
    }

    // The next run [t0, t1] of occupied bricks; false when there is none. With `oneBrick`, only
    // the run's next brick: spans may then abut (t0 = the last t1), and a ray that stops early
    // (a free flight's collision, a shadow ray's roulette) does not walk the rest of its run.
    bool next(double& t0, double& t1, bool oneBrick = false) {
        // Skip empty bricks to the start of a run, then walk to its end.
        while (!done_ && !bricks_.occupied(cell_[0], cell_[1], cell_[2])) advance();
        if (done_) return false;
        t0 = t_;
        if (oneBrick) advance();
        else
            while (!done_ && bricks_.occupied(cell_[0], cell_[1], cell_[2])) advance();
        t1 = t_;  // advance() stops at the ray's end
        return true;
    }

private:
    // Moves to the next brick along the ray (done past the box or the ray's end).
    void advance() {
        const int a = next_[0] < next_[1] ? (next_[0] < next_[2] ? 0 : 2) : (next_[1] < next_[2] ? 1 : 2);
        t_ = next_[a];
        if (t_ >= end_) {
            t_ = end_;
            done_ = true;
            return;
        }
        cell_[a] += step_[a];
        if (cell_[a] < 0 || cell_[a] >= bricks_.dim(a)) {
            done_ = true;
            return;
        }
        next_[a] += delta_[a];
    }

    const BrickOccupancy& bricks_;
    int cell_[3] = {0, 0, 0}, step_[3] = {0, 0, 0};
    double next_[3] = {0, 0, 0}, delta_[3] = {0, 0, 0};
    double t_ = 0, end_ = 0;
    bool done_ = true;
};

}  // namespace lg
