// DenseFloatGrid (volume/vdb_access.h): a float grid copied into a dense array, and a volume's
// dense density, made once.
#include "volume/vdb_access.h"

namespace lg {

std::unique_ptr<DenseFloatGrid> DenseFloatGrid::make(const openvdb::FloatGrid& grid, double maxVoxels) {
    const auto& tree = grid.constTree();
    openvdb::CoordBBox box;
    tree.evalLeafBoundingBox(box);
    box.expand(grid.evalActiveVoxelBoundingBox());  // active tiles
    if (box.empty()) return nullptr;
    box.expand(1);  // a voxel of background all round: every stencil that reaches a value is inside
    const openvdb::Coord size = box.dim();
    if (double(size.x()) * size.y() * size.z() > maxVoxels) return nullptr;
    auto dense = std::make_unique<DenseFloatGrid>();
    dense->lo_ = box.min();
    dense->nx_ = size_t(size.x()), dense->ny_ = size_t(size.y()), dense->nz_ = size_t(size.z());
    dense->dx_ = dense->ny_ * dense->nz_;
    dense->background_ = tree.background();
    dense->values_.assign(dense->nx_ * dense->dx_, dense->background_);
    const auto at = [&](const openvdb::Coord& c) -> float& {
        const openvdb::Coord d = c - dense->lo_;
        return dense->values_[(size_t(d.x()) * dense->ny_ + size_t(d.y())) * dense->nz_ + size_t(d.z())];
    };
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf)  // every voxel of a brick, active or not
        for (auto v = leaf->cbeginValueAll(); v; ++v) at(v.getCoord()) = *v;
    auto tile = tree.cbeginValueAll();  // tiles, above the bricks' voxels copied above
    tile.setMaxDepth(openvdb::FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
    for (; tile; ++tile) {
        if (*tile == dense->background_) continue;
        openvdb::CoordBBox covered = tile.getBoundingBox();
        covered.intersect(box);  // an inactive tile may reach beyond it; what is inside is copied
        for (auto c = covered.begin(); c; ++c) at(*c) = *tile;
    }
    return dense;
}

const DenseFloatGrid* VolumeGrids::denseDensity() const {
    std::call_once(denseOnce_, [this] { dense_ = DenseFloatGrid::make(*density, kMaxDenseDensityVoxels); });
    return dense_.get();
}

}  // namespace lg
