#include "scene/shading.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/error.h"
#include "core/params.h"

namespace lg {

namespace {

bool parseFloat(const std::string& text, float& out) {
    if (text.empty()) return false;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || !std::isfinite(v)) return false;
    out = float(v);
    return true;
}

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> parts;
    std::string current;
    for (char c : text) {
        if (c == separator) {
            parts.push_back(current);
            current.clear();
        } else {
            current += c;
        }
    }
    parts.push_back(current);
    return parts;
}

}  // namespace

ColorRamp ColorRamp::parse(const std::string& text, const std::string& what) {
    std::istringstream words(text);
    std::vector<Entry> entries;
    std::string word;
    while (words >> word) {
        const auto bad = [&](const std::string& why) {
            fail(Status::InvalidArgument, what + ": entry '" + word + "' " + why +
                                              " (expected 'position:r,g,b')");
        };
        const size_t colon = word.find(':');
        if (colon == std::string::npos) bad("has no ':'");
        Entry entry{};
        if (!parseFloat(word.substr(0, colon), entry.position)) bad("has a malformed position");
        if (entry.position < 0 || entry.position > 1) bad("has a position outside [0, 1]");
        const std::vector<std::string> rgb = split(word.substr(colon + 1), ',');
        if (rgb.size() != 3) bad("needs exactly three colour components");
        for (int c = 0; c < 3; ++c) {
            if (!parseFloat(rgb[c], entry.color[c])) bad("has a malformed colour component");
            if (entry.color[c] < 0) bad("has a negative colour component");
        }
        if (!entries.empty() && !(entry.position > entries.back().position))
            bad("is not after the previous position (positions must increase strictly)");
        entries.push_back(entry);
    }
    if (entries.empty()) fail(Status::InvalidArgument, what + " is empty");
    return ColorRamp(std::move(entries));
}

Rgb ColorRamp::evaluate(float t) const {
    if (entries_.empty()) return Rgb();
    if (!(t > entries_.front().position)) return entries_.front().color;  // also catches NaN
    if (t >= entries_.back().position) return entries_.back().color;
    size_t next = 1;
    while (entries_[next].position <= t) ++next;
    const Entry& a = entries_[next - 1];
    const Entry& b = entries_[next];
    const float w = (t - a.position) / (b.position - a.position);
    return a.color * (1 - w) + b.color * w;
}

bool ColorRamp::isBlack() const {
    for (const Entry& e : entries_)
        if (!e.color.isBlack()) return false;
    return true;
}

Shading Shading::fromParams(const ParamReader& params) {
    Shading s;
    s.densityScale = float(params.getFloat("density_scale"));
    s.densityMax = float(params.getFloat("density_max"));
    s.shadowDensityScale = float(params.getFloat("shadow_density_scale"));
    s.absorption = toRgb(params.getFloat3("absorption"));
    s.scattering = toRgb(params.getFloat3("scattering"));
    s.volumeColor = toRgb(params.getFloat3("volume_color"));
    s.emissionScale = float(params.getFloat("emission_scale"));
    s.emissionRamp = ColorRamp::parse(params.getString("emission_ramp"), "parameter 'emission_ramp'");
    s.temperatureMin = float(params.getFloat("emission_temperature_min"));
    s.temperatureMax = float(params.getFloat("emission_temperature_max"));
    s.scatterScale = float(params.getFloat("scatter_scale"));
    s.scatterMaskPower = float(params.getFloat("scatter_mask_power"));
    s.scatterMaskDensity = float(params.getFloat("scatter_mask_density"));
    s.scatterTint = toRgb(params.getFloat3("scatter_tint"));
    const std::string model = params.getString("emission_model");
    if (model != "per_length" && model != "opacity")
        fail(Status::InvalidArgument, "parameter 'emission_model' is '" + model + "'; expected per_length or opacity");
    s.emissionIsRadiance = model == "opacity";
    s.phase.forward = params.getFloat("anisotropy");
    s.phase.back = params.getFloat("anisotropy_back");
    s.phase.backWeight = params.getFloat("anisotropy_back_weight");
    if (!(s.temperatureMax > s.temperatureMin))
        fail(Status::InvalidArgument,
             "parameter 'emission_temperature_max' (" + std::to_string(s.temperatureMax) +
                 ") must exceed 'emission_temperature_min' (" + std::to_string(s.temperatureMin) + ")");
    s.finalize();
    return s;
}

Shading Shading::reduced() const {
    if (phase.isotropic()) return *this;
    Shading out = *this;
    out.scattering = scattering * float(1 - phase.meanCosine());
    out.phase = Phase();
    out.finalize();
    return out;
}

void Shading::finalize() {
    extinction = absorption + scattering;
    for (int c = 0; c < 3; ++c)
        albedo[c] = extinction[c] > 0 ? volumeColor[c] * scattering[c] / extinction[c] : 0.0f;
    emits = emissionScale > 0 && !emissionRamp.isBlack();
}

}  // namespace lg
