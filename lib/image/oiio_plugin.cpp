// The OpenImageIO plugin (see image_plugin.h): every image format but EXR, for previews and
// environment maps. Built as the module lightgraph_oiio.so; includes nothing of the library.
#include <exception>
#include <new>
#include <string>

#include <OpenImageIO/imageio.h>

#include "image/image_plugin.h"
#include "lightgraph.h"  // LG_VERSION_NUMBER only: the module links nothing of the library

namespace {

using lg::plugin::PluginImage;

bool canWrite(const std::string& path) {
    // create() only looks the extension up among OpenImageIO's writers; nothing is opened.
    try {
        if (OIIO::ImageOutput::create(path)) return true;
    } catch (const std::exception&) {
    }
    (void)OIIO::geterror();  // clear OpenImageIO's message for this thread
    return false;
}

int writeRgb8(const std::string& path, int width, int height, const float* rgb, bool srgb, std::string& message) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        message = "no image writer for '" + path + "': " + OIIO::geterror();
        return lg::plugin::kPluginIo;
    }
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    if (srgb) spec.attribute("oiio:ColorSpace", "sRGB");
    if (!out->open(path, spec)) message = "cannot write '" + path + "': " + out->geterror();
    else if (!out->write_image(OIIO::TypeDesc::FLOAT, rgb)) message = "writing '" + path + "' failed: " + out->geterror();
    else if (!out->close()) message = "closing '" + path + "' failed: " + out->geterror();
    return message.empty() ? lg::plugin::kPluginOk : lg::plugin::kPluginIo;
}

int read(const std::string& path, PluginImage& image, std::string& message) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        message = "'" + path + "' is not an image OpenImageIO can read: " + OIIO::geterror();
        return lg::plugin::kPluginFormat;
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) message = "image '" + path + "' has no pixels";
    // A volume (OpenImageIO reads OpenVDB files as 3-D images) is not a lat-long map; reading
    // one as 2-D would also overrun the buffer below.
    else if (spec.depth > 1 || std::string(in->format_name()) == "openvdb")
        message = "'" + path + "' is a volume (" + std::string(in->format_name()) + ", depth " +
                  std::to_string(spec.depth) + "), not a 2-D image";
    else if (spec.nchannels > 64)
        message = "image '" + path + "' has " + std::to_string(spec.nchannels) + " channels";
    else if (double(spec.width) * spec.height > 1e9)
        message = "image '" + path + "' is too large";
    if (!message.empty()) return lg::plugin::kPluginFormat;

    image.width = spec.width;
    image.height = spec.height;
    image.channels = spec.nchannels;
    image.pixels.resize(size_t(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
        message = "reading image '" + path + "' failed: " + in->geterror();
        return lg::plugin::kPluginFormat;
    }
    image.colorSpace = spec.get_string_attribute("colorSpace");  // the EXR attribute, when present
    if (image.colorSpace.empty()) image.colorSpace = spec.get_string_attribute("oiio:ColorSpace");
    in->close();
    return lg::plugin::kPluginOk;
}

// No exception leaves the module: an allocation that fails (a huge image) becomes a status.
template <typename F>
int guarded(std::string& message, F&& f) {
    try {
        return f();
    } catch (const std::bad_alloc&) {
        message = "out of memory";
        return lg::plugin::kPluginOutOfMemory;
    } catch (const std::exception& e) {
        message = e.what();
        return lg::plugin::kPluginIo;
    }
}

int guardedWrite(const std::string& path, int width, int height, const float* rgb, bool srgb, std::string& message) {
    return guarded(message, [&] { return writeRgb8(path, width, height, rgb, srgb, message); });
}

int guardedRead(const std::string& path, PluginImage& image, std::string& message) {
    return guarded(message, [&] { return read(path, image, message); });
}

const lg::plugin::ImagePlugin kPlugin{lg::plugin::kImagePluginAbi, LG_VERSION_NUMBER, canWrite, guardedWrite,
                                      guardedRead};

}  // namespace

extern "C" __attribute__((visibility("default"))) const lg::plugin::ImagePlugin* lg_image_plugin_v1() {
    return &kPlugin;
}
