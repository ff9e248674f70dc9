#include "volume/procedural.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <tbb/parallel_for.h>

#include "core/math.h"
#include "core/rng.h"

namespace lg {

namespace {

// Gradient noise (Perlin's improved noise with hashed gradients), roughly in [-1, 1].
class GradientNoise {
public:
    explicit GradientNoise(uint32_t seed) : seed_(mix64(uint64_t(seed) + 1)) {}

    double operator()(Vec3 p) const {
        const int ix = int(std::floor(p.x)), iy = int(std::floor(p.y)), iz = int(std::floor(p.z));
        const double fx = p.x - ix, fy = p.y - iy, fz = p.z - iz;
        const double u = fade(fx), v = fade(fy), w = fade(fz);
        double corner[8];
        for (int c = 0; c < 8; ++c) {
            const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
            corner[c] = gradient(ix + dx, iy + dy, iz + dz, fx - dx, fy - dy, fz - dz);
        }
        const double x00 = lerp(corner[0], corner[1], u), x10 = lerp(corner[2], corner[3], u);
        const double x01 = lerp(corner[4], corner[5], u), x11 = lerp(corner[6], corner[7], u);
        return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w);
    }

    // Fractal sum of `octaves` octaves, lacunarity 2, gain 0.5.
    double fbm(Vec3 p, int octaves) const {
        double sum = 0, amplitude = 0.5, norm = 0;
        for (int o = 0; o < octaves; ++o) {
            sum += amplitude * (*this)(p);
            norm += amplitude;
            p = p * 2.0 + Vec3(17.3, -4.1, 9.7);  // offset so octaves do not align at the origin
            amplitude *= 0.5;
        }
        return sum / norm;
    }

private:
    static double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
    static double lerp(double a, double b, double t) { return a + t * (b - a); }

    double gradient(int x, int y, int z, double dx, double dy, double dz) const {
        const uint64_t h = mix64(seed_ ^ (uint64_t(uint32_t(x)) * 0x9E3779B1ULL) ^
                                 (uint64_t(uint32_t(y)) << 21) ^ (uint64_t(uint32_t(z)) << 42));
        switch (h & 15) {  // the 12 cube-edge gradients, 4 repeated (Perlin 2002)
            case 0: case 12: return dx + dy;
            case 1: case 13: return -dx + dy;
            case 2: return dx - dy;
            case 3: return -dx - dy;
            case 4: return dx + dz;
            case 5: return -dx + dz;
            case 6: return dx - dz;
            case 7: return -dx - dz;
            case 8: return dy + dz;
            case 9: case 14: return -dy + dz;
            case 10: return dy - dz;
            default: return -dy - dz;
        }
    }

    uint64_t seed_;
};

struct Blob {
    Vec3 centre;
    double radius;
};

// Cumulus silhouette: a wide base of blobs with towers above, inside the [-1, 1]^3 cube.
const Blob kBlobs[] = {
    {{0.0, -0.15, 0.0}, 0.55},   {{-0.42, -0.25, 0.1}, 0.4},  {{0.45, -0.28, -0.05}, 0.38},
    {{0.1, 0.2, 0.05}, 0.42},    {{-0.2, 0.35, -0.1}, 0.3},   {{0.3, 0.1, 0.25}, 0.3},
    {{0.05, -0.3, -0.38}, 0.32}, {{-0.1, -0.3, 0.4}, 0.3},
};

double cloudDensity(const GradientNoise& noise, Vec3 p) {
    constexpr double kDetail = 0.55, kBias = 0.05;
    double shape = -1e9;
    for (const Blob& b : kBlobs) shape = std::max(shape, 1.0 - length(p - b.centre) / b.radius);
    // Far outside every blob even the strongest detail (|fbm| < 1.2) cannot reach density.
    if (shape + 1.2 * kDetail - kBias <= 0) return 0;
    // Flat base: fade out below y = -0.5.
    const double base = std::clamp((p.y + 0.62) / 0.12, 0.0, 1.0);
    const double detail = noise.fbm(p * 3.0, 5);
    const double d = (shape + kDetail * detail - kBias) * base;
    return std::clamp(d * 3.0, 0.0, 1.0);
}

}  // namespace

std::shared_ptr<const Volume> createProceduralCloud(int resolution, uint32_t seed) {
    const int n = resolution;
    const double h = 2.0 / n;
    const Vec3 origin(-1 + 0.5 * h, -1 + 0.5 * h, -1 + 0.5 * h);
    std::vector<float> density(size_t(n) * n * n);
    const GradientNoise noise(seed);
    tbb::parallel_for(0, n, [&](int k) {
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const Vec3 p = origin + Vec3(i, j, k) * h;
                density[size_t(i) + size_t(n) * (size_t(j) + size_t(n) * size_t(k))] =
                    float(cloudDensity(noise, p));
            }
    });
    return createDenseVolume(density.data(), nullptr, n, n, n, h, origin,
                             "procedural cloud (resolution " + std::to_string(n) + ", seed " +
                                 std::to_string(seed) + ")");
}

}  // namespace lg
