// Image files through OpenImageIO: multi-layer EXR output, colour-managed previews through
// OpenColorIO, and RGB input (environment maps). Depends on core only.
#pragma once

#include <string>
#include <vector>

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
};

// Throws InvalidArgument unless an image writer exists for the path's extension, Io unless
// its directory exists and is writable (and the path itself is not a directory).
void checkImagePath(const std::string& path);

// Writes all layers into one EXR. Throws Io / InvalidArgument.
void writeExr(const std::string& path, int width, int height, const std::vector<ImageLayer>& layers,
              const ExrOptions& options);

struct PreviewOptions {
    std::string display, view;  // "" for the config's defaults
    float exposure = 0;         // stops
};

// Writes the RGB of `beauty` through the display/view transform of $OCIO or the built-in
// config, as 8-bit (or the format's native) values. Throws Io / InvalidArgument.
void writePreview(const std::string& path, int width, int height, const ImageLayer& beauty,
                  const PreviewOptions& options);

struct RgbImage {
    int width = 0, height = 0;
    std::vector<float> rgb;  // row-major, row 0 at the top
};

// Reads an image as linear float RGB (grey images are replicated). Throws Io / Format.
RgbImage readRgbImage(const std::string& path);

// The built-in OpenColorIO config (text), used when $OCIO is unset.
const char* builtinOcioConfig();

}  // namespace lg
