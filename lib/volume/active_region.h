// Uniform sampling of the union of a grid's active voxel cells, shared by create-graph
// (candidate points) and the bake's path-traced probes. Include only where OpenVDB is already
// included; immutable after construction, so one instance serves every thread.
#pragma once

#include <algorithm>
#include <vector>

#include <openvdb/openvdb.h>

#include "core/rng.h"

namespace lg {

// Uniform positions in the active voxels of a density grid (graph darts, bake probes). Picks a leaf
// brick (or an active tile) in proportion to its active voxels from a short cumulative table,
// then one of the brick's active voxels from its value mask, so a draw touches one brick in
// memory, the one its density lookup reads next.
template <typename GridT>
class BasicActiveRegion {
public:
    using Leaf = typename GridT::TreeType::LeafNodeType;
    explicit BasicActiveRegion(const GridT& grid) {
        for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
            const openvdb::Index count = leaf->getValueMask().countOn();
            if (count == 0) continue;
            Block block;
            block.leaf = &*leaf;
            add(block, double(count));
        }
        for (auto it = grid.cbeginValueOn(); it; ++it) {
            if (it.isVoxelValue()) continue;
            Block block;
            it.getBoundingBox(block.tile);
            add(block, double(block.tile.volume()));
        }
        static_assert(Leaf::NUM_VALUES == 512, "8^3 leaves");
    }
    bool empty() const { return blocks_.empty(); }
    // The number of active voxels (tiles counted by their voxels).
    double voxels() const { return total_; }
    // A uniform index-space position in the union of the active voxels' cells.
    openvdb::Vec3d draw(RandomStream& rng) const {
        const double u = rng.uniformDouble() * total_;
        const size_t k = std::min(size_t(std::upper_bound(cumulative_.begin(), cumulative_.end(), u) - cumulative_.begin()),
                                  blocks_.size() - 1);
        const Block& b = blocks_[k];
        openvdb::Coord voxel;
        if (b.leaf) {
            const double before = k > 0 ? cumulative_[k - 1] : 0.0;
            const auto count = openvdb::Index(cumulative_[k] - before);
            voxel = b.leaf->offsetToGlobalCoord(nthActive(*b.leaf, std::min(openvdb::Index(u - before), count - 1)));
        } else {
            const openvdb::Coord d = b.tile.dim();
            voxel = b.tile.min() + openvdb::Coord(int(rng.uniform() * d.x()), int(rng.uniform() * d.y()),
                                                  int(rng.uniform() * d.z()));
        }
        return {voxel.x() - 0.5 + double(rng.uniform()), voxel.y() - 0.5 + double(rng.uniform()),
                voxel.z() - 0.5 + double(rng.uniform())};
    }

private:
    struct Block {
        const Leaf* leaf = nullptr;  // or an active tile:
        openvdb::CoordBBox tile;
    };
    void add(const Block& block, double count) {
        blocks_.push_back(block);
        total_ += count;
        cumulative_.push_back(total_);
    }
    // Offset of the n-th (0-based) active voxel of a leaf.
    static openvdb::Index nthActive(const Leaf& leaf, openvdb::Index n) {
        const auto& mask = leaf.getValueMask();
        for (openvdb::Index w = 0; w < mask.WORD_COUNT; ++w) {
            uint64_t word = mask.template getWord<uint64_t>(w);
            const auto ones = openvdb::Index(__builtin_popcountll(word));
            if (n >= ones) {
                n -= ones;
                continue;
            }
            for (; n > 0; --n) word &= word - 1;  // drop the lowest set bits
            return w * 64 + openvdb::Index(__builtin_ctzll(word));
        }
        return 0;  // unreachable: n < the leaf's active count
    }

    std::vector<Block> blocks_;
    std::vector<double> cumulative_;
    double total_ = 0;
};

using ActiveRegion = BasicActiveRegion<openvdb::FloatGrid>;
using MaskRegion = BasicActiveRegion<openvdb::BoolGrid>;

}  // namespace lg
