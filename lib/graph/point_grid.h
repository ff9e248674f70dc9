// A uniform grid of point indices over a box, for neighbour queries within a radius: used to
// reject darts that come too close, to find edge candidates and the points under a kernel.
// Visits points in a fixed order (cells in z, y, x order, points in insertion order), so sums
// over neighbours are deterministic. Not thread-safe to fill; safe to query concurrently.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/math.h"

namespace lg {

class PointGrid {
public:
    // Cells are at least `cell` wide, wider if needed to keep at most 128 per axis.
    PointGrid(Vec3 lo, Vec3 hi, double cell) : lo_(lo), cell_(cell) {
        for (int a = 0; a < 3; ++a) cell_ = std::max(cell_, (hi[a] - lo[a]) / 127.0);
        for (int a = 0; a < 3; ++a) dims_[a] = std::clamp(int((hi[a] - lo[a]) / cell_) + 1, 1, 128);
        cells_.resize(size_t(dims_[0]) * dims_[1] * dims_[2]);
    }
    void insert(const Vec3& p, int32_t index) { cells_[cellOf(p)].push_back(index); }
    // Calls f(index) for every stored point within `radius` cells' reach of p (a superset).
    template <typename F>
    void near(const Vec3& p, double radius, F&& f) const {
        any(p, radius, [&](int32_t i) {
            f(i);
            return false;
        });
    }
    // True as soon as `test(index)` holds for a stored point within `radius` cells' reach of p.
    template <typename F>
    bool any(const Vec3& p, double radius, F&& test) const {
        const int reach = int(std::ceil(radius / cell_));
        int c[3];
        for (int a = 0; a < 3; ++a) c[a] = coord(p[a], a);
        for (int z = std::max(0, c[2] - reach); z <= std::min(dims_[2] - 1, c[2] + reach); ++z)
            for (int y = std::max(0, c[1] - reach); y <= std::min(dims_[1] - 1, c[1] + reach); ++y)
                for (int x = std::max(0, c[0] - reach); x <= std::min(dims_[0] - 1, c[0] + reach); ++x)
                    for (int32_t i : cells_[(size_t(z) * dims_[1] + y) * dims_[0] + x])
                        if (test(i)) return true;
        return false;
    }
    double cell() const { return cell_; }

private:
    int coord(double v, int a) const { return std::clamp(int(std::floor((v - lo_[a]) / cell_)), 0, dims_[a] - 1); }
    size_t cellOf(const Vec3& p) const {
        return (size_t(coord(p.z, 2)) * dims_[1] + coord(p.y, 1)) * dims_[0] + coord(p.x, 0);
    }
    Vec3 lo_;
    double cell_;
    int dims_[3];
    std::vector<std::vector<int32_t>> cells_;
};

}  // namespace lg
