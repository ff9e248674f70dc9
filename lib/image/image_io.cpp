#include "image/image_io.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include "core/error.h"

namespace lg {

namespace {
// The EXR header attribute that names the file's colour space (OpenColorIO's name for it).
constexpr const char* kColorSpaceAttribute = "colorSpace";
}  // namespace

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

void writeExr(const std::string& path, int width, int height, const std::vector<ImageLayer>& layers,
              const ExrOptions& options) {
    const char* allowed[] = {"none", "rle", "zip", "zips", "piz"};
    if (std::find(std::begin(allowed), std::end(allowed), options.compression) == std::end(allowed))
        fail(Status::InvalidArgument, "parameter 'compression' is '" + options.compression +
                                          "'; expected none, rle, zip, zips or piz");
    std::vector<std::string> names;
    for (const ImageLayer& layer : layers) {
        checkLayer(layer, width, height);
        for (const std::string& c : layer.channels)
            names.push_back(layer.name.empty() ? c : layer.name + "." + c);
    }
    OIIO::ImageSpec spec(width, height, int(names.size()),
                         options.half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    spec.channelnames = names;
    spec.alpha_channel = -1;
    for (size_t i = 0; i < names.size(); ++i)
        if (names[i] == "A") spec.alpha_channel = int(i);
    spec.attribute("compression", options.compression);
    spec.attribute("Software", "LightGraph");
    if (options.color) {
        const std::string space = options.outputSpace.empty() ? options.color->workingSpace() : options.outputSpace;
        spec.attribute("oiio:ColorSpace", space);
        spec.attribute(kColorSpaceAttribute, space);  // OpenEXR keeps no oiio: attribute in the file
        std::array<float, 8> xy;
        if (options.color->chromaticities(space, xy))
            spec.attribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8), xy.data());
    }

    // Interleave every layer into one scanline buffer.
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
    auto out = OIIO::ImageOutput::create(path);
    if (!out) fail(Status::Io, "cannot create an EXR writer for '" + path + "': " + OIIO::geterror());
    if (!out->open(path, spec)) fail(Status::Io, "cannot write '" + path + "': " + out->geterror());
    if (!out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()))
        fail(Status::Io, "writing '" + path + "' failed: " + out->geterror());
    if (!out->close()) fail(Status::Io, "closing '" + path + "' failed: " + out->geterror());
}

void checkImagePath(const std::string& path) {
    namespace fs = std::filesystem;
    const fs::path file(path);
    if (!file.has_extension() || file.extension() == ".")
        fail(Status::InvalidArgument, "'" + path + "' has no file extension (.exr for every AOV, .png/.jpg/.tif for a preview)");
    // create() only looks the extension up among OIIO's writers; nothing is opened.
    if (!OIIO::ImageOutput::create(path)) {
        (void)OIIO::geterror();  // clear OIIO's message for this thread
        fail(Status::InvalidArgument, "no image format writes '" + file.extension().string() + "' files ('" + path +
                                          "'; .exr for every AOV, .png/.jpg/.tif for a preview)");
    }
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
    auto out = OIIO::ImageOutput::create(path);
    if (!out) fail(Status::Io, "no image writer for '" + path + "': " + OIIO::geterror());
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    // PNG's sRGB chunk for sRGB displays; other displays' encodings have no tag OIIO writes.
    std::string lowerDisplay = display;
    for (char& c : lowerDisplay) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (lowerDisplay.find("srgb") != std::string::npos) spec.attribute("oiio:ColorSpace", "sRGB");
    if (!out->open(path, spec)) fail(Status::Io, "cannot write '" + path + "': " + out->geterror());
    if (!out->write_image(OIIO::TypeDesc::FLOAT, rgb.data()))
        fail(Status::Io, "writing '" + path + "' failed: " + out->geterror());
    if (!out->close()) fail(Status::Io, "closing '" + path + "' failed: " + out->geterror());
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
    auto in = OIIO::ImageInput::open(path);
    if (!in) fail(Status::Format, "'" + path + "' is not an image OpenImageIO can read: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        fail(Status::Format, "image '" + path + "' has no pixels");
    // A volume (OIIO reads OpenVDB files as 3-D images) is not a lat-long map; reading one as 2-D
    // would also overrun the buffer below.
    if (spec.depth > 1 || std::string(in->format_name()) == "openvdb")
        fail(Status::Format, "'" + path + "' is a volume (" + std::string(in->format_name()) + ", depth " +
                                 std::to_string(spec.depth) + "), not a 2-D image");
    if (spec.nchannels > 64)
        fail(Status::Format, "image '" + path + "' has " + std::to_string(spec.nchannels) + " channels");
    if (double(spec.width) * spec.height > 1e9)
        fail(Status::Format, "image '" + path + "' is too large");
    std::vector<float> all(size_t(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data()))
        fail(Status::Format, "reading image '" + path + "' failed: " + in->geterror());
    RgbImage image;
    image.width = spec.width;
    image.height = spec.height;
    image.colorSpace = spec.get_string_attribute(kColorSpaceAttribute);
    if (image.colorSpace.empty()) image.colorSpace = spec.get_string_attribute("oiio:ColorSpace");
    image.rgb.resize(size_t(spec.width) * spec.height * 3);
    for (size_t p = 0; p < size_t(spec.width) * spec.height; ++p)
        for (int c = 0; c < 3; ++c) {
            const float v = all[p * spec.nchannels + (spec.nchannels >= 3 ? c : 0)];
            if (!std::isfinite(v))
                fail(Status::Format, "image '" + path + "' has a non-finite value at pixel " +
                                         std::to_string(p % spec.width) + ", " + std::to_string(p / spec.width));
            image.rgb[p * 3 + c] = v;
        }
    in->close();
    return image;
}

}  // namespace lg
