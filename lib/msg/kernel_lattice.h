// Kernel sums Σ_q w(x − x_q) f_q of a truncated Gaussian w over scattered points q, at many
// points x at once, in time linear in the points and the lattice: the values are splatted
// (trilinear) on a regular lattice, blurred by the separable Gaussian, and read back
// (trilinear). Direct sums cost (points) × (points under the kernel); on an anisotropic bake's
// probes (65536, 768 under the kernel) they were most of the bake. Used by the calibration
// (msg/calibration.cpp); no OpenVDB.
//
// The blur, truncated at the radius along each axis, is fitted so that the chain keeps the
// mass and the variance of w cut at the radius (a ball): the effective kernel is smoother
// near its centre (the trilinear passes) and has a softer edge, but smooths as much and
// weighs as many probes, which is what the fit's shrinkage and noise sums rest on.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/context.h"
#include "core/math.h"

namespace lg {

class KernelLattice {
public:
    // Lattice spacings per kernel radius: the trilinear passes then add a tenth of the kernel's
    // variance, which the blur gives back. At 6 an isotropic bake's sums cost more than the
    // direct ones (0.65 against 0.41 s of probes on the demo cloud); 3 and 4 cost the same.
    static constexpr double kCellsPerRadius = 4;

    // A lattice over the box [lo, hi] (every point splatted or gathered lies in it) for the
    // kernel exp(−d² / twoSigma2) cut at `radius`, holding `channels` values per node, at
    // most `maxNodes` nodes (coarser spacing beyond: a volume sparse in a wide box).
    KernelLattice(Vec3 lo, Vec3 hi, double radius, double twoSigma2, int channels, double maxNodes)
        : channels_(channels), lo_(lo) {
        h_ = radius / kCellsPerRadius;
        const auto fit = [&] {
            for (int a = 0; a < 3; ++a) dims_[a] = int(nodesAlong(lo, hi, a, h_));
            return double(nodes()) <= maxNodes;
        };
        maxNodes = std::max(maxNodes, 8.0);  // two nodes per axis at least
        while (!fit()) h_ *= 1.05;
        fitTaps(radius, twoSigma2);
        values_.assign(nodes() * size_t(channels_), 0.0f);
    }

    void clear() { std::fill(values_.begin(), values_.end(), 0.0f); }
    size_t nodes() const { return size_t(dims_[0]) * size_t(dims_[1]) * size_t(dims_[2]); }
    double spacing() const { return h_; }
    // Bytes a lattice over that box would hold (for the context's memory limit).
    static double bytes(Vec3 lo, Vec3 hi, double radius, int channels, double maxNodes) {
        double n = 1;
        const double h = radius / kCellsPerRadius;
        for (int a = 0; a < 3; ++a) n *= nodesAlong(lo, hi, a, h);
        return std::min(n, maxNodes) * channels * sizeof(float);
    }

    // Adds `v` (channels values) at x.
    void splat(const Vec3& x, const float* v) {
        Corners c;
        locate(x, c);
        for (int dz = 0; dz < 2; ++dz)
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx) {
                    const float w = c.w[0][dx] * c.w[1][dy] * c.w[2][dz];
                    float* node = &values_[offset(c.i[0] + dx, c.i[1] + dy, c.i[2] + dz)];
                    for (int ch = 0; ch < channels_; ++ch) node[ch] += w * v[ch];
                }
    }

    // Turns the splatted values into kernel sums: the separable blur along x, y, z, each line
    // by one task (so the result does not depend on the thread count).
    void blur(const Context& context) {
        for (int axis = 0; axis < 3; ++axis) blurAxis(context, axis);
        for (float& v : values_) v *= scale_;
    }

    // The kernel sums at x (channels values into out).
    void gather(const Vec3& x, float* out) const {
        Corners c;
        locate(x, c);
        for (int ch = 0; ch < channels_; ++ch) out[ch] = 0;
        for (int dz = 0; dz < 2; ++dz)
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx) {
                    const float w = c.w[0][dx] * c.w[1][dy] * c.w[2][dz];
                    const float* node = &values_[offset(c.i[0] + dx, c.i[1] + dy, c.i[2] + dz)];
                    for (int ch = 0; ch < channels_; ++ch) out[ch] += w * node[ch];
                }
    }

    // What a unit splatted at x gives back at x after the blur: the weight of a point in its own
    // sum (1 for the direct sums), for leave-one-out.
    double selfWeight(const Vec3& x) const {
        Corners c;
        locate(x, c);
        const double g0 = taps_[0], g1 = taps_.size() > 1 ? taps_[1] : 0.0;
        double w = scale_;
        for (int a = 0; a < 3; ++a) {
            const double u = c.w[a][0], v = c.w[a][1];
            w *= (u * u + v * v) * g0 + 2 * u * v * g1;
        }
        return w;
    }

private:
    // Nodes along axis a at spacing h covering [lo, hi]: the last one at or beyond hi.
    static double nodesAlong(const Vec3& lo, const Vec3& hi, int a, double h) {
        return std::floor(std::max(hi[a] - lo[a], 0.0) / h) + 2;
    }

    struct Corners {
        int i[3];
        float w[3][2];
    };

    void locate(const Vec3& x, Corners& c) const {
        for (int a = 0; a < 3; ++a) {
            const double u = std::clamp((x[a] - lo_[a]) / h_, 0.0, double(dims_[a] - 1) - 1e-9);
            const int i = std::min(int(u), dims_[a] - 2);
            const float f = float(u - i);
            c.i[a] = i;
            c.w[a][0] = 1 - f;
            c.w[a][1] = f;
        }
    }

    size_t offset(int x, int y, int z) const {
        return ((size_t(z) * size_t(dims_[1]) + size_t(y)) * size_t(dims_[0]) + size_t(x)) * size_t(channels_);
    }

    void blurAxis(const Context& context, int axis) {
        const int other1 = axis == 0 ? 1 : 0, other2 = axis == 2 ? 1 : 2;
        const size_t lines = size_t(dims_[other1]) * size_t(dims_[other2]);
        const size_t length = size_t(dims_[axis]) * size_t(channels_);
        context.run([&] {
            tbb::parallel_for(tbb::blocked_range<size_t>(0, lines, 16), [&](const tbb::blocked_range<size_t>& range) {
                std::vector<float> line(length);
                for (size_t l = range.begin(); l != range.end(); ++l) {
                    int c[3] = {0, 0, 0};
                    c[other1] = int(l % size_t(dims_[other1]));
                    c[other2] = int(l / size_t(dims_[other1]));
                    blurLine(axis, c, line);
                }
            });
        });
    }

    // Taps of the blur (a Gaussian on the lattice, cut at the radius along each axis) and their
    // scale, chosen so that the whole chain — splat, blur, gather — has the mass and the
    // per-axis variance of the kernel it stands for, exp(−d² / twoSigma2) over the ball of the
    // radius: the cube's corners would otherwise add mass in the tails (+14% at weight 0.1
    // at the radius) and smooth more; the trilinear passes add h²/3 of variance.
    void fitTaps(double radius, double twoSigma2) {
        constexpr int kSteps = 2000;
        double mass = 0, moment = 0;  // ∫ w d³x and ∫ w x² d³x over the ball (x one axis)
        for (int s = 0; s < kSteps; ++s) {
            const double r = radius * (s + 0.5) / kSteps, w = std::exp(-r * r / twoSigma2) * r * r;
            mass += w;
            moment += w * r * r / 3;
        }
        const double variance = moment / mass;  // per axis
        mass *= 4 * kPi * radius / kSteps;
        const int reach = std::max(1, int(std::floor(radius / h_)));
        const auto tapsOf = [&](double blurTwoSigma2, double& sum, double& tapVariance) {
            std::vector<float> taps(size_t(reach) + 1);
            sum = 0;
            double second = 0;
            for (int k = 0; k <= reach; ++k) {
                const double d = k * h_, g = std::exp(-d * d / blurTwoSigma2);
                taps[size_t(k)] = float(g);
                sum += k == 0 ? g : 2 * g;
                second += k == 0 ? 0 : 2 * g * d * d;
            }
            tapVariance = second / sum;
            return taps;
        };
        // The blur's variance is what the kernel's leaves after the trilinear passes'; it grows
        // with blurTwoSigma2 (bisection, in log), floored at a tenth of the kernel's.
        const double target = std::max(variance - h_ * h_ / 3, variance / 10);
        double lo = twoSigma2 * 1e-3, hi = twoSigma2 * 1e3, sum = 0, tapVariance = 0;
        for (int i = 0; i < 60; ++i) {
            const double mid = std::sqrt(lo * hi);
            tapsOf(mid, sum, tapVariance);
            (tapVariance < target ? lo : hi) = mid;
        }
        taps_ = tapsOf(std::sqrt(lo * hi), sum, tapVariance);
        scale_ = float(mass / std::pow(h_ * sum, 3));
    }

    // One line along `axis` through the node c (c[axis] ignored), convolved with the taps.
    void blurLine(int axis, int c[3], std::vector<float>& line) {
        const int n = dims_[axis];
        const int reach = int(taps_.size()) - 1;
        for (int k = 0; k < n; ++k) {
            c[axis] = k;
            const float* node = &values_[offset(c[0], c[1], c[2])];
            std::copy(node, node + channels_, &line[size_t(k) * size_t(channels_)]);
        }
        for (int k = 0; k < n; ++k) {
            c[axis] = k;
            float* node = &values_[offset(c[0], c[1], c[2])];
            for (int ch = 0; ch < channels_; ++ch) node[ch] = 0;
            const int from = std::max(0, k - reach), to = std::min(n - 1, k + reach);
            for (int j = from; j <= to; ++j) {
                const float g = taps_[size_t(std::abs(j - k))];
                const float* src = &line[size_t(j) * size_t(channels_)];
                for (int ch = 0; ch < channels_; ++ch) node[ch] += g * src[ch];
            }
        }
    }

    int channels_;
    Vec3 lo_;
    double h_ = 1;
    int dims_[3] = {2, 2, 2};
    std::vector<float> taps_;
    float scale_ = 1;
    std::vector<float> values_;
};

}  // namespace lg
