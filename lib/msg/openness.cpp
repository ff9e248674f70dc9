#include "msg/openness.h"

#include <cmath>
#include <cstdlib>

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

namespace lg {

Lattice<float> opennessToOutside(const Context& context, const Lattice<float>& density, double extinction) {
    const int dims[3] = {density.dim(0), density.dim(1), density.dim(2)};
    const double lo[3] = {density.lo(0), density.lo(1), density.lo(2)};
    Lattice<float> open(lo, density.spacing(), dims), depth(lo, density.spacing(), dims);
    int directions = 0;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                if (dx == 0 && dy == 0 && dz == 0) continue;
                ++directions;
                const int d[3] = {dx, dy, dz};
                // Slices across the first axis the direction moves along, from the side it leaves
                // by: every node of a slice reads only the slice before it.
                const int axis = dx != 0 ? 0 : dy != 0 ? 1 : 2;
                const int u = (axis + 1) % 3, v = (axis + 2) % 3;
                const double halfStep = 0.5 * extinction * std::sqrt(double(dx * dx + dy * dy + dz * dz));
                for (int s = 0; s < dims[axis]; ++s) {
                    const int slice = d[axis] > 0 ? dims[axis] - 1 - s : s;
                    context.run([&] {
                        tbb::parallel_for(tbb::blocked_range2d<int>(0, dims[v], 0, dims[u]), [&](const tbb::blocked_range2d<int>& r) {
                            int at[3];
                            at[axis] = slice;
                            for (int b = r.rows().begin(); b != r.rows().end(); ++b)
                                for (int a = r.cols().begin(); a != r.cols().end(); ++a) {
                                    at[u] = a, at[v] = b;
                                    const int i = at[0] + dx, j = at[1] + dy, k = at[2] + dz;
                                    const bool inside = i >= 0 && j >= 0 && k >= 0 && i < dims[0] && j < dims[1] && k < dims[2];
                                    const float here = density.at(at[0], at[1], at[2]);
                                    const float next = inside ? density.at(i, j, k) : 0.0f;
                                    const float tau = (inside ? depth.at(i, j, k) : 0.0f) + float(halfStep * (here + next));
                                    depth.at(at[0], at[1], at[2]) = tau;
                                    open.at(at[0], at[1], at[2]) += std::exp(-tau);
                                }
                        });
                    });
                }
            }
    for (float& value : open.values()) value /= float(directions);
    return open;
}

}  // namespace lg
