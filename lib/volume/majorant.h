// A coarse bound of a density grid for adaptive ray marching: per 8³ leaf brick, the largest
// raw value of that brick and its 26 neighbours, so it bounds the trilinear density anywhere
// within 7 voxels of a point in the brick. Dense over the active bricks' box; immutable.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <openvdb/openvdb.h>

#include "volume/bricks.h"

namespace lg {

class BrickMajorant {
public:
    static constexpr int kBrick = kBrickVoxels;
    // The reach (voxels) from a point within which the bound holds.
    static constexpr double kReach = kBrick - 1;
    static constexpr double kMaxBricks = 16e6;  // 64 MB

    explicit BrickMajorant(const openvdb::FloatGrid& grid) {
        const openvdb::CoordBBox box = grid.evalActiveVoxelBoundingBox();
        if (box.empty()) return;
        double bricks = 1;
        for (int a = 0; a < 3; ++a) {
            lo_[a] = brickOf(box.min()[a]) - 1;  // one brick of margin: the dilation's reach
            dims_[a] = brickOf(box.max()[a]) + 1 - lo_[a] + 1;
            bricks *= dims_[a];
        }
        if (bricks > kMaxBricks) {  // a sparse volume spread over a huge box: no bound (fixed steps)
            dims_[0] = dims_[1] = dims_[2] = 0;
            return;
        }
        std::vector<float> own(size(), 0.0f);
        const auto raise = [&](const openvdb::Coord& voxel, float value) {
            float& m = own[offset(brickOf(voxel.x()) - lo_[0], brickOf(voxel.y()) - lo_[1], brickOf(voxel.z()) - lo_[2])];
            m = std::max(m, value);
        };
        for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
            float m = 0;
            for (auto v = leaf->cbeginValueOn(); v; ++v) m = std::max(m, *v);
            raise(leaf->origin(), m);
        }
        for (auto tile = grid.cbeginValueOn(); tile; ++tile) {
            if (tile.isVoxelValue()) continue;
            openvdb::CoordBBox b;
            tile.getBoundingBox(b);
            forEachBrickIn(b, [&](const openvdb::Coord& voxel) { raise(voxel, *tile); });
        }
        // The 3x3x3 maximum filter, one axis at a time.
        values_ = std::move(own);
        for (int axis = 0; axis < 3; ++axis) {
            std::vector<float> from = values_;
            for (int k = 0; k < dims_[2]; ++k)
                for (int j = 0; j < dims_[1]; ++j)
                    for (int i = 0; i < dims_[0]; ++i) {
                        int c[3] = {i, j, k};
                        float m = from[offset(i, j, k)];
                        for (int d = -1; d <= 1; d += 2) {
                            int n[3] = {c[0], c[1], c[2]};
                            n[axis] += d;
                            if (n[axis] >= 0 && n[axis] < dims_[axis]) m = std::max(m, from[offset(n[0], n[1], n[2])]);
                        }
                        values_[offset(i, j, k)] = m;
                    }
        }
    }

    bool empty() const { return values_.empty(); }

    // The bound at an index-space position (0 outside the active bricks' box and its margin).
    float at(const openvdb::Vec3d& index) const {
        int c[3];
        for (int a = 0; a < 3; ++a) {
            if (!(std::fabs(index[a]) < 1e9)) return 0;
            c[a] = brickOf(int(std::floor(index[a]))) - lo_[a];
            if (c[a] < 0 || c[a] >= dims_[a]) return 0;
        }
        return values_[offset(c[0], c[1], c[2])];
    }

    size_t bytes() const { return values_.size() * sizeof(float); }

private:
    size_t size() const { return size_t(dims_[0]) * size_t(dims_[1]) * size_t(dims_[2]); }
    size_t offset(int i, int j, int k) const { return (size_t(k) * size_t(dims_[1]) + size_t(j)) * size_t(dims_[0]) + size_t(i); }

    int lo_[3] = {0, 0, 0}, dims_[3] = {0, 0, 0};
    std::vector<float> values_;
};

}  // namespace lg
