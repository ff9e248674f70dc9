// How a volume's grid values become optical coefficients and emission: density scale and
// clamp, absorption/scattering per world length per unit density, tint, temperature ramp.
// Immutable value type; every derived quantity is computed once at construction.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "core/math.h"
#include "scene/phase.h"

namespace lg {

class ParamReader;

// Piecewise-linear colour ramp over [0, 1]; clamps to its end colours outside its positions.
class ColorRamp {
public:
    struct Entry {
        float position;
        Rgb color;
    };
    ColorRamp() = default;
    // Parses "p:r,g,b p:r,g,b ..." with strictly increasing positions in [0, 1].
    // Throws InvalidArgument naming `what` and the faulty entry.
    static ColorRamp parse(const std::string& text, const std::string& what);
    explicit ColorRamp(std::vector<Entry> entries) : entries_(std::move(entries)) {}

    Rgb evaluate(float t) const;
    bool isBlack() const;
    const std::vector<Entry>& entries() const { return entries_; }

private:
    std::vector<Entry> entries_;
};

struct Shading {
    float densityScale = 1, densityMax = 100, shadowDensityScale = 1;
    Rgb absorption{0.1f}, scattering{1.5f}, volumeColor{1.0f};
    float emissionScale = 0;
    ColorRamp emissionRamp;
    float temperatureMin = 0, temperatureMax = 1;
    float scatterScale = 1.0f, scatterMaskPower = 1.0f;  // multiple-scattering lookup
    float scatterMaskDensity = 1.0f;  // the primary density at which the lookup's mask reaches 1
    Rgb scatterTint{1.0f};
    bool emissionIsRadiance = false;  // emission_model "opacity": radiance weighted by opacity
    Phase phase;                      // isotropic unless anisotropy / the second lobe say otherwise

    // Derived (see finalize()).
    Rgb extinction;  // absorption + scattering
    Rgb albedo;      // volumeColor * scattering / extinction, 0 where extinction is 0
    bool emits = false;

    // Reads and validates every "shading" parameter.
    static Shading fromParams(const ParamReader& params);
    void finalize();
    // The similarity relation's medium for transport after the first scattering: scattering
    // σ_s (1 − ḡ) with an isotropic phase (forward-peaked scattering acts as less scattering).
    // The same shading when the phase is isotropic.
    Shading reduced() const;

    float primaryDensity(float raw) const { return std::clamp(raw * densityScale, 0.0f, densityMax); }
    float shadowDensity(float raw) const {
        return std::clamp(raw * densityScale * shadowDensityScale, 0.0f, densityMax);
    }
    // Emission for an emission-grid value: per world length, or (emissionIsRadiance) a radiance.
    Rgb emission(float temperature) const {
        const float t = (temperature - temperatureMin) / (temperatureMax - temperatureMin);
        return emissionRamp.evaluate(t) * emissionScale;
    }
};

}  // namespace lg
