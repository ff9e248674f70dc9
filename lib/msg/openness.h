// How open each point of the medium is to the outside, at the MSG's scale: the feature the
// bake's openness response is fitted on (calibration.cpp). No OpenVDB here.
#pragma once

#include "core/context.h"
#include "core/lattice.h"

namespace lg {

// The mean over 26 directions (the lattice's neighbour offsets, equally weighted) of the
// transmittance from each node of `density` to the lattice's edge, e^{-τ}, τ the optical depth
// by the trapezoid rule between nodes, `extinction` per unit density and lattice spacing. Nodes
// outside the lattice count as empty. 1 where every direction is clear; near 0 deep inside a
// dense medium, about 1/2 on the face of a thick one. One sweep per direction, each node from its
// downstream neighbour: O(nodes × 26). Deterministic (each node's sum in a fixed order).
Lattice<float> opennessToOutside(const Context& context, const Lattice<float>& density, double extinction);

}  // namespace lg
