// Built-in procedural volumes, generated in code (no file needed) and fully deterministic.
#pragma once

#include <cstdint>
#include <memory>

#include "volume/volume.h"

namespace lg {

// A cumulus-like cloud: a few merged blobs with a flattened base, eroded by fractal gradient
// noise. It fills a cube 2 world units across centred at the origin (+Y up), resolution^3 voxels;
// densities are in [0, 1].
std::shared_ptr<const Volume> createProceduralCloud(int resolution, uint32_t seed);

}  // namespace lg
