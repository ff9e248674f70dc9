// The OpenVDB side of an MSG: the vec3 grid and thread-local lookups of it. Include only where
// the grid is built or sampled: it pulls in OpenVDB.
#pragma once

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include "core/math.h"
#include "msg/msg.h"
#include "scene/shading.h"
#include "volume/march.h"
#include "volume/vdb_access.h"

namespace lg {

struct MsgGrid {
    openvdb::Vec3SGrid::Ptr grid;  // uniform voxels of size h_MS, no translation; background 0
};

// Lookups of an MSG at world points, in any MsgQuantity. One instance per thread.
class MsgSampler {
public:
    explicit MsgSampler(const Msg& msg)
        : msg_(msg), grid_(*msg.grid().grid), inverseVoxel_(1.0 / msg.voxelSize()),
          density_(*msg.scene().volume->grids().density), densityMap_(*msg.scene().volume->grids().density),
          response_(msg.calibration.response) {}

    // The raw MSG value M(x): diffused vertex light, trilinear between MSG voxel centres.
    Rgb raw(const openvdb::Vec3d& world) const {
        const openvdb::Vec3s v = grid_.sample(world * inverseVoxel_);
        return {v.x(), v.y(), v.z()};
    }

    // The multiply scattered fluence the grid stands for at a point of primary density rho
    // (scaled and clamped): the raw value under the density mask and the bake's fitted density
    // response, which restore the detail the coarse grid cannot hold.
    Rgb fluence(Rgb raw, float rho) const {
        const Shading& s = msg_.scene().shading;
        const float clamped = std::clamp(rho, 0.0f, 1.0f);
        const float mask = s.scatterMaskPower == 1.0f ? clamped  // the default, without a pow per lookup
                           : s.scatterMaskPower > 0   ? std::pow(clamped, s.scatterMaskPower)
                                                      : 1.0f;
        return raw * (mask * response_(rho));
    }

    // The in-scattering source radiance: what lg_render_tile weights by T (1 - e^{-σ_t Δ}).
    Rgb radiance(Rgb raw, float rho) const {
        const Shading& s = msg_.scene().shading;
        return fluence(raw, rho) * s.albedo * s.scatterTint * float(kInv4Pi * s.scatterScale);
    }

    Rgb lookup(const openvdb::Vec3d& world, MsgQuantity quantity) const {
        const Rgb m = raw(world);
        if (quantity == MsgQuantity::Raw) return m;
        const Shading& s = msg_.scene().shading;
        const float rho = s.primaryDensity(density_.sample(densityMap_.position(Vec3(world.x(), world.y(), world.z()))));
        const Rgb source = radiance(m, rho);
        if (quantity == MsgQuantity::Radiance) return source;
        return source * s.extinction * rho;  // emission coefficient per world length
    }

private:
    const Msg& msg_;
    TrilinearSampler<openvdb::Vec3SGrid> grid_;
    double inverseVoxel_;
    GridSampler density_;
    IndexMap densityMap_;  // the density's (linear) world -> index map, without a virtual call
    const DensityResponse& response_;
};

}  // namespace lg
