// The original LightGraph command line (SPEC-lightgraph.md §1), accepted by `lightgraph render`
// and mapped onto a scene of our own: per-voxel coefficients, the original's camera, light and
// ramp conventions, no 1/(4π) phase factor, and its EXR channel names. Its bugs are not
// reproduced: malformed values, missing values and unsorted ramps are clear errors.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"

// True when `args` (after "render") use the original flags.
bool isLegacyCommandLine(const std::vector<std::string>& args);

// The scene (docs/scene-format.md) that `args` describe; reads the density grid's voxel size
// from -vdbIn. Throws Failure naming the flag at fault.
nlohmann::json legacyScene(const std::vector<std::string>& args);

// Parses and renders; returns the exit code.
int runLegacy(const std::vector<std::string>& args);
