#include "image/color.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <OpenColorIO/OpenColorIO.h>

#include "core/error.h"

namespace OCIO = OCIO_NAMESPACE;

namespace lg {

namespace {

// Scene-linear Rec.709 in, sRGB display out. OCIO 2.1 has no built-in configs, so we ship this
// one; it mirrors the "Standard" view of common configs (the sRGB curve, clipped). The aliases
// are the ACES configs' names for the same spaces, so that a scene naming "lin_srgb" or
// "srgb_tx" means the same under either.
const char* const kBuiltinConfig = R"(ocio_profile_version: 2.1
name: lightgraph-builtin
description: LightGraph built-in config - linear Rec.709 (sRGB primaries) scene, sRGB display.
search_path: ""
roles:
  default: Linear Rec.709
  reference: Linear Rec.709
  scene_linear: Linear Rec.709
  rendering: Linear Rec.709
  data: Raw
  color_picking: sRGB
  color_timing: sRGB
  compositing_log: sRGB
  texture_paint: sRGB
  matte_paint: sRGB
file_rules:
  - !<Rule> {name: Default, colorspace: default}
displays:
  sRGB:
    - !<View> {name: Standard, colorspace: sRGB}
    - !<View> {name: Raw, colorspace: Raw}
active_displays: [sRGB]
active_views: [Standard, Raw]
colorspaces:
  - !<ColorSpace>
    name: Linear Rec.709
    aliases: [lin_rec709, lin_srgb, Linear Rec.709 (sRGB)]
    family: Linear
    encoding: scene-linear
    bitdepth: 32f
    description: Scene-linear light with Rec.709 / sRGB primaries.
  - !<ColorSpace>
    name: sRGB
    aliases: [srgb_tx, sRGB - Texture]
    family: Display
    encoding: sdr-video
    bitdepth: 32f
    description: The sRGB encoding (IEC 61966-2-1 piecewise curve) of Rec.709 primaries.
    from_scene_reference: !<ExponentWithLinearTransform> {gamma: 2.4, offset: 0.055, direction: inverse}
  - !<ColorSpace>
    name: Raw
    aliases: [Utility - Raw]
    family: Data
    isdata: true
    bitdepth: 32f
    description: Values passed through untouched.
)";

constexpr uintmax_t kMaxConfigBytes = uintmax_t(64) << 20;

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string joined(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "'" : ", '") + n + "'";
    return out.empty() ? "none" : out;
}

// The standard linear spaces by the names and aliases configs give them (lower case), with their
// primaries' and white's xy.
struct StandardSpace {
    std::vector<const char*> names;
    std::array<float, 8> xy;
};
const std::vector<StandardSpace>& standardSpaces() {
    static const std::vector<StandardSpace> spaces = {
        {{"linear rec.709", "linear rec.709 (srgb)", "lin_rec709", "lin_srgb", "lin_rec709_srgb", "linear srgb",
          "utility - linear - srgb", "utility - linear - rec.709", "scene-linear rec.709-srgb"},
         {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f}},
        {{"acescg", "lin_ap1", "aces - acescg"},
         {0.713f, 0.293f, 0.165f, 0.830f, 0.128f, 0.044f, 0.32168f, 0.33767f}},
        {{"aces2065-1", "aces2065_1", "lin_ap0", "aces - aces2065-1"},
         {0.7347f, 0.2653f, 0.0f, 1.0f, 0.0001f, -0.0770f, 0.32168f, 0.33767f}},
        {{"linear p3-d65", "lin_p3d65", "utility - linear - p3-d65"},
         {0.680f, 0.320f, 0.265f, 0.690f, 0.150f, 0.060f, 0.3127f, 0.3290f}},
        {{"linear rec.2020", "lin_rec2020", "utility - linear - rec.2020"},
         {0.708f, 0.292f, 0.170f, 0.797f, 0.131f, 0.046f, 0.3127f, 0.3290f}},
    };
    return spaces;
}

// What OpenImageIO calls an sRGB-encoded file, and the names configs give that encoding.
const std::vector<const char*> kSrgbTextureNames = {"sRGB - Texture", "srgb_tx", "Utility - sRGB - Texture",
                                                    "Input - Generic - sRGB - Texture", "sRGB"};

}  // namespace

struct ColorConfig::Impl {
    OCIO::ConstConfigRcPtr config;
    std::vector<std::string> spaces, displays, looks;
    std::vector<std::vector<std::string>> views;  // of each display
    std::string defaultDisplay;

    void listNames() {
        for (int i = 0; i < config->getNumColorSpaces(); ++i) spaces.push_back(config->getColorSpaceNameByIndex(i));
        for (int i = 0; i < config->getNumLooks(); ++i) looks.push_back(config->getLookNameByIndex(i));
        for (int i = 0; i < config->getNumDisplays(); ++i) {
            displays.push_back(config->getDisplay(i));
            views.emplace_back();
            for (int v = 0; v < config->getNumViews(config->getDisplay(i)); ++v)
                views.back().push_back(config->getView(config->getDisplay(i), v));
        }
        defaultDisplay = config->getDefaultDisplay();
    }

    OCIO::ConstCPUProcessorRcPtr processor(const std::string& from, const std::string& to) const {
        return config->getProcessor(from.c_str(), to.c_str())->getDefaultCPUProcessor();
    }
};

// OCIO reports a bad config or transform as its Exception: ours names what was being done.
template <typename F>
auto withOcio(const std::string& what, F&& f) {
    try {
        return f();
    } catch (const OCIO::Exception& e) {
        fail(Status::InvalidArgument, "OpenColorIO, " + what + ": " + e.what());
    }
}

std::shared_ptr<const ColorConfig> ColorConfig::builtin() {
    static const std::shared_ptr<const ColorConfig> config = create("");
    return config;
}

std::shared_ptr<const ColorConfig> ColorConfig::load(const std::string& path) {
    if (!path.empty()) return create(path);
    const char* env = std::getenv("OCIO");
    return env && *env ? create(env) : builtin();
}

std::shared_ptr<const ColorConfig> ColorConfig::create(const std::string& path) {
    auto impl = std::make_shared<Impl>();
    std::shared_ptr<ColorConfig> out(new ColorConfig());
    out->source_ = path.empty() ? "built-in" : path;
    try {
        if (path.empty()) {
            std::istringstream text(kBuiltinConfig);
            impl->config = OCIO::Config::CreateFromStream(text);
        } else {
            // A device or a pipe would be read forever, and a config is a few KB of text.
            std::error_code error;
            if (!std::ifstream(path)) fail(Status::Io, "cannot open the OpenColorIO config '" + path + "'");
            if (!std::filesystem::is_regular_file(path, error))
                fail(Status::Io, "the OpenColorIO config '" + path + "' is not a regular file");
            if (std::filesystem::file_size(path, error) > kMaxConfigBytes)
                fail(Status::Format, "the OpenColorIO config '" + path + "' is over " +
                                         std::to_string(kMaxConfigBytes >> 20) + " MB: not a config");
            impl->config = OCIO::Config::CreateFromFile(path.c_str());
        }
        impl->config->validate();
        impl->listNames();
    } catch (const OCIO::Exception& e) {
        fail(Status::Format, "the OpenColorIO config '" + out->source_ + "' is not valid: " + e.what());
    }
    const OCIO::ConstColorSpaceRcPtr linear = impl->config->getColorSpace(OCIO::ROLE_SCENE_LINEAR);
    if (!linear)
        fail(Status::InvalidArgument, "the OpenColorIO config '" + out->source_ +
                                          "' has no scene_linear role: LightGraph renders in that space");
    out->workingSpace_ = linear->getName();
    out->impl_ = std::move(impl);
    return out;
}

std::string ColorConfig::resolve(const std::string& space, const std::string& what) const {
    if (space.empty()) return workingSpace_;
    const OCIO::ConstColorSpaceRcPtr found = impl_->config->getColorSpace(space.c_str());
    if (!found)
        fail(Status::InvalidArgument, what + " is '" + space + "', not a colour space of the OpenColorIO config (" +
                                          source_ + "): its spaces are " + joined(impl_->spaces));
    return found->getName();
}

void ColorConfig::toWorking(const std::string& space, float* rgb, size_t count) const {
    if (space == workingSpace_ || count == 0) return;
    withOcio("converting '" + space + "' to '" + workingSpace_ + "'", [&] {
        OCIO::PackedImageDesc image(rgb, long(count), 1, 3);
        impl_->processor(space, workingSpace_)->apply(image);
    });
}

void ColorConfig::fromWorking(const std::string& space, float* rgb, size_t count) const {
    if (space == workingSpace_ || count == 0) return;
    withOcio("converting '" + workingSpace_ + "' to '" + space + "'", [&] {
        OCIO::PackedImageDesc image(rgb, long(count), 1, 3);
        impl_->processor(workingSpace_, space)->apply(image);
    });
}

Rgb ColorConfig::toWorking(const std::string& space, Rgb colour) const {
    float v[3] = {colour.r, colour.g, colour.b};
    toWorking(space, v, 1);
    return {v[0], v[1], v[2]};
}

std::string ColorConfig::imageSpace(const std::string& path, const std::string& metadata) const {
    const auto& config = *impl_->config;
    if (!metadata.empty() && lower(metadata) != "linear") {
        if (const auto found = config.getColorSpace(metadata.c_str())) return found->getName();
        if (lower(metadata) == "srgb")
            for (const char* name : kSrgbTextureNames)
                if (const auto found = config.getColorSpace(name)) return found->getName();
    }
    return withOcio("file rules for '" + path + "'", [&] {
        return resolve(config.getColorSpaceFromFilepath(path.c_str()), "the file rules' colour space of '" + path + "'");
    });
}

bool ColorConfig::chromaticities(const std::string& space, std::array<float, 8>& out) const {
    const auto found = impl_->config->getColorSpace(space.c_str());
    if (!found) return false;
    std::vector<std::string> names = {lower(found->getName())};
    for (size_t a = 0; a < found->getNumAliases(); ++a) names.push_back(lower(found->getAlias(a)));
    for (const StandardSpace& standard : standardSpaces())
        for (const char* name : standard.names)
            if (std::find(names.begin(), names.end(), name) != names.end()) {
                out = standard.xy;
                return true;
            }
    // Measured: the primaries and white through the config's XYZ interchange space.
    if (!impl_->config->hasRole("cie_xyz_d65_interchange")) return false;
    float xyz[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
    try {
        OCIO::PackedImageDesc image(xyz, 4, 1, 3);
        impl_->processor(found->getName(), "cie_xyz_d65_interchange")->apply(image);
    } catch (const OCIO::Exception&) {
        return false;
    }
    for (int p = 0; p < 4; ++p) {
        const float sum = xyz[3 * p] + xyz[3 * p + 1] + xyz[3 * p + 2];
        if (!(std::abs(sum) > 1e-12f) || !std::isfinite(sum)) return false;
        out[size_t(2 * p)] = xyz[3 * p] / sum;
        out[size_t(2 * p + 1)] = xyz[3 * p + 1] / sum;
    }
    return true;
}

const std::vector<std::string>& ColorConfig::names(Names kind, const std::string& display) const {
    switch (kind) {
    case Names::Spaces: return impl_->spaces;
    case Names::Displays: return impl_->displays;
    case Names::Looks: return impl_->looks;
    case Names::Views: break;
    }
    const std::string d = display.empty() ? impl_->defaultDisplay : display;
    const auto& displays = impl_->displays;
    const auto it = std::find(displays.begin(), displays.end(), d);
    if (it == displays.end())
        fail(Status::InvalidArgument, "OpenColorIO display '" + d + "' is not in the config (" + source_ +
                                          "): its displays are " + joined(displays));
    return impl_->views[size_t(it - displays.begin())];
}

std::string ColorConfig::toDisplay(const DisplayOptions& options, float* rgb, size_t count) const {
    const auto& config = *impl_->config;
    const std::string display = options.display.empty() ? impl_->defaultDisplay : options.display;
    const std::vector<std::string>& views = names(Names::Views, display);  // checks the display
    const std::string view = options.view.empty() ? config.getDefaultView(display.c_str()) : options.view;
    if (std::find(views.begin(), views.end(), view) == views.end())
        fail(Status::InvalidArgument, "OpenColorIO view '" + view + "' is not a view of display '" + display +
                                          "': its views are " + joined(views));
    if (!options.look.empty()) {
        const std::vector<std::string>& looks = impl_->looks;
        if (std::find(looks.begin(), looks.end(), options.look) == looks.end())
            fail(Status::InvalidArgument, "OpenColorIO look '" + options.look + "' is not in the config (" + source_ +
                                              "): its looks are " + joined(looks));
    }
    const float gain = std::exp2(options.exposure);
    if (gain != 1.0f)
        for (size_t i = 0; i < 3 * count; ++i) rgb[i] *= gain;
    withOcio("display '" + display + "', view '" + view + "'", [&] {
        auto group = OCIO::GroupTransform::Create();
        if (!options.look.empty()) {
            auto look = OCIO::LookTransform::Create();
            look->setSrc(workingSpace_.c_str());
            look->setDst(workingSpace_.c_str());
            look->setLooks(options.look.c_str());
            group->appendTransform(look);
        }
        auto displayView = OCIO::DisplayViewTransform::Create();
        displayView->setSrc(workingSpace_.c_str());
        displayView->setDisplay(display.c_str());
        displayView->setView(view.c_str());
        group->appendTransform(displayView);
        OCIO::PackedImageDesc image(rgb, long(count), 1, 3);
        config.getProcessor(group)->getDefaultCPUProcessor()->apply(image);
    });
    return display;
}

}  // namespace lg
