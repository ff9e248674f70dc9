// Volume construction: OpenVDB file loading with validation, dense import, traversal masks,
// and file inspection. Every failure becomes an lg::Error naming the file and grid at fault.
#include "volume/volume.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

#include <openvdb/tools/Dense.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/Prune.h>

#include "core/context.h"
#include "core/error.h"
#include "volume/vdb_access.h"
#include "volume/vdb_layout.h"

namespace lg {

namespace {

void initializeOpenVdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

std::string describeCoord(const openvdb::Coord& c) {
    std::ostringstream out;
    out << "(" << c.x() << ", " << c.y() << ", " << c.z() << ")";
    return out.str();
}

// Refuses grids a ray marcher cannot handle: frustum maps, non-uniform voxels, NaN/Inf values.
void validateGrid(const openvdb::FloatGrid& grid, const std::string& what) {
    const openvdb::math::Transform& xform = grid.transform();
    if (!xform.isLinear())
        fail(Status::Unsupported, what + " has a non-linear (frustum) transform");
    if (!grid.hasUniformVoxels()) {
        const openvdb::Vec3d v = grid.voxelSize();
        std::ostringstream out;
        out << what << " has non-uniform voxels (" << v.x() << " x " << v.y() << " x " << v.z()
            << "); only uniform voxels are supported";
        fail(Status::Unsupported, out.str());
    }
    const double h = grid.voxelSize().x();
    if (!(h > 0) || !std::isfinite(h))
        fail(Status::Unsupported, what + " has a degenerate voxel size");
    for (auto it = grid.cbeginValueAll(); it; ++it) {
        if (!std::isfinite(*it))
            fail(Status::Format, what + " contains a non-finite value (" + std::to_string(*it) +
                                     ") at voxel " + describeCoord(it.getCoord()));
    }
    if (!std::isfinite(grid.background()))
        fail(Status::Format, what + " has a non-finite background value");
}

// Where trilinear lookups can return non-zero: the topology dilated by one voxel in all 26
// directions (a lookup at u reads the voxels floor(u) + {0,1}^3). Active tiles (dense input
// compresses constant blocks into them) are kept and dilated around too.
openvdb::BoolGrid::Ptr filterMask(const openvdb::FloatGrid& grid) {
    auto mask = openvdb::BoolGrid::create(false);
    mask->setTransform(grid.transform().copy());
    mask->tree().topologyUnion(grid.tree());
    openvdb::tools::dilateActiveValues(mask->tree(), 1, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                       openvdb::tools::PRESERVE_TILES);
    return mask;
}

std::unique_ptr<MaskSpans> makeSpans(const openvdb::BoolGrid::Ptr& mask) {
    if (!mask || mask->empty()) return nullptr;
    auto spans = std::make_unique<MaskSpans>();
    spans->bricks = BrickOccupancy::make(*mask, MaskSpans::kMaxBricks);
    if (!spans->bricks) spans->tree = std::make_unique<SpanIntersector>(*mask, /*dilationCount=*/0);
    return spans;
}

// Completes VolumeGrids from its density and emission grids.
std::unique_ptr<VolumeGrids> finishGrids(openvdb::FloatGrid::Ptr density,
                                         openvdb::FloatGrid::Ptr emission) {
    auto grids = std::make_unique<VolumeGrids>();
    grids->density = std::move(density);
    if (emission && emission->activeVoxelCount() > 0) grids->emission = std::move(emission);
    if (grids->density->activeVoxelCount() > 0) grids->densityMask = filterMask(*grids->density);
    if (grids->emission) {
        grids->emissionSharesIndexSpace =
            grids->emission->transform() == grids->density->transform();
        auto joined = filterMask(*grids->emission);
        if (!grids->emissionSharesIndexSpace) {
            // Walk in the density's index space: resample the emission mask's topology there.
            auto resampled = openvdb::BoolGrid::create(false);
            resampled->setTransform(grids->density->transform().copy());
            const auto& from = grids->emission->transform();
            const auto& to = grids->density->transform();
            for (auto it = joined->cbeginValueOn(); it; ++it) {
                const openvdb::Vec3d p = to.worldToIndex(from.indexToWorld(it.getCoord()));
                const openvdb::Coord c = openvdb::Coord::floor(p);
                for (int dz = 0; dz <= 1; ++dz)
                    for (int dy = 0; dy <= 1; ++dy)
                        for (int dx = 0; dx <= 1; ++dx)
                            resampled->tree().setValueOn(c.offsetBy(dx, dy, dz), true);
            }
            joined = resampled;
        }
        if (grids->densityMask) joined->tree().topologyUnion(grids->densityMask->tree());
        grids->renderMask = joined;
    } else {
        grids->renderMask = grids->densityMask;
    }
    grids->densitySpans = makeSpans(grids->densityMask);
    grids->majorant = std::make_unique<BrickMajorant>(*grids->density);
    grids->renderSpans = grids->renderMask == grids->densityMask ? nullptr : makeSpans(grids->renderMask);
    return grids;
}

openvdb::FloatGrid::Ptr asFloatGrid(const openvdb::GridBase::Ptr& base, const std::string& what) {
    auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    if (!grid)
        fail(Status::Unsupported, what + " is a " + base->valueType() +
                                      " grid; a float grid is required");
    return grid;
}

}  // namespace

Volume::Volume(std::unique_ptr<VolumeGrids> grids, std::string description)
    : grids_(std::move(grids)), description_(std::move(description)) {
    const openvdb::FloatGrid& density = *grids_->density;
    voxelSize_ = density.voxelSize().x();
    activeVoxels_ = density.activeVoxelCount();
    hasEmission_ = grids_->emission != nullptr;
    boundsMin_ = {1, 1, 1};
    boundsMax_ = {-1, -1, -1};
    if (activeVoxels_ > 0) {
        const openvdb::CoordBBox box = density.evalActiveVoxelBoundingBox();
        openvdb::Vec3d lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
        for (int corner = 0; corner < 8; ++corner) {
            const openvdb::Vec3d c((corner & 1) ? box.max().x() : box.min().x(),
                                   (corner & 2) ? box.max().y() : box.min().y(),
                                   (corner & 4) ? box.max().z() : box.min().z());
            const openvdb::Vec3d w = density.indexToWorld(c);
            lo = openvdb::math::minComponent(lo, w);
            hi = openvdb::math::maxComponent(hi, w);
        }
        boundsMin_ = {lo.x(), lo.y(), lo.z()};
        boundsMax_ = {hi.x(), hi.y(), hi.z()};
    }
}

Volume::~Volume() = default;

SpanWalker::SpanWalker(const MaskSpans* spans, bool brickByBrick) : brickByBrick_(brickByBrick) {
    if (spans && spans->bricks) bricks_ = std::make_unique<BrickSpanWalk>(*spans->bricks);
    else if (spans && spans->tree) intersector_ = std::make_unique<SpanIntersector>(*spans->tree);
}

bool SpanWalker::start(const openvdb::Vec3d& indexOrigin, const openvdb::Vec3d& indexPerWorld,
                       double worldPerIndex, double tmin, double tmax) {
    worldPerIndex_ = worldPerIndex;
    // Unit index-space direction; index time = world time / worldPerIndex.
    if (bricks_)
        return bricks_->start(indexOrigin, indexPerWorld * worldPerIndex, tmin / worldPerIndex, tmax / worldPerIndex);
    if (!intersector_) return false;
    const openvdb::math::Ray<double> ray(indexOrigin, indexPerWorld * worldPerIndex,
                                         tmin / worldPerIndex, tmax / worldPerIndex);
    return intersector_->setIndexRay(ray);
}

bool SpanWalker::next(double& t0, double& t1) {
    double i0, i1;
    if (bricks_ ? !bricks_->next(i0, i1, brickByBrick_) : !intersector_->march(i0, i1)) return false;
    t0 = i0 * worldPerIndex_;
    t1 = i1 * worldPerIndex_;
    return true;
}

double volumeBytes(double leafVoxels) {
    // A float leaf: 512 values, two 64-byte masks, its origin and buffer header (~2.2 KB, 4.3 B a
    // voxel); the internal nodes' tables and the derived mask and brick tables about a tenth more.
    constexpr double kBytesPerLeafVoxel = (512 * sizeof(float) + 2 * 64 + 48) / 512.0;
    return leafVoxels * kBytesPerLeafVoxel * 1.1;
}

std::shared_ptr<const Volume> openVolume(const std::string& path, const VolumeOpenOptions& options) {
    initializeOpenVdb();
    // Only the grids asked for are read: descriptors and metadata first (names and types), then
    // those grids' trees — not every grid in the file (faster for multi-grid caches, and a
    // corrupt grid we do not use cannot fail the open).
    openvdb::GridBase::Ptr densityBase, emissionBase;
    std::string available;
    const std::string where = " in '" + path + "'";
    // Before OpenVDB parses anything it could overflow on; only the trees we read are walked.
    const VdbLayout layout = checkVdbLayout(path, {options.densityGrid, options.emissionGrid});
    try {
        openvdb::io::File file(path);
        file.open(/*delayLoad=*/false);
        openvdb::GridBase::Ptr densityMeta, emissionMeta;
        const openvdb::GridPtrVecPtr metadata = file.readAllGridMetadata();  // named: *temporary() would dangle
        for (const auto& grid : *metadata) {
            available += (available.empty() ? "" : ", ") + grid->getName();
            if (grid->getName() == options.densityGrid && !densityMeta) densityMeta = grid;
            if (!options.emissionGrid.empty() && grid->getName() == options.emissionGrid && !emissionMeta)
                emissionMeta = grid;
        }
        if (!densityMeta)
            fail(Status::NotFound, "no grid named '" + options.densityGrid + "'" + where +
                                       " (grids: " + (available.empty() ? "none" : available) + ")");
        if (!emissionMeta && options.emissionRequired)
            fail(Status::NotFound, "no emission grid named '" + options.emissionGrid + "'" + where +
                                       " (grids: " + available + ")");
        // Refuse a wrong value type before reading its tree.
        asFloatGrid(densityMeta, "grid '" + options.densityGrid + "'" + where);
        if (emissionMeta) asFloatGrid(emissionMeta, "grid '" + options.emissionGrid + "'" + where);
        for (const std::string& name : {options.densityGrid, emissionMeta ? options.emissionGrid : options.densityGrid})
            if (!layout.checked(name))
                fail(Status::Format, "grid '" + name + "'" + where + " is an instance or shares its name with a grid "
                                     "LightGraph cannot check; re-save it as a plain float grid");
        if (options.context) {
            double leaves = 0;
            for (const std::string& name : {options.densityGrid, emissionMeta ? options.emissionGrid : std::string()}) {
                const auto found = layout.nodes.find(name);
                if (!name.empty() && found != layout.nodes.end()) leaves += double(found->second.leaves);
            }
            options.context->checkMemory(volumeBytes(leaves * 512), "the grids of '" + path + "'");
        }
        densityBase = file.readGrid(options.densityGrid);
        if (emissionMeta) emissionBase = file.readGrid(options.emissionGrid);
        file.close();
    } catch (const Error&) {
        throw;
    } catch (const openvdb::Exception& e) {
        fail(Status::Format, "'" + path + "' is not a readable OpenVDB file: " + e.what());
    } catch (const std::exception& e) {
        fail(Status::Format, "'" + path + "' could not be read as an OpenVDB file: " + e.what());
    }
    auto density = asFloatGrid(densityBase, "grid '" + options.densityGrid + "'" + where);
    validateGrid(*density, "grid '" + options.densityGrid + "'" + where);
    openvdb::FloatGrid::Ptr emission;
    if (emissionBase) {
        emission = asFloatGrid(emissionBase, "grid '" + options.emissionGrid + "'" + where);
        validateGrid(*emission, "grid '" + options.emissionGrid + "'" + where);
    }
    return std::make_shared<Volume>(finishGrids(density, emission), path);
}

namespace {

openvdb::FloatGrid::Ptr gridFromDense(const float* values, int nx, int ny, int nz,
                                      const openvdb::math::Transform::Ptr& xform,
                                      const char* what) {
    const size_t count = size_t(nx) * size_t(ny) * size_t(nz);
    for (size_t n = 0; n < count; ++n)
        if (!std::isfinite(values[n])) {
            const size_t i = n % size_t(nx), j = (n / size_t(nx)) % size_t(ny), k = n / (size_t(nx) * size_t(ny));
            fail(Status::InvalidArgument, std::string(what) + " value at (" + std::to_string(i) +
                                              ", " + std::to_string(j) + ", " + std::to_string(k) +
                                              ") is not finite");
        }
    // Ours is x-fastest; OpenVDB names layouts by the order of the strides from fastest, so
    // this is LayoutXYZ (the test dense_volume_layout_and_bounds pins it down).
    const openvdb::CoordBBox box(openvdb::Coord(0), openvdb::Coord(nx - 1, ny - 1, nz - 1));
    openvdb::tools::Dense<const float, openvdb::tools::LayoutXYZ> dense(box, values);
    auto grid = openvdb::FloatGrid::create(0.0f);
    openvdb::tools::copyFromDense(dense, *grid, /*tolerance=*/0.0f);
    openvdb::tools::pruneInactive(grid->tree());
    grid->setTransform(xform);
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    return grid;
}

}  // namespace

std::shared_ptr<const Volume> createDenseVolume(const float* density, const float* emission,
                                                int nx, int ny, int nz, double voxelSize,
                                                Vec3 origin, std::string description) {
    initializeOpenVdb();
    openvdb::math::Transform::Ptr xform;
    try {
        xform = openvdb::math::Transform::createLinearTransform(voxelSize);
    } catch (const openvdb::ArithmeticError&) {
        fail(Status::InvalidArgument, "voxel size " + std::to_string(voxelSize) +
                                          " is too small for OpenVDB's transforms (use larger world units)");
    }
    xform->postTranslate(openvdb::Vec3d(origin.x, origin.y, origin.z));
    auto densityGrid = gridFromDense(density, nx, ny, nz, xform, "density");
    densityGrid->setName("density");
    openvdb::FloatGrid::Ptr emissionGrid;
    if (emission) {
        emissionGrid = gridFromDense(emission, nx, ny, nz, xform, "emission");
        emissionGrid->setName("temperature");  // the default emission grid name of openVolume
    }
    return std::make_shared<Volume>(finishGrids(densityGrid, emissionGrid), std::move(description));
}

IndexBox indexBox(const Volume& volume) {
    IndexBox box;
    const auto& density = *volume.grids().density;
    const openvdb::CoordBBox active = density.evalActiveVoxelBoundingBox();
    if (!volume.empty() && !active.empty()) {
        for (int a = 0; a < 3; ++a) {
            box.min[a] = active.min()[a];
            box.dims[a] = active.dim()[a];
        }
    }
    // OpenVDB maps row vectors (p' = p * M); ours is the column-vector form, hence transposed.
    const openvdb::Mat4d m = density.transform().baseMap()->getAffineMap()->getMat4();
    for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col) box.indexToWorld[4 * row + col] = m(col, row);
    return box;
}

void copyDense(const Volume& volume, bool emission, const int32_t min[3], const int32_t dims[3], float* out) {
    const VolumeGrids& grids = volume.grids();
    const size_t nx = size_t(dims[0]), ny = size_t(dims[1]), nz = size_t(dims[2]);
    if (emission && !grids.emission) {
        std::fill(out, out + nx * ny * nz, 0.0f);
        return;
    }
    const openvdb::FloatGrid& grid = emission ? *grids.emission : *grids.density;
    const openvdb::CoordBBox box(openvdb::Coord(min[0], min[1], min[2]),
                                 openvdb::Coord(min[0] + dims[0] - 1, min[1] + dims[1] - 1, min[2] + dims[2] - 1));
    if (!emission || grids.emissionSharesIndexSpace) {
        openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(box, out);
        openvdb::tools::copyToDense(grid, dense);
        return;
    }
    // An emission grid on another lattice: trilinear at the density voxel centres.
    const auto& from = grids.density->transform();
    const auto& to = grid.transform();
    auto accessor = grid.getConstAccessor();
    for (size_t k = 0; k < nz; ++k)
        for (size_t j = 0; j < ny; ++j)
            for (size_t i = 0; i < nx; ++i) {
                const openvdb::Vec3d ijk(double(min[0]) + double(i), double(min[1]) + double(j), double(min[2]) + double(k));
                const openvdb::Vec3d u = to.worldToIndex(from.indexToWorld(ijk));
                out[i + nx * (j + ny * k)] = openvdb::tools::BoxSampler::sample(accessor, u);
            }
}

void writeVolume(const Volume& volume, const std::string& path) {
    openvdb::GridPtrVec grids{volume.grids().density};
    if (volume.grids().emission) grids.push_back(volume.grids().emission);
    try {
        openvdb::io::File file(path);
        file.write(grids);
        file.close();
    } catch (const std::exception& e) {
        fail(Status::Io, "cannot write '" + path + "': " + e.what());
    }
}

std::vector<VdbGridInfo> inspectVdb(const std::string& path) {
    initializeOpenVdb();
    std::vector<VdbGridInfo> infos;
    const VdbLayout layout = checkVdbLayout(path);
    try {
        openvdb::io::File file(path);
        file.open(false);
        for (auto name = file.beginName(); name != file.endName(); ++name) {
            // Trees the layout check does not know are described from their metadata alone.
            const bool readTree = layout.checked(name.gridName());
            openvdb::GridBase::Ptr grid =
                readTree ? file.readGrid(name.gridName()) : file.readGridMetadata(name.gridName());
            VdbGridInfo info;
            info.name = grid->getName();
            info.valueType = grid->valueType();
            info.voxelSize = grid->voxelSize().x();
            if (!readTree) {
                infos.push_back(std::move(info));
                continue;
            }
            info.activeVoxels = grid->activeVoxelCount();
            if (info.activeVoxels > 0) {
                const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
                const openvdb::Vec3d lo = grid->indexToWorld(box.min()), hi = grid->indexToWorld(box.max());
                info.boundsMin = {std::min(lo.x(), hi.x()), std::min(lo.y(), hi.y()), std::min(lo.z(), hi.z())};
                info.boundsMax = {std::max(lo.x(), hi.x()), std::max(lo.y(), hi.y()), std::max(lo.z(), hi.z())};
            }
            if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(grid)) {
                bool first = true;
                for (auto it = f->cbeginValueOn(); it; ++it) {
                    const double v = *it;
                    if (first || v < info.valueMin) info.valueMin = v;
                    if (first || v > info.valueMax) info.valueMax = v;
                    first = false;
                }
            }
            infos.push_back(std::move(info));
        }
        file.close();
    } catch (const std::exception& e) {  // corrupt files also surface as bad_alloc or I/O errors
        fail(Status::Format, "'" + path + "' is not a readable OpenVDB file: " + e.what());
    }
    return infos;
}

}  // namespace lg
