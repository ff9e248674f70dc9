// A density volume (and optional emission grid) ready for rendering: loaded from an OpenVDB
// file or built from dense arrays. Immutable after construction, so shared by any number of
// threads. The OpenVDB grids live in VolumeGrids (volume/vdb_access.h), kept out of this header
// so that only the few translation units that march rays compile OpenVDB.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/math.h"

namespace lg {

struct VolumeGrids;

class Volume {
public:
    Volume(std::unique_ptr<VolumeGrids> grids, std::string description);
    ~Volume();
    Volume(const Volume&) = delete;
    Volume& operator=(const Volume&) = delete;

    const VolumeGrids& grids() const { return *grids_; }
    const std::string& description() const { return description_; }

    double voxelSize() const { return voxelSize_; }
    // World-space box of the active density voxel centres (min > max when empty).
    Vec3 boundsMin() const { return boundsMin_; }
    Vec3 boundsMax() const { return boundsMax_; }
    uint64_t activeVoxels() const { return activeVoxels_; }
    bool empty() const { return activeVoxels_ == 0; }
    bool hasEmission() const { return hasEmission_; }

private:
    std::unique_ptr<VolumeGrids> grids_;
    std::string description_;
    double voxelSize_ = 1;
    Vec3 boundsMin_, boundsMax_;
    uint64_t activeVoxels_ = 0;
    bool hasEmission_ = false;
};

class Context;

struct VolumeOpenOptions {
    std::string densityGrid = "density";
    std::string emissionGrid = "temperature";  // "" for none
    bool emissionRequired = false;             // fail if emissionGrid is missing
    // When set, what the grids would keep (volumeBytes of the nodes the file's layout declares)
    // is checked against its memory limit before any tree is read.
    const Context* context = nullptr;
};

// What a volume keeps for `voxels` voxels stored in leaf nodes (8³; float values, masks and node
// tables) and the masks and brick tables derived from its density: the memory limit's estimate.
double volumeBytes(double leafVoxels);

// Loads a volume from an OpenVDB file. Throws lg::Error (Io, Format, NotFound, Unsupported).
std::shared_ptr<const Volume> openVolume(const std::string& path, const VolumeOpenOptions& options);

// Builds a volume from x-fastest dense arrays; voxel (i,j,k) is centred at origin + h*(i,j,k).
// `emission` may be null. Throws InvalidArgument on non-finite values.
std::shared_ptr<const Volume> createDenseVolume(const float* density, const float* emission,
                                                int nx, int ny, int nz, double voxelSize,
                                                Vec3 origin, std::string description);

// The density grid's index lattice: the box of its active voxels (inclusive minimum and
// dimensions; all zero when empty) and the affine index-to-world map, row-major 4x4.
struct IndexBox {
    int32_t min[3] = {0, 0, 0};
    int32_t dims[3] = {0, 0, 0};
    double indexToWorld[16] = {};
};
IndexBox indexBox(const Volume& volume);

// Copies raw grid values (before any shading multiplier) at the density index box
// [min, min + dims) into an x-fastest array of dims[0]*dims[1]*dims[2] floats. With
// `emission`, the emission grid is read at the density voxel centres (0 without emission).
void copyDense(const Volume& volume, bool emission, const int32_t min[3], const int32_t dims[3], float* out);

// Writes the density (and emission) grids to an OpenVDB file. Throws Io.
void writeVolume(const Volume& volume, const std::string& path);

// One grid of a VDB file, as `lightgraph info` and lg_vdb_inspect report it.
struct VdbGridInfo {
    std::string name;
    std::string valueType;
    uint64_t activeVoxels = 0;
    double voxelSize = 0;
    Vec3 boundsMin, boundsMax;
    double valueMin = 0, valueMax = 0;  // float grids only
};

std::vector<VdbGridInfo> inspectVdb(const std::string& path);

}  // namespace lg
