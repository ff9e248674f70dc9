// A dense lattice of values with trilinear lookups: the light caches and the MSG's dense copy.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace lg {

// Values on the nodes lo + spacing * (i, j, k) of a grid's index space, x fastest.
template <typename T>
class Lattice {
public:
    Lattice() = default;
    Lattice(const double lo[3], double spacing, const int dims[3]) : spacing_(spacing), inverse_(1.0 / spacing) {
        for (int a = 0; a < 3; ++a) {
            lo_[a] = lo[a];
            dims_[a] = dims[a];
        }
        values_.assign(size_t(dims[0]) * size_t(dims[1]) * size_t(dims[2]), T());
    }
    int dim(int axis) const { return dims_[axis]; }
    double lo(int axis) const { return lo_[axis]; }
    double spacing() const { return spacing_; }
    size_t size() const { return values_.size(); }
    size_t bytes() const { return values_.size() * sizeof(T); }
    size_t offset(int i, int j, int k) const { return (size_t(k) * size_t(dims_[1]) + size_t(j)) * size_t(dims_[0]) + size_t(i); }
    T& at(int i, int j, int k) { return values_[offset(i, j, k)]; }
    std::vector<T>& values() { return values_; }  // x fastest, as offset() says
    const std::vector<T>& values() const { return values_; }
    const T& at(int i, int j, int k) const { return values_[offset(i, j, k)]; }
    // The index-space position of node (i, j, k).
    void node(int i, int j, int k, double out[3]) const {
        out[0] = lo_[0] + spacing_ * i;
        out[1] = lo_[1] + spacing_ * j;
        out[2] = lo_[2] + spacing_ * k;
    }

    // Trilinear value at an index-space position (clamped to the lattice: its border nodes lie
    // beyond the density's support, where nothing is looked up).
    T sample(double x, double y, double z) const {
        const double u[3] = {(x - lo_[0]) * inverse_, (y - lo_[1]) * inverse_, (z - lo_[2]) * inverse_};
        int i0[3];
        float f[3];
        for (int a = 0; a < 3; ++a) {
            const double c = std::clamp(u[a], 0.0, double(dims_[a] - 1));
            i0[a] = std::min(int(c), dims_[a] - 2 < 0 ? 0 : dims_[a] - 2);
            f[a] = float(c - i0[a]);
        }
        const size_t sx = dims_[0] > 1 ? 1 : 0, sy = dims_[1] > 1 ? size_t(dims_[0]) : 0,
                     sz = dims_[2] > 1 ? size_t(dims_[0]) * size_t(dims_[1]) : 0;
        const T* p = &values_[offset(i0[0], i0[1], i0[2])];
        const T x00 = p[0] * (1 - f[0]) + p[sx] * f[0];
        const T x10 = p[sy] * (1 - f[0]) + p[sy + sx] * f[0];
        const T x01 = p[sz] * (1 - f[0]) + p[sz + sx] * f[0];
        const T x11 = p[sz + sy] * (1 - f[0]) + p[sz + sy + sx] * f[0];
        const T y0 = x00 * (1 - f[1]) + x10 * f[1];
        const T y1 = x01 * (1 - f[1]) + x11 * f[1];
        return y0 * (1 - f[2]) + y1 * f[2];
    }

private:
    double lo_[3] = {0, 0, 0};
    double spacing_ = 1, inverse_ = 1;
    int dims_[3] = {1, 1, 1};
    std::vector<T> values_;
};

}  // namespace lg
