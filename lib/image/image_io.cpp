#include "image/image_io.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "core/error.h"
#include "image/exr.h"
#include "image/plugin_loader.h"

namespace lg {

namespace {

void checkLayer(const ImageLayer& layer, int width, int height) {
    if (!layer.data) fail(Status::InvalidArgument, "image layer '" + layer.name + "' has no data");
    const long long channels = (long long)layer.channels.size();
    if (layer.pixelStride < channels || layer.rowStride < layer.pixelStride * (width - 1) + channels)
        fail(Status::InvalidArgument, "image layer '" + layer.name + "' has strides too small for " +
                                          std::to_string(width) + "x" + std::to_string(height));
}

// Converts every R, G, B triple of the interleaved pixels (channels `names`) out of the working
// space into `space`: "R", "G", "B" or "<layer>.R", ... in that order.
void convertLayers(std::vector<float>& pixels, const std::vector<std::string>& names, const ColorConfig& color,
                   const std::string& space) {
    const size_t stride = names.size(), pixelCount = pixels.size() / stride;
    std::vector<float> rgb(pixelCount * 3);
    for (size_t c = 0; c + 2 < stride; ++c) {
        const std::string& name = names[c];
        if (name.size() < 1 || name.back() != 'R' || names[c + 1] != name.substr(0, name.size() - 1) + "G" ||
            names[c + 2] != name.substr(0, name.size() - 1) + "B")
            continue;
        for (size_t p = 0; p < pixelCount; ++p)
            for (int k = 0; k < 3; ++k) rgb[3 * p + size_t(k)] = pixels[p * stride + c + size_t(k)];
        color.fromWorking(space, rgb.data(), pixelCount);
        for (size_t p = 0; p < pixelCount; ++p)
            for (int k = 0; k < 3; ++k) pixels[p * stride + c + size_t(k)] = rgb[3 * p + size_t(k)];
        c += 2;
    }
}

}  // namespace

namespace {

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

bool isExrPath(const std::string& path) { return lowerExtension(path) == ".exr"; }

// The plugin's failures as the core's errors.
void check(int status, const std::string& message) {
    if (status != plugin::kPluginOk) fail(Status(status), message);
}

}  // namespace

void writeExr(const std::string& path, int width, int height, const std::vector<ImageLayer>& layers,
              const ExrOptions& options) {
    if (!exr::isCompression(options.compression))
        fail(Status::InvalidArgument, "parameter 'compression' is '" + options.compression +
                                          "'; expected none, rle, zip, zips or piz");
    std::vector<std::string> names;
    for (const ImageLayer& layer : layers) {
        checkLayer(layer, width, height);
        for (const std::string& c : layer.channels)
            names.push_back(layer.name.empty() ? c : layer.name + "." + c);
    }
    exr::OutputHeader header;
    header.half = options.half;
    header.compression = options.compression;
    std::array<float, 8> xy;
    if (options.color) {
        header.colorSpace = options.outputSpace.empty() ? options.color->workingSpace() : options.outputSpace;
        if (options.color->chromaticities(header.colorSpace, xy)) header.chromaticities = xy.data();
    }

    // Interleave every layer into one buffer, where the colour conversion happens.
    std::vector<float> pixels(size_t(width) * height * names.size());
    size_t channel0 = 0;
    for (const ImageLayer& layer : layers) {
        const size_t n = layer.channels.size();
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                const float* src = layer.data + y * layer.rowStride + x * layer.pixelStride;
                float* dst = &pixels[(size_t(y) * width + x) * names.size() + channel0];
                for (size_t c = 0; c < n; ++c) dst[c] = src[c];
            }
        channel0 += n;
    }
    if (options.color && !options.outputSpace.empty()) convertLayers(pixels, names, *options.color, options.outputSpace);
    std::vector<exr::OutputChannel> channels;
    for (size_t c = 0; c < names.size(); ++c)
        channels.push_back({names[c], pixels.data() + c, names.size(), names.size() * size_t(width)});
    exr::write(path, width, height, channels, header);
}

void checkImagePath(const std::string& path) {
    namespace fs = std::filesystem;
    const fs::path file(path);
    const std::string formats = "; .exr for every AOV, .png/.jpg/.tif for a preview";
    if (!file.has_extension() || file.extension() == ".")
        fail(Status::InvalidArgument, "'" + path + "' has no file extension (" + formats.substr(2) + ")");
    if (!isExrPath(path) && !imagePlugin("writing '" + path + "'").canWrite(path))
        fail(Status::InvalidArgument, "no image format writes '" + file.extension().string() + "' files ('" + path +
                                          "'" + formats + ")");
    std::error_code error;
    if (fs::is_directory(file, error)) fail(Status::Io, "'" + path + "' is a directory");
    const fs::path directory = file.has_parent_path() ? file.parent_path() : fs::path(".");
    if (!fs::is_directory(directory, error))
        fail(Status::Io, "cannot write '" + path + "': directory '" + directory.string() + "' does not exist");
    if (::access(directory.c_str(), W_OK) != 0)
        fail(Status::Io, "cannot write '" + path + "': directory '" + directory.string() + "' is not writable");
}

void writePreview(const std::string& path, int width, int height, const ImageLayer& beauty, const ColorConfig& color,
                  const DisplayOptions& options) {
    checkLayer(beauty, width, height);
    std::vector<float> rgb(size_t(width) * height * 3);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float* src = beauty.data + y * beauty.rowStride + x * beauty.pixelStride;
            float* dst = &rgb[(size_t(y) * width + x) * 3];
            for (int c = 0; c < 3; ++c) dst[c] = src[c];  // premultiplied: over black
        }
    const std::string display = color.toDisplay(options, rgb.data(), size_t(width) * height);
    for (float& v : rgb) v = std::clamp(v, 0.0f, 1.0f);
    // PNG's sRGB chunk for sRGB displays; other displays' encodings have no tag OIIO writes.
    std::string lowerDisplay = display;
    for (char& c : lowerDisplay) c = char(std::tolower(static_cast<unsigned char>(c)));
    const bool srgb = lowerDisplay.find("srgb") != std::string::npos;
    const plugin::ImagePlugin& writer = imagePlugin("writing '" + path + "'");
    std::string message;
    check(writer.writeRgb8(path, width, height, rgb.data(), srgb, message), message);
}

RgbImage readRgbImage(const std::string& path) {
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) fail(Status::Io, "cannot open image '" + path + "' for reading");
    }
    // OIIO tries every reader on a file it cannot place, and some read on and on: a device or a
    // pipe (/dev/zero) hung there.
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error))
        fail(Status::Io, "image '" + path + "' is not a regular file");
    plugin::PluginImage read;
    if (exr::isExrFile(path)) {
        read = exr::read(path);
    } else {
        std::string message;
        check(imagePlugin("reading image '" + path + "'").read(path, read, message), message);
    }
    RgbImage image;
    image.width = read.width;
    image.height = read.height;
    image.colorSpace = read.colorSpace;
    image.rgb.resize(size_t(read.width) * read.height * 3);
    const size_t channels = size_t(read.channels);
    for (size_t p = 0; p < size_t(read.width) * read.height; ++p)
        for (size_t c = 0; c < 3; ++c) {
            const float v = read.pixels[p * channels + (channels >= 3 ? c : 0)];  // grey: replicated
            if (!std::isfinite(v))
                fail(Status::Format, "image '" + path + "' has a non-finite value at pixel " +
                                         std::to_string(p % read.width) + ", " + std::to_string(p / read.width));
            image.rgb[p * 3 + c] = v;
        }
    return image;
}

}  // namespace lg
