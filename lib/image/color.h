// Colour management through OpenColorIO: the config a context renders under, its working space
// (the scene_linear role), conversions of input colours and images into it, of output layers out
// of it, display transforms for previews, and what an EXR says about its primaries. Depends on
// core only; the OCIO types stay in color.cpp.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/math.h"

namespace lg {

struct DisplayOptions {
    std::string display, view, look;  // "" for the config's default display, its default view, no look
    float exposure = 0;                // stops, applied in the working space before the view
};

// An OpenColorIO config. Immutable once loaded, shared by every object made under it, and safe
// to use from any number of threads.
class ColorConfig {
public:
    // `path` names a .ocio file; "" takes $OCIO when it is set, else the built-in config (linear
    // Rec.709 scene, sRGB display). Throws Io (unreadable file), Format (not a valid config) or
    // InvalidArgument (no scene_linear role).
    static std::shared_ptr<const ColorConfig> load(const std::string& path);
    // The built-in config (cached: loading it parses its text once per process).
    static std::shared_ptr<const ColorConfig> builtin();

    // Where the config came from: its path, or "built-in".
    const std::string& source() const { return source_; }
    // The name of the scene_linear role's colour space: the space renders happen in.
    const std::string& workingSpace() const { return workingSpace_; }

    // The config's own name for `space` (a colour space's name, one of its aliases, or a role);
    // "" is the working space. Throws InvalidArgument naming `what` and listing the spaces.
    std::string resolve(const std::string& space, const std::string& what) const;

    // Converts `count` RGB triples in place from `space` (a resolved name) into the working
    // space, or from the working space into `space`. Nothing is touched when `space` is the
    // working space, so renders under it stay bit for bit what they were.
    void toWorking(const std::string& space, float* rgb, size_t count) const;
    void fromWorking(const std::string& space, float* rgb, size_t count) const;
    Rgb toWorking(const std::string& space, Rgb colour) const;

    // The colour space of an image file read from `path`: `metadata` (what OpenImageIO read as
    // the file's colour space, e.g. "sRGB" for an 8-bit PNG) when it names a space of this
    // config, else the config's file rules for `path`. OpenImageIO's bare "Linear" says only
    // that the values are linear, so the file rules decide then.
    std::string imageSpace(const std::string& path, const std::string& metadata) const;

    // The CIE xy chromaticities of a linear space's primaries and white (rx ry gx gy bx by wx wy,
    // as an EXR's "chromaticities" attribute): from the standard spaces' definitions when
    // `space` is one of them by name or alias, else measured through the config's
    // cie_xyz_d65_interchange role (whose white is then D65). False when neither is possible.
    bool chromaticities(const std::string& space, std::array<float, 8>& out) const;

    enum class Names { Spaces, Displays, Views, Looks };
    // Colour spaces, displays, looks, or the views of `display` ("" for the default display),
    // in the config's order; the strings live as long as the config. Throws InvalidArgument for
    // an unknown display, listing the displays.
    const std::vector<std::string>& names(Names kind, const std::string& display = "") const;

    // Turns `count` working-space RGB triples into display values in place: exposure, then the
    // look (if any) and the display/view transform. Throws InvalidArgument naming an unknown
    // display, view or look and listing the valid ones. Returns the display's name.
    std::string toDisplay(const DisplayOptions& options, float* rgb, size_t count) const;

    struct Impl;

private:
    ColorConfig() = default;
    static std::shared_ptr<const ColorConfig> create(const std::string& path);  // "": the built-in text
    std::shared_ptr<const Impl> impl_;
    std::string source_, workingSpace_;
};

}  // namespace lg
