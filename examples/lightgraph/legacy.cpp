#include "legacy.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include "cli_support.h"

using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void bad(const std::string& flag, const std::string& why) {
    throw Failure{flag + ": " + why, LG_ERROR_INVALID_ARGUMENT};
}

double parseNumber(const std::string& flag, const std::string& text) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
        bad(flag, "'" + text + "' is not a number");
    return v;
}

int parseInt(const std::string& flag, const std::string& text) {
    const double v = parseNumber(flag, text);
    if (v != std::floor(v) || std::fabs(v) > 2147483647.0) bad(flag, "'" + text + "' is not an integer");
    return int(v);
}

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> parts;
    size_t start = 0;
    for (;;) {
        const size_t at = text.find(separator, start);
        parts.push_back(text.substr(start, at == std::string::npos ? std::string::npos : at - start));
        if (at == std::string::npos) return parts;
        start = at + 1;
    }
}

// One number (broadcast) or exactly three, comma-separated (the original read past the end
// with two, SPEC §8 U3).
struct Vec {
    double x = 0, y = 0, z = 0;
};
Vec parseVec(const std::string& flag, const std::string& text) {
    const std::vector<std::string> parts = split(text, ',');
    if (parts.size() == 1) {
        const double v = parseNumber(flag, parts[0]);
        return {v, v, v};
    }
    if (parts.size() != 3) bad(flag, "'" + text + "' needs one or three comma-separated numbers");
    return {parseNumber(flag, parts[0]), parseNumber(flag, parts[1]), parseNumber(flag, parts[2])};
}

json toJson(const Vec& v) { return json::array({v.x, v.y, v.z}); }

// Right-handed rotations in degrees, as 3x3 matrices acting on column vectors.
struct Mat {
    double m[3][3];
    Vec operator*(const Vec& v) const {
        return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
                m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
    }
    Mat operator*(const Mat& b) const {
        Mat r{};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                for (int k = 0; k < 3; ++k) r.m[i][j] += m[i][k] * b.m[k][j];
        return r;
    }
};
Mat rotation(int axis, double degrees) {
    const double c = std::cos(degrees * kPi / 180), s = std::sin(degrees * kPi / 180);
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    Mat r{};
    r.m[axis][axis] = 1;
    r.m[a][a] = c;
    r.m[a][b] = -s;
    r.m[b][a] = s;
    r.m[b][b] = c;
    return r;
}
// Euler triple: X first, then Y, then Z.
Mat euler(const Vec& d) { return rotation(2, d.z) * rotation(1, d.y) * rotation(0, d.x); }

struct Settings {
    std::string vdbIn, exrOut;
    Vec camPos, camRot;
    double camYRot = 0, focal = 50, primaryStep = 1, shadowStep = 3, cutoff = 0.005;
    int width = 960, height = 540, samples = 1, iterations = 10, gridFactor = 4, pointsPerKernel = 3;
    double densityScale = 1, densityMax = 100, shadowDensityScale = 1, scatterDensityScale = 0.35,
           scatterDensityMin = 0.025, emissionScale = 0, scatterScale = 4, maskPower = 0.25;
    Vec absorption{0.1, 0.1, 0.1}, scattering{1.5, 1.5, 1.5}, volumeColor{1, 1, 1};
    std::string ramp, rampMin = "0", rampMax = "1";
    std::vector<json> lights;
    bool verbose = false, geoDump = false;
    bool printScene = false;  // --print-scene: write the equivalent scene file to stdout instead
};

// dir:ψ:R,G,B:I:rx,ry,rz (SPEC §5.1) or env:ψ:R,G,B:I:S:path (§5.2), mapped to our lights.
json parseLight(const std::string& text) {
    const std::vector<std::string> f = split(text, ':');
    const std::string flag = "-light " + text;
    if (f[0] == "dir") {
        if (f.size() != 5) bad(flag, "expected dir:turntable:R,G,B:intensity:rx,ry,rz");
        const double turntable = parseNumber(flag, f[1]);
        const Vec direction = rotation(1, turntable) * (euler(parseVec(flag, f[4])) * Vec{0, 0, -1});
        // The original has no 1/(4π) phase factor: our irradiance is 4π times its intensity.
        return {{"type", "distant"}, {"direction", toJson(direction)}, {"color", toJson(parseVec(flag, f[2]))},
                {"intensity", 4 * kPi * parseNumber(flag, f[3])}};
    }
    if (f[0] == "env") {
        if (f.size() < 6) bad(flag, "expected env:turntable:R,G,B:intensity:samples:path.exr");
        std::string path = f[5];
        for (size_t i = 6; i < f.size(); ++i) path += ":" + f[i];
        const int samples = parseInt(flag, f[4]);
        if (samples < 1) bad(flag, "the sample count must be at least 1");
        // Its constant map of value c acted as radiance c: our map radiance, importance-sampled
        // with the pdf divided out (SPEC §8 B3 fixed).
        return {{"type", "environment"}, {"map", path}, {"color", toJson(parseVec(flag, f[2]))},
                {"intensity", parseNumber(flag, f[3])}, {"rotation", json::array({0, parseNumber(flag, f[1]), 0})},
                {"samples", samples}};
    }
    bad(flag, "'" + f[0] + "' is not a light type (dir or env)");
}

// p0,p1,.../r,g,b:r,g,b:.../θin/θout -> our "p:r,g,b ..." ramp and temperature range.
void parseRamp(Settings& s, const std::string& text) {
    const std::string flag = "-tempColorRamp";
    const std::vector<std::string> parts = split(text, '/');
    if (parts.size() != 4) bad(flag, "expected positions/colours/in/out, e.g. 0,1/0,0,0:1,0.5,0/0.35/1.5");
    const std::vector<std::string> positions = split(parts[0], ','), colours = split(parts[1], ':');
    if (positions.size() != colours.size())
        bad(flag, std::to_string(positions.size()) + " positions but " + std::to_string(colours.size()) + " colours");
    std::string ramp;
    double previous = -1;
    for (size_t i = 0; i < positions.size(); ++i) {
        const double p = parseNumber(flag, positions[i]);
        if (p <= previous) bad(flag, "positions must increase strictly (" + positions[i] + " after " + positions[i - 1] + ")");
        if (p < 0 || p > 1) bad(flag, "position " + positions[i] + " is outside [0, 1]");
        previous = p;
        const Vec c = parseVec(flag, colours[i]);
        char entry[160];
        std::snprintf(entry, sizeof entry, "%s%.9g:%.9g,%.9g,%.9g", i ? " " : "", p, c.x, c.y, c.z);
        ramp += entry;
    }
    const double in = parseNumber(flag, parts[2]), out = parseNumber(flag, parts[3]);
    if (!(out > in)) bad(flag, "the out temperature must exceed the in temperature");
    s.ramp = ramp;
    s.rampMin = parts[2];
    s.rampMax = parts[3];
}

Settings parse(const std::vector<std::string>& args) {
    Settings s;
    using Setter = std::function<void(const std::string& flag, const std::string& value)>;
    const std::map<std::string, Setter> valued = {
        {"-vdbIn", [&](auto&, auto& v) { s.vdbIn = v; }},
        {"-exrOut", [&](auto&, auto& v) { s.exrOut = v; }},
        {"-camPos", [&](auto& f, auto& v) { s.camPos = parseVec(f, v); }},
        {"-camRot", [&](auto& f, auto& v) { s.camRot = parseVec(f, v); }},
        {"-camYRot", [&](auto& f, auto& v) { s.camYRot = parseNumber(f, v); }},
        {"-resWidth", [&](auto& f, auto& v) { s.width = parseInt(f, v); }},
        {"-resHeight", [&](auto& f, auto& v) { s.height = parseInt(f, v); }},
        {"-focal", [&](auto& f, auto& v) { s.focal = parseNumber(f, v); }},
        {"-samples", [&](auto& f, auto& v) { s.samples = parseInt(f, v); }},
        {"-primaryStep", [&](auto& f, auto& v) { s.primaryStep = parseNumber(f, v); }},
        {"-shadowStep", [&](auto& f, auto& v) { s.shadowStep = parseNumber(f, v); }},
        {"-cutoff", [&](auto& f, auto& v) { s.cutoff = parseNumber(f, v); }},
        {"-light", [&](auto&, auto& v) { s.lights.push_back(parseLight(v)); }},
        {"-iter", [&](auto& f, auto& v) { s.iterations = parseInt(f, v); }},
        {"-scatterGridResFactor", [&](auto& f, auto& v) { s.gridFactor = parseInt(f, v); }},
        {"-ptsPerKernel", [&](auto& f, auto& v) { s.pointsPerKernel = parseInt(f, v); }},
        {"-densityScale", [&](auto& f, auto& v) { s.densityScale = parseNumber(f, v); }},
        {"-densityMax", [&](auto& f, auto& v) { s.densityMax = parseNumber(f, v); }},
        {"-shadowDensityScale", [&](auto& f, auto& v) { s.shadowDensityScale = parseNumber(f, v); }},
        {"-scatterDensityScale", [&](auto& f, auto& v) { s.scatterDensityScale = parseNumber(f, v); }},
        {"-scatterDensityMin", [&](auto& f, auto& v) { s.scatterDensityMin = parseNumber(f, v); }},
        {"-absorption", [&](auto& f, auto& v) { s.absorption = parseVec(f, v); }},
        {"-scattering", [&](auto& f, auto& v) { s.scattering = parseVec(f, v); }},
        {"-volumeColor", [&](auto& f, auto& v) { s.volumeColor = parseVec(f, v); }},
        {"-emissionScale", [&](auto& f, auto& v) { s.emissionScale = parseNumber(f, v); }},
        {"-scatterScale", [&](auto& f, auto& v) { s.scatterScale = parseNumber(f, v); }},
        {"-scatterDensityMaskPower", [&](auto& f, auto& v) { s.maskPower = parseNumber(f, v); }},
        {"-tempColorRamp", [&](auto&, auto& v) { parseRamp(s, v); }},
    };
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a.empty() || a[0] != '-') continue;  // as the original: plain words are ignored
        if (a == "-v") {
            s.verbose = true;
        } else if (a == "-geoDump") {
            s.geoDump = true;
        } else if (a == "--print-scene") {
            s.printScene = true;
        } else if (const auto it = valued.find(a); it != valued.end()) {
            if (i + 1 >= args.size()) bad(a, "needs a value");  // the original read past argv (U2)
            it->second(a, args[++i]);
        } else {
            bad(a, "is not a valid option");
        }
    }
    if (s.vdbIn.empty()) bad("-vdbIn", "is required");
    if (s.exrOut.empty()) {  // foo.vdb -> foo.exr
        const size_t dot = s.vdbIn.find_last_of('.'), slash = s.vdbIn.find_last_of('/');
        s.exrOut = (dot == std::string::npos || (slash != std::string::npos && dot < slash) ? s.vdbIn : s.vdbIn.substr(0, dot)) + ".exr";
    }
    std::string ext = s.exrOut.size() >= 4 ? s.exrOut.substr(s.exrOut.size() - 4) : "";
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".exr") bad("-exrOut", "'" + s.exrOut + "' must end in .exr");  // checked before rendering (U21)
    if (s.samples < 1) bad("-samples", "must be at least 1");
    if (s.iterations < 1) bad("-iter", "must be at least 1");
    return s;
}

// What the mapping needs of the density grid: its voxel size (the original's coefficients are
// per voxel) and the share of its bounding box its active voxels fill (its darts fell in the box).
struct DensityGrid {
    double voxelSize = 0, activeFraction = 1;
};
DensityGrid densityGridOf(const std::string& path) {
    Context context;
    check(lg_context_create(context.out()));
    lg_vdb_info* info = nullptr;
    check(lg_vdb_inspect(context.get(), path.c_str(), &info), "-vdbIn");
    size_t count = 0;
    lg_vdb_info_grid_count(info, &count);
    DensityGrid g;
    for (size_t i = 0; i < count; ++i) {
        const char* name;
        uint64_t active;
        double size, lo[3], hi[3];
        lg_vdb_info_grid(info, i, &name, nullptr, &active, &size, lo, hi, nullptr, nullptr);
        if (std::string(name) != "density") continue;
        g.voxelSize = size;
        double box = 1;
        for (int a = 0; a < 3; ++a) box *= std::max(hi[a] - lo[a], size);
        g.activeFraction = std::clamp(double(active) * size * size * size / box, 1e-6, 1.0);
    }
    lg_vdb_info_release(info);
    if (!(g.voxelSize > 0)) bad("-vdbIn", "'" + path + "' has no grid named 'density'");
    return g;
}

// The original threw 10^6 darts per graph into the box of the active voxels: its nearly
// saturated packing puts relatively more vertices in thin wisps than a sparser throw does, and
// the box reaches the thin shell around active voxels that ours (in active voxels) does not.
constexpr double kOriginalDarts = 1e6;
constexpr int kOriginalPoints = 750;

json toScene(const Settings& s) {
    const DensityGrid grid = densityGridOf(s.vdbIn);
    const double h = grid.voxelSize;
    const int darts = int(std::lround(kOriginalDarts / kOriginalPoints));
    // Per-voxel optical depth σ ρ Δ_voxels = σ (ρ/h) Δ_world: the density scale, its clamp and
    // the scatter-density floor all take a 1/h.
    const double alpha[3] = {s.volumeColor.x * s.scattering.x / (s.scattering.x + s.absorption.x),
                             s.volumeColor.y * s.scattering.y / (s.scattering.y + s.absorption.y),
                             s.volumeColor.z * s.scattering.z / (s.scattering.z + s.absorption.z)};
    const double sigma[3] = {s.scattering.x, s.scattering.y, s.scattering.z};
    json tint = json::array();
    for (int c = 0; c < 3; ++c)  // the original's MS term: M / σ_s instead of our M · albedo / (4π)
        tint.push_back(sigma[c] > 0 && alpha[c] > 0 ? 1.0 / (sigma[c] * alpha[c]) : 0.0);
    json shading = {{"density_scale", s.densityScale / h},
                    {"density_max", s.densityMax / h},
                    {"shadow_density_scale", s.shadowDensityScale},
                    {"absorption", toJson(s.absorption)},
                    {"scattering", toJson(s.scattering)},
                    {"volume_color", toJson(s.volumeColor)},
                    {"emission_scale", s.emissionScale},
                    {"emission_model", "opacity"},
                    {"emission_ramp", s.ramp.empty() ? "0:0,0,0" : s.ramp},
                    {"emission_temperature_min", parseNumber("-tempColorRamp", s.rampMin)},
                    {"emission_temperature_max", parseNumber("-tempColorRamp", s.rampMax)},
                    {"scatter_scale", s.scatterScale},
                    {"scatter_mask_power", s.maskPower},
                    {"scatter_mask_density", 1 / h},  // its mask is of the per-voxel density
                    {"scatter_tint", tint}};
    // Camera: the original's Euler rotation and turntable, as a pure turntable (SPEC §8 B12).
    const Mat turntable = rotation(1, s.camYRot);
    const Mat orientation = turntable * euler(s.camRot);
    const Vec eye = turntable * s.camPos, forward = orientation * Vec{0, 0, -1}, up = orientation * Vec{0, 1, 0};
    json camera = {{"position", toJson(eye)},
                   {"look_at", json::array({eye.x + forward.x, eye.y + forward.y, eye.z + forward.z})},
                   {"up", toJson(up)},
                   {"focal_length", s.focal}};
    json render = {{"width", s.width},         {"height", s.height},          {"samples", s.samples},
                   {"primary_step", s.primaryStep}, {"shadow_step", s.shadowStep}, {"cutoff", s.cutoff},
                   {"quadrature", "legacy"}};
    json ms = {{"graph",
                {{"iterations", s.iterations},
                 {"step", s.shadowStep},
                 {"scatter_density_scale", s.scatterDensityScale},
                 {"scatter_density_min", s.scatterDensityMin / h},
                 {"darts_per_point", darts},
                 {"dart_region", "box"},
                 {"edge_order", "index"},
                 {"spacing_update", "ratio"},
                 {"quadrature", "legacy"}}},
               {"bake", {{"grid_factor", s.gridFactor}, {"points_per_kernel", s.pointsPerKernel},
                         {"energy_model", "conserve"}, {"quadrature", "legacy"}, {"cutoff", s.cutoff}}}};
    return {{"volume", {{"file", s.vdbIn}}}, {"shading", shading}, {"lights", s.lights},     {"camera", camera},
            {"render", render},              {"multiple_scattering", ms}, {"output", {{"exr", s.exrOut}, {"aov_naming", "legacy"}}}};
}

const char* kLegacyFlags[] = {"-vdbIn", "-exrOut", "-camPos", "-camRot", "-camYRot", "-resWidth", "-resHeight",
                              "-focal", "-samples", "-primaryStep", "-shadowStep", "-cutoff", "-light", "-iter",
                              "-scatterGridResFactor", "-ptsPerKernel", "-densityScale", "-densityMax",
                              "-shadowDensityScale", "-scatterDensityScale", "-scatterDensityMin", "-absorption",
                              "-scattering", "-volumeColor", "-emissionScale", "-scatterScale",
                              "-scatterDensityMaskPower", "-tempColorRamp", "-geoDump"};

}  // namespace

nlohmann::json legacyScene(const std::vector<std::string>& args) { return toScene(parse(args)); }

bool isLegacyCommandLine(const std::vector<std::string>& args) {
    for (const std::string& a : args)
        for (const char* flag : kLegacyFlags)
            if (a == flag) return true;
    return false;
}

int runLegacy(const std::vector<std::string>& args) {
    try {
        const Settings settings = parse(args);
        if (settings.printScene) {
            std::printf("%s\n", toScene(settings).dump(2).c_str());
            return 0;
        }
        CommonOptions common;
        common.verbose = settings.verbose;
        common.quiet = !settings.verbose;
        RenderOptions options;
        if (settings.geoDump) {
            options.graphDumpDir = "geoDump";
            mkdir(options.graphDumpDir.c_str(), 0755);
        }
        return renderScene(toScene(settings), "command line", "", options, common);
    } catch (const Failure& f) {
        std::fprintf(stderr, "lightgraph render: %s\n", f.message.c_str());
        return exitCodeFor(f.status);
    } catch (const std::exception& e) {
        return reportUnexpected(e, "render");
    }
}
