// Image files: multi-layer EXR output tagged with its colour space, colour-managed previews
// (image/color.h), and RGB input (environment maps). EXRs go through OpenEXR; every other
// format through the OpenImageIO plugin, loaded on first use (image_plugin.h). Depends on core only.
#pragma once

#include <string>
#include <vector>

#include "image/color.h"

namespace lg {

// One named layer of a whole image, interleaved floats with strides in floats.
struct ImageLayer {
    std::string name;                    // "" for the main RGBA layer
    std::vector<std::string> channels;   // e.g. {"R","G","B","A"}
    const float* data = nullptr;
    long long pixelStride = 0, rowStride = 0;
};

struct ExrOptions {
    bool half = false;
    std::string compression = "zip";
    // The layers' values are in `color`'s working space; they are written in `outputSpace` (a
    // resolved name; "" keeps the working space): the R, G, B channels of every layer are
    // converted, alpha is not. The file says which space it is in (colorSpace) and, where
    // the space's primaries are known, its chromaticities.
    const ColorConfig* color = nullptr;
    std::string outputSpace;
};

// Throws InvalidArgument unless an image writer exists for the path's extension, Io unless
// its directory exists and is writable (and the path itself is not a directory).
void checkImagePath(const std::string& path);

// Writes all layers into one EXR. Throws Io / InvalidArgument.
void writeExr(const std::string& path, int width, int height, const std::vector<ImageLayer>& layers,
              const ExrOptions& options);

// Writes the RGB of `beauty` (working-space values of `color`) through its display/view
// transform, as 8-bit values. Throws Io / InvalidArgument.
void writePreview(const std::string& path, int width, int height, const ImageLayer& beauty, const ColorConfig& color,
                  const DisplayOptions& options);

struct RgbImage {
    int width = 0, height = 0;
    std::vector<float> rgb;    // row-major, row 0 at the top; the file's values, unconverted
    std::string colorSpace;    // the file's colour space as its metadata names it ("" if nothing)
};

// Reads an image as float RGB (grey images are replicated). Throws Io / Format.
RgbImage readRgbImage(const std::string& path);

}  // namespace lg
