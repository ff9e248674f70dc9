// The 8³ voxel bricks the trees' leaves cover, shared by the per-brick structures over a grid
// (BrickMajorant, BrickOccupancy).
#pragma once

#include <openvdb/openvdb.h>

namespace lg {

constexpr int kBrickVoxels = 8;  // voxels per brick edge

// The brick holding voxel coordinate v along one axis (floor division).
inline int brickOf(int v) { return v >= 0 ? v / kBrickVoxels : -((-v + kBrickVoxels - 1) / kBrickVoxels); }

// f(origin) for a voxel of each brick a tile's box covers (boxes of tiles are brick-aligned).
template <typename F>
void forEachBrickIn(const openvdb::CoordBBox& b, F&& f) {
    for (int z = b.min().z(); z <= b.max().z(); z += kBrickVoxels)
        for (int y = b.min().y(); y <= b.max().y(); y += kBrickVoxels)
            for (int x = b.min().x(); x <= b.max().x(); x += kBrickVoxels) f(openvdb::Coord(x, y, z));
}

}  // namespace lg
