// EXR files through OpenEXR directly: the renders' multi-layer output and EXR environment maps,
// without loading OpenImageIO (image_plugin.h says why). Used by image_io.cpp only.
#pragma once

#include <string>
#include <vector>

#include "image/image_plugin.h"

namespace lg::exr {

// One channel of the output: its full name ("R", "single.G") and where its values are.
struct OutputChannel {
    std::string name;
    const float* data = nullptr;  // the first pixel's value
    size_t pixelStride = 0, rowStride = 0;  // in floats
};

struct OutputHeader {
    bool half = false;
    std::string compression;  // isCompression()
    std::string colorSpace;   // written as the "colorSpace" attribute unless empty
    const float* chromaticities = nullptr;  // rx ry gx gy bx by wx wy, or none
};

// The compressions write() knows, by the names the image parameter "compression" takes.
bool isCompression(const std::string& name);

// True when the first bytes of `path` are OpenEXR's magic number.
bool isExrFile(const std::string& path);

// Throws Io.
void write(const std::string& path, int width, int height, const std::vector<OutputChannel>& channels,
           const OutputHeader& header);

// The data window's R, G, B channels (or Y, or the only channel) as float, and the colorSpace
// attribute. Throws Format for anything else, OutOfMemory for sizes it cannot hold.
plugin::PluginImage read(const std::string& path);

}  // namespace lg::exr
