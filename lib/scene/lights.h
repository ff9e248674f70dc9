// Lights seen from a point in the volume. A sample returns the unit direction towards the
// light, the distance to it, and the incident radiance already divided by the sampling pdf,
// so the average of `value` over samples estimates the irradiance-weighted integral
// ∫ L(ω) V(ω) dω that the phase function then weights. Immutable and thread-safe.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "core/hash.h"
#include "core/math.h"
#include "scene/phase.h"

namespace lg {

struct LightSample {
    Vec3 toLight;     // unit direction from the shading point towards the light
    double distance;  // to the light (infinity for distant and environment lights)
    Rgb value;        // radiance / pdf (for delta lights: the irradiance at the point)
};

class Light {
public:
    virtual ~Light() = default;
    // Samples per shading point (1 for delta lights).
    virtual int samples() const { return 1; }
    // `u1`, `u2` are uniform in [0, 1) (ignored by delta lights).
    virtual LightSample sample(Vec3 point, float u1, float u2) const = 0;
    // True when the light can never contribute (black colour or zero intensity).
    virtual bool isBlack() const = 0;
    // Adds everything that defines the light (its kind, geometry, colour, map) to `h`.
    virtual void fingerprint(Hasher& h) const = 0;
};

class DistantLight final : public Light {
public:
    // `direction`: the direction light travels (need not be normalised; not zero).
    DistantLight(Vec3 direction, Rgb irradiance);
    LightSample sample(Vec3, float, float) const override {
        return {toLight_, std::numeric_limits<double>::infinity(), irradiance_};
    }
    bool isBlack() const override { return irradiance_.isBlack(); }
    void fingerprint(Hasher& h) const override { h.add('d').add(toLight_).add(irradiance_); }

private:
    Vec3 toLight_;
    Rgb irradiance_;
};

// An isotropic point light of radiant intensity `intensity`: irradiance intensity / d^2.
class PointLight final : public Light {
public:
    PointLight(Vec3 position, Rgb intensity) : position_(position), intensity_(intensity) {}
    LightSample sample(Vec3 point, float, float) const override;
    bool isBlack() const override { return intensity_.isBlack(); }
    void fingerprint(Hasher& h) const override { h.add('p').add(position_).add(intensity_); }

private:
    Vec3 position_;
    Rgb intensity_;
};

// Lat-long radiance map (row 0 at +Y; column u = 0 towards +X, u = 0.25 towards +Z), scaled by
// `scale` and rotated by `rotation`; importance-sampled by luminance x sin(theta) with the pdf
// divided out. Without a map (width 0) it is a constant radiance `scale`, sampled uniformly.
class EnvironmentLight final : public Light {
public:
    EnvironmentLight(int width, int height, std::vector<float> rgb, Rgb scale, Mat3 rotation,
                     int samples);
    int samples() const override { return samples_; }
    LightSample sample(Vec3 point, float u1, float u2) const override;
    bool isBlack() const override { return black_; }
    void fingerprint(Hasher& h) const override;

    // Radiance arriving from world direction `towards` (unit), and the pdf of sampling it.
    Rgb radiance(Vec3 towards) const;
    double pdf(Vec3 towards) const;
    // ∫ L(ω) dω over the sphere, exactly (the map's texels are constant over their solid angles).
    const Rgb& integral() const { return integral_; }

private:
    Rgb texel(int column, int row) const;
    Vec3 directionOf(double u, double v) const;

    int width_, height_;
    std::vector<float> rgb_;
    Rgb scale_;
    Mat3 toWorld_, toMap_;
    int samples_;
    bool black_ = false;
    Rgb integral_;
    // Piecewise-constant 2D distribution: row marginal CDF and per-row conditional CDFs.
    std::vector<double> rowCdf_, columnCdf_;  // (height+1), height*(width+1)
    std::vector<double> texelProbability_;    // width*height, sums to 1
};

// One sample of ∫ L(ω) 4π p(ω · view) dω from an environment light (value: that integrand over
// the sample's density; distance infinite), for a phase p that is not isotropic: by one-sample
// multiple importance sampling, the sky's own sampling or the phase's with chance ½ each (`pick`
// chooses; u1, u2 as in sample), the balance heuristic's value L 4π p / (½ pdf_sky + ½ p). The
// sky's sampling alone meets the narrow lobe of a forward phase by chance, in a few samples that
// carry up to (1 + g) / (1 − g)² times the mean (190 at g = 0.9): speckled single scattering.
LightSample sampleWithPhase(const EnvironmentLight& sky, const Phase& phase, const Vec3& view, float pick, float u1,
                            float u2);

}  // namespace lg
