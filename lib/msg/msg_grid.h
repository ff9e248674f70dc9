// The OpenVDB side of an MSG: the vec3 grid and thread-local lookups of it. Include only where
// the grid is built or sampled: it pulls in OpenVDB.
#pragma once

#include <algorithm>
#include <memory>
#include <mutex>
#include <vector>

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include "core/lattice.h"
#include "core/math.h"
#include "msg/msg.h"
#include "scene/shading.h"
#include "volume/march.h"
#include "volume/vdb_access.h"

namespace lg {

struct MsgGrid {
    openvdb::Vec3SGrid::Ptr grid;  // uniform voxels of size h_MS, no translation; background 0
    // With an anisotropic phase (else null / empty), fitted by the probes on the same voxels, what
    // MsgSampler::directional turns into the lookup's dependence on the view: for each light, its
    // light arriving after at most MediumWalk::kLowOrders scatterings, as a share of the multiply
    // scattered fluence (share, in [0, 1]) and as its net flux over its fluence (flux, F/φ:
    // |F/φ| <= 1, world axes, F = ∫ L ω dω); and the same flux ratio of the rest, the higher
    // orders (flux). Light of low orders is as peaked as the phase about its light's direction
    // (Phase::lowOrderFactor), the rest is more diffuse (Phase::directionalFactor). One lobe for
    // all the light left the cloud seen from the sun's side at g = 0.85 ×0.79 too dark, and one
    // low-order lobe for two lights ×0.86 (docs/trade.md). Files written before the split hold
    // `flux` alone, the ratio of all the light, which is then read with that one lobe.
    struct LowOrders {
        openvdb::FloatGrid::Ptr share;
        openvdb::Vec3SGrid::Ptr flux;
    };
    openvdb::Vec3SGrid::Ptr flux;
    std::vector<LowOrders> low;  // by light
    // The mean primary density over each voxel (attachMeanDensity), with the bake's contrast
    // response (CalibrationReport::contrast); null without it.
    openvdb::FloatGrid::Ptr meanDensity;
    // The lights whose low orders are held apart, each with its own lobe: the first ones; the
    // light of any others counts with the higher orders. Each costs two grids on the MSG's voxels.
    static constexpr size_t kMaxLowOrderLights = 8;

    // The grid as a dense lattice over its active box and a voxel of zeros around it: the same
    // trilinear values without a tree walk or leaf-crossing stencils. Made on the first lookup
    // (the bake has finished writing the grid by then); null when the box holds more than
    // kMaxDenseVoxels, where lookups walk the tree.
    static constexpr double kMaxDenseVoxels = 4 << 20;  // 48 MB of RGB
    const Lattice<Rgb>* dense() const {
        std::call_once(denseOnce_, [this] {
            const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
            if (box.empty()) return;
            const openvdb::Coord lo = box.min().offsetBy(-1), hi = box.max().offsetBy(1);
            const openvdb::Coord size = hi - lo + openvdb::Coord(1);
            if (double(size.x()) * size.y() * size.z() > kMaxDenseVoxels) return;
            const double origin[3] = {double(lo.x()), double(lo.y()), double(lo.z())};
            const int dims[3] = {size.x(), size.y(), size.z()};
            auto lattice = std::make_unique<Lattice<Rgb>>(origin, 1.0, dims);
            const auto accessor = grid->getConstAccessor();
            for (int k = 0; k < dims[2]; ++k)
                for (int j = 0; j < dims[1]; ++j)
                    for (int i = 0; i < dims[0]; ++i) {
                        const openvdb::Vec3s v = accessor.getValue(lo.offsetBy(i, j, k));
                        lattice->at(i, j, k) = Rgb(v.x(), v.y(), v.z());
                    }
            dense_ = std::move(lattice);
        });
        return dense_.get();
    }
    // meanDensity the same way (null without it, or where dense() is null).
    const Lattice<float>* denseMeanDensity() const {
        std::call_once(denseMeanOnce_, [this] {
            if (!meanDensity || !dense()) return;
            const Lattice<Rgb>& values = *dense();
            const int dims[3] = {values.dim(0), values.dim(1), values.dim(2)};
            const double origin[3] = {values.lo(0), values.lo(1), values.lo(2)};
            auto lattice = std::make_unique<Lattice<float>>(origin, 1.0, dims);
            const auto accessor = meanDensity->getConstAccessor();
            const openvdb::Coord lo{int(origin[0]), int(origin[1]), int(origin[2])};
            for (int k = 0; k < dims[2]; ++k)
                for (int j = 0; j < dims[1]; ++j)
                    for (int i = 0; i < dims[0]; ++i) lattice->at(i, j, k) = accessor.getValue(lo.offsetBy(i, j, k));
            denseMean_ = std::move(lattice);
        });
        return denseMean_.get();
    }

private:
    mutable std::once_flag denseOnce_, denseMeanOnce_;
    mutable std::unique_ptr<Lattice<Rgb>> dense_;
    mutable std::unique_ptr<Lattice<float>> denseMean_;
};

// How the points of a sampler's lookups come: along rays (the renderer), or in any order
// (hosts' lookups), for which the density is read from its dense copy, made on first use
// (VolumeGrids::denseDensity): the values are the same either way, bit for bit.
enum class LookupOrder { Rays, Any };

// Lookups of an MSG at world points, in any MsgQuantity. One instance per thread.
class MsgSampler {
public:
    explicit MsgSampler(const Msg& msg, LookupOrder order = LookupOrder::Rays)
        : msg_(msg), grid_(*msg.grid().grid), dense_(msg.grid().dense()), inverseVoxel_(1.0 / msg.voxelSize()),
          density_(*msg.scene().volume->grids().density),
          denseDensity_(order == LookupOrder::Any ? msg.scene().volume->grids().denseDensity() : nullptr),
          densityTree_(msg.scene().volume->grids().density->constTree()), densityMap_(*msg.scene().volume->grids().density),
          response_(msg.calibration.response), contrast_(msg.calibration.contrast), maskFloor_(maskFloor(response_)) {
        if (!response_.empty()) {
            responseBelow_ = std::exp(response_.logDensity.front());
            responseAbove_ = std::exp(response_.logDensity.back());
        }
        if (msg.grid().meanDensity && !contrast_.empty()) {
            denseMean_ = msg.grid().denseMeanDensity();
            if (!denseMean_) mean_ = std::make_unique<GridSampler>(*msg.grid().meanDensity);
        }
        const Phase& phase = msg.scene().shading.phase;
        if (msg.grid().flux && !phase.isotropic()) {
            flux_ = std::make_unique<TrilinearSampler<openvdb::Vec3SGrid>>(*msg.grid().flux);
            phase_ = phase;
            for (const MsgGrid::LowOrders& low : msg.grid().low)
                low_.push_back({std::make_unique<TrilinearSampler<openvdb::FloatGrid>>(*low.share),
                                std::make_unique<TrilinearSampler<openvdb::Vec3SGrid>>(*low.flux)});
        }
    }

    // The raw MSG value M(x): diffused vertex light, trilinear between MSG voxel centres.
    Rgb raw(const openvdb::Vec3d& world) const {
        const openvdb::Vec3d index = world * inverseVoxel_;
        if (dense_) return dense_->sample(index.x(), index.y(), index.z());
        const openvdb::Vec3s v = grid_.sample(index);
        return {v.x(), v.y(), v.z()};
    }

    // The multiply scattered fluence the grid stands for at a point of primary density rho
    // (scaled and clamped): the raw value under the density mask and the bake's fitted density
    // response, which restore the detail the coarse grid cannot hold.
    // With the bake's contrast response, also its factor of ρ over the mean density around `world`.
    Rgb fluence(Rgb raw, float rho, const openvdb::Vec3d& world) const {
        const Shading& s = msg_.scene().shading;
        const float mask = densityMask(rho, s.scatterMaskPower, maskFloor_, s.scatterMaskDensity);
        return raw * (mask * response(rho) * contrast(rho, world));
    }

    // The in-scattering source radiance at `world`: what lg_render_tile weights by T
    // (1 - e^{-σ_t Δ}), scattered isotropically (without a direction, or with an isotropic phase).
    Rgb radiance(Rgb raw, float rho, const openvdb::Vec3d& world) const {
        const Shading& s = msg_.scene().shading;
        return fluence(raw, rho, world) * s.albedo * s.scatterTint * float(kInv4Pi * s.scatterScale);
    }
    // The same seen along a camera ray of unit direction `view` at `world`: with an anisotropic
    // phase and the bake's flux grid, times the directional factor (MsgGrid::flux).
    Rgb radiance(Rgb raw, float rho, const openvdb::Vec3d& world, const Vec3& view) const {
        const Rgb isotropic = radiance(raw, rho, world);
        return flux_ ? isotropic * directional(world, view) : isotropic;
    }
    // That factor alone, for light scattered at `world` to travel along ω = −view (1 without the
    // flux grid): each light's low orders' share of Phase::lowOrderFactor of their flux ratio
    // there, and the rest of Phase::directionalFactor of the higher orders'.
    float directional(const openvdb::Vec3d& world, const Vec3& view) const {
        if (!flux_) return 1.0f;
        const openvdb::Vec3d index = world * inverseVoxel_;
        const auto towardsEye = [&](const openvdb::Vec3s& r) { return -(r.x() * view.x + r.y() * view.y + r.z() * view.z); };
        const openvdb::Vec3s r = flux_->sample(index);
        double factor = 0, rest = 1;
        for (const LowSamplers& low : low_) {
            const double share = std::clamp(double(low.share->sample(index)), 0.0, rest);
            const openvdb::Vec3s l = low.flux->sample(index);
            factor += share * phase_.lowOrderFactor(std::sqrt(double(l.lengthSqr())), towardsEye(l));
            rest -= share;
        }
        return float(factor + rest * phase_.directionalFactor(std::sqrt(double(r.lengthSqr())), towardsEye(r)));
    }

    Rgb lookup(const openvdb::Vec3d& world, MsgQuantity quantity) const {
        const Rgb m = raw(world);
        if (quantity == MsgQuantity::Raw) return m;
        const openvdb::Vec3d index = densityMap_.position(toVec3(world));
        if (!denseDensity_) return fromDensity(m, density_.sample(index), quantity, world);
        const openvdb::Coord ijk = openvdb::Coord::floor(index);
        return fromDensity(m, denseDensity_->sample(denseDensity_->prefetch(ijk), ijk, index), quantity, world);
    }

    // lookup() at points 0..count-1 (positionAt(k), a world point; storeAt(k, value)), with the
    // same values. Quantities that read the density find and prefetch the density stencils of a
    // block of points before interpolating any (in the dense copy, else the tree's bricks):
    // hosts' points may come in any order, and one at a time each would wait for its own.
    template <typename PositionAt, typename StoreAt>
    void lookupBatch(size_t count, MsgQuantity quantity, PositionAt positionAt, StoreAt storeAt) const {
        if (quantity == MsgQuantity::Raw) {
            for (size_t k = 0; k < count; ++k) storeAt(k, raw(positionAt(k)));
            return;
        }
        constexpr size_t kBlock = 16;
        openvdb::Vec3d world[kBlock], index[kBlock];
        openvdb::Coord ijk[kBlock];
        const float* stencil[kBlock];  // into the dense density
        const openvdb::FloatTree::LeafNodeType* leaf[kBlock];  // without it
        for (size_t first = 0; first < count; first += kBlock) {
            const size_t n = std::min(kBlock, count - first);
            for (size_t i = 0; i < n; ++i) {
                world[i] = positionAt(first + i);
                index[i] = densityMap_.position(toVec3(world[i]));
                ijk[i] = openvdb::Coord::floor(index[i]);
                if (denseDensity_)
                    stencil[i] = denseDensity_->prefetch(ijk[i]);
                else
                    leaf[i] = GridSampler::prefetch(densityTree_, ijk[i]);
            }
            for (size_t i = 0; i < n; ++i) {
                const float rawDensity = denseDensity_ ? denseDensity_->sample(stencil[i], ijk[i], index[i])
                                                       : density_.sampleFound(leaf[i], ijk[i], index[i]);
                storeAt(first + i, fromDensity(raw(world[i]), rawDensity, quantity, world[i]));
            }
        }
    }

private:
    static Vec3 toVec3(const openvdb::Vec3d& v) { return Vec3(v.x(), v.y(), v.z()); }
    // The density response, without its logarithm beyond the knots, where it is constant.
    float response(float rho) const {
        if (response_.empty()) return 1.0f;
        if (rho <= responseBelow_) return response_.factor.front();
        if (rho >= responseAbove_) return response_.factor.back();
        return response_(rho);
    }
    // The contrast response's factor at density rho and `world` (1 without it).
    float contrast(float rho, const openvdb::Vec3d& world) const {
        if (!denseMean_ && !mean_) return 1.0f;
        const openvdb::Vec3d index = world * inverseVoxel_;
        const float mean = denseMean_ ? denseMean_->sample(index.x(), index.y(), index.z()) : mean_->sample(index);
        return contrast_(rho / std::max(mean, 1e-30f));
    }
    // RADIANCE or EMISSION from the raw value and the raw density at the point.
    Rgb fromDensity(Rgb m, float rawDensity, MsgQuantity quantity, const openvdb::Vec3d& world) const {
        const Shading& s = msg_.scene().shading;
        const float rho = s.primaryDensity(rawDensity);
        const Rgb source = radiance(m, rho, world);
        if (quantity == MsgQuantity::Radiance) return source;
        return source * s.extinction * rho;  // emission coefficient per world length
    }

    const Msg& msg_;
    TrilinearSampler<openvdb::Vec3SGrid> grid_;
    const Lattice<Rgb>* dense_;  // null: the tree
    double inverseVoxel_;
    GridSampler density_;
    const DenseFloatGrid* denseDensity_;  // null: the tree
    const openvdb::FloatTree& densityTree_;
    IndexMap densityMap_;  // the density's (linear) world -> index map, without a virtual call
    const DensityResponse& response_;
    const DensityResponse& contrast_;
    const Lattice<float>* denseMean_ = nullptr;  // the mean density's dense copy, else mean_ (or neither)
    std::unique_ptr<GridSampler> mean_;
    float maskFloor_;  // densityMask's floor, once per sampler rather than an exp per lookup
    float responseBelow_ = 0, responseAbove_ = 0;  // the response's first and last knots, as densities
    std::unique_ptr<TrilinearSampler<openvdb::Vec3SGrid>> flux_;  // null: isotropic lookups
    Phase phase_;  // the scene's, with the flux grid
    struct LowSamplers {
        std::unique_ptr<TrilinearSampler<openvdb::FloatGrid>> share;
        std::unique_ptr<TrilinearSampler<openvdb::Vec3SGrid>> flux;
    };
    std::vector<LowSamplers> low_;  // by light; empty: one lobe (older files)
};

}  // namespace lg
