// The boundary between liblightgraph and its OpenImageIO plugin (lightgraph_oiio.so, built from
// oiio_plugin.cpp), a module the library loads the first time it reads or writes an image that is
// not an EXR. Loading Debian's OpenImageIO maps its ~260 dependencies (118 MB resident): a
// process that only writes EXRs and reads EXR maps (OpenEXR, linked directly) never pays it.
//
// Both sides are built from the same tree by the same compiler, and the library accepts only a
// plugin of its own version (kImagePluginAbi), so standard-library types may cross; exceptions
// never do: every entry point returns a status and fills a message.
#pragma once

#include <string>
#include <vector>

namespace lg::plugin {

// Changes whenever this header changes shape; the plugin reports it, the library checks it.
constexpr int kImagePluginAbi = 1;

// The loader's names for the module and its one exported function.
constexpr const char* kImagePluginFile = "lightgraph_oiio.so";
constexpr const char* kImagePluginEntry = "lg_image_plugin_v1";

// Values of lg::Status (core/error.h), which the plugin does not include.
enum PluginStatus : int { kPluginOk = 0, kPluginOutOfMemory = 2, kPluginIo = 3, kPluginFormat = 4 };

// A whole image read by the plugin: interleaved float channels, row 0 at the top.
struct PluginImage {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;
    std::string colorSpace;  // what OpenImageIO read as the file's colour space ("" if nothing)
};

struct ImagePlugin {
    int abi = kImagePluginAbi;
    unsigned libraryVersion;  // the LG_VERSION_NUMBER it was built with

    // True when OpenImageIO has a writer for the path's extension (nothing is opened).
    bool (*canWrite)(const std::string& path);

    // Writes 8-bit RGB from floats already clamped to [0, 1]; `srgb` tags the file as sRGB
    // (PNG's sRGB chunk). Fills `message` and returns its status on failure.
    int (*writeRgb8)(const std::string& path, int width, int height, const float* rgb, bool srgb,
                     std::string& message);

    // Reads the first subimage's every channel as float. Refuses volumes, more than 64
    // channels and more than 1e9 pixels before reading any pixel.
    int (*read)(const std::string& path, PluginImage& image, std::string& message);
};

}  // namespace lg::plugin

// The module's one export.
extern "C" const lg::plugin::ImagePlugin* lg_image_plugin_v1();
