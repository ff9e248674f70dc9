#include "scene/lights.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace lg {

DistantLight::DistantLight(Vec3 direction, Rgb irradiance) : irradiance_(irradiance) {
    const double len = length(direction);
    if (!(len > 0) || !std::isfinite(len))
        fail(Status::InvalidArgument, "distant light: parameter 'direction' must be a non-zero vector");
    toLight_ = -direction / len;
}

LightSample PointLight::sample(Vec3 point, float, float) const {
    const Vec3 d = position_ - point;
    const double distance2 = dot(d, d);
    if (!(distance2 > 0)) return {{0, 1, 0}, 0, Rgb()};  // at the light itself: no direction
    const double distance = std::sqrt(distance2);
    return {d / distance, distance, intensity_ * float(1.0 / distance2)};
}

namespace {

// Index of the CDF interval holding u, and u's position within it in [0, 1).
int sampleCdf(const double* cdf, int count, double u, double& within) {
    const double* it = std::upper_bound(cdf, cdf + count + 1, u);
    int index = std::clamp(int(it - cdf) - 1, 0, count - 1);
    // Skip zero-width intervals (probability 0) that upper_bound can land on at their edge.
    while (index < count - 1 && cdf[index + 1] <= cdf[index]) ++index;
    const double width = cdf[index + 1] - cdf[index];
    within = width > 0 ? std::clamp((u - cdf[index]) / width, 0.0, std::nextafter(1.0, 0.0)) : 0.5;
    return index;
}

}  // namespace

void EnvironmentLight::fingerprint(Hasher& h) const {
    h.add('e').add(width_).add(height_).add(scale_).add(toWorld_).add(samples_);
    h.bytes(rgb_.data(), rgb_.size() * sizeof(float));
}

EnvironmentLight::EnvironmentLight(int width, int height, std::vector<float> rgb, Rgb scale,
                                   Mat3 rotation, int samples)
    : width_(width), height_(height), rgb_(std::move(rgb)), scale_(scale), toWorld_(rotation),
      toMap_(rotation.transposed()), samples_(samples) {
    if (width_ <= 0) {  // constant radiance: uniform sphere sampling
        black_ = scale_.isBlack();
        integral_ = scale_ * float(4 * kPi);
        return;
    }
    double sum[3] = {0, 0, 0};
    for (int row = 0; row < height_; ++row) {
        const double solidAngle = 2 * kPi / width_ * (std::cos(kPi * row / height_) - std::cos(kPi * (row + 1) / height_));
        for (int col = 0; col < width_; ++col) {
            const Rgb value = texel(col, row) * scale_;
            for (int c = 0; c < 3; ++c) sum[c] += double(value[c]) * solidAngle;
        }
    }
    integral_ = Rgb(float(sum[0]), float(sum[1]), float(sum[2]));
    // Texel weight: luminance x sin(theta) at the texel centre (never 0/0: centres avoid poles).
    texelProbability_.assign(size_t(width_) * height_, 0.0);
    double total = 0;
    for (int row = 0; row < height_; ++row) {
        const double sinTheta = std::sin(kPi * (row + 0.5) / height_);
        for (int col = 0; col < width_; ++col) {
            const double w = std::max(0.0f, (texel(col, row) * scale_).luminance()) * sinTheta;
            texelProbability_[size_t(row) * width_ + col] = w;
            total += w;
        }
    }
    black_ = !(total > 0);
    if (black_) return;
    rowCdf_.assign(height_ + 1, 0.0);
    columnCdf_.assign(size_t(height_) * (width_ + 1), 0.0);
    for (int row = 0; row < height_; ++row) {
        double* cdf = &columnCdf_[size_t(row) * (width_ + 1)];
        double rowSum = 0;
        for (int col = 0; col < width_; ++col) {
            double& p = texelProbability_[size_t(row) * width_ + col];
            p /= total;
            rowSum += p;
            cdf[col + 1] = rowSum;
        }
        for (int col = 1; col <= width_; ++col) cdf[col] = rowSum > 0 ? cdf[col] / rowSum : double(col) / width_;
        rowCdf_[row + 1] = rowCdf_[row] + rowSum;
    }
    for (int row = 1; row <= height_; ++row) rowCdf_[row] /= rowCdf_[height_];
}

Rgb EnvironmentLight::texel(int column, int row) const {
    const float* p = &rgb_[3 * (size_t(row) * width_ + column)];
    return {p[0], p[1], p[2]};
}

Vec3 EnvironmentLight::directionOf(double u, double v) const {
    const double phi = 2 * kPi * u, theta = kPi * v;
    const Vec3 local(std::cos(phi) * std::sin(theta), std::cos(theta), std::sin(phi) * std::sin(theta));
    return toWorld_ * local;
}

Rgb EnvironmentLight::radiance(Vec3 towards) const {
    if (width_ <= 0) return scale_;
    const Vec3 local = toMap_ * towards;
    double u = std::atan2(local.z, local.x) / (2 * kPi);
    if (u < 0) u += 1;
    const double v = std::acos(std::clamp(local.y, -1.0, 1.0)) / kPi;
    const int col = std::clamp(int(u * width_), 0, width_ - 1);
    const int row = std::clamp(int(v * height_), 0, height_ - 1);
    return texel(col, row) * scale_;
}

double EnvironmentLight::pdf(Vec3 towards) const {
    if (black_) return 0;
    if (width_ <= 0) return kInv4Pi;
    const Vec3 local = toMap_ * towards;
    double u = std::atan2(local.z, local.x) / (2 * kPi);
    if (u < 0) u += 1;
    const double v = std::acos(std::clamp(local.y, -1.0, 1.0)) / kPi;
    const double sinTheta = std::sqrt(std::max(0.0, 1 - local.y * local.y));
    if (!(sinTheta > 0)) return 0;
    const int col = std::clamp(int(u * width_), 0, width_ - 1);
    const int row = std::clamp(int(v * height_), 0, height_ - 1);
    // Density over (u, v) is p * w * h; the Jacobian of (u, v) -> sphere is 2 pi^2 sin(theta).
    return texelProbability_[size_t(row) * width_ + col] * width_ * height_ / (2 * kPi * kPi * sinTheta);
}

LightSample EnvironmentLight::sample(Vec3, float u1, float u2) const {
    const double inf = std::numeric_limits<double>::infinity();
    if (black_) return {{0, 1, 0}, inf, Rgb()};
    if (width_ <= 0) {
        const double z = 1 - 2.0 * u1, r = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * kPi * u2;
        return {{r * std::cos(phi), z, r * std::sin(phi)}, inf, scale_ * float(4 * kPi)};
    }
    double vWithin, uWithin;
    const int row = sampleCdf(rowCdf_.data(), height_, u2, vWithin);
    const int col = sampleCdf(&columnCdf_[size_t(row) * (width_ + 1)], width_, u1, uWithin);
    const double u = (col + uWithin) / width_, v = (row + vWithin) / height_;
    const double sinTheta = std::sin(kPi * v);
    const double p = texelProbability_[size_t(row) * width_ + col];
    if (!(sinTheta > 0) || !(p > 0)) return {{0, 1, 0}, inf, Rgb()};
    const double pdf = p * width_ * height_ / (2 * kPi * kPi * sinTheta);
    return {directionOf(u, v), inf, texel(col, row) * scale_ * float(1.0 / pdf)};
}

LightSample sampleWithPhase(const EnvironmentLight& sky, const Phase& phase, const Vec3& view, float pick, float u1,
                            float u2) {
    const double inf = std::numeric_limits<double>::infinity();
    Vec3 toLight;
    if (pick < 0.5f) {
        const LightSample s = sky.sample(Vec3(), u1, u2);  // a sky's samples do not depend on the point
        if (s.value.isBlack()) return {s.toLight, inf, Rgb()};
        toLight = s.toLight;
    } else {
        toLight = phase.sample(view, 2 * (double(pick) - 0.5), u1, u2);
    }
    const double p = phase.evaluate(dot(toLight, view));
    const double mixture = 0.5 * (sky.pdf(toLight) + p);
    if (!(mixture > 0)) return {toLight, inf, Rgb()};
    return {toLight, inf, sky.radiance(toLight) * float(4 * kPi * p / mixture)};
}

}  // namespace lg
