#include "image/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include "core/error.h"

namespace OCIO = OCIO_NAMESPACE;

namespace lg {

const char* builtinOcioConfig() {
    // Scene-linear Rec.709 in, sRGB display out. OCIO 2.1 has no built-in configs, so we ship
    // this one; it mirrors the "Standard" view of common configs (the sRGB curve, clipped).
    return R"(ocio_profile_version: 2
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
    family: Linear
    encoding: scene-linear
    bitdepth: 32f
    description: Scene-linear light with Rec.709 / sRGB primaries.
  - !<ColorSpace>
    name: sRGB
    family: Display
    encoding: sdr-video
    bitdepth: 32f
    description: The sRGB display encoding (IEC 61966-2-1 piecewise curve).
    from_scene_reference: !<ExponentWithLinearTransform> {gamma: 2.4, offset: 0.055, direction: inverse}
  - !<ColorSpace>
    name: Raw
    family: Data
    isdata: true
    bitdepth: 32f
    description: Values passed through untouched.
)";
}

namespace {

void checkLayer(const ImageLayer& layer, int width, int height) {
    if (!layer.data) fail(Status::InvalidArgument, "image layer '" + layer.name + "' has no data");
    const long long channels = (long long)layer.channels.size();
    if (layer.pixelStride < channels || layer.rowStride < layer.pixelStride * (width - 1) + channels)
        fail(Status::InvalidArgument, "image layer '" + layer.name + "' has strides too small for " +
                                          std::to_string(width) + "x" + std::to_string(height));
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

namespace {

OCIO::ConstConfigRcPtr loadOcioConfig() {
    const char* env = std::getenv("OCIO");
    if (env && *env) return OCIO::Config::CreateFromFile(env);
    std::istringstream text(builtinOcioConfig());
    return OCIO::Config::CreateFromStream(text);
}

}  // namespace

void writePreview(const std::string& path, int width, int height, const ImageLayer& beauty,
                  const PreviewOptions& options) {
    checkLayer(beauty, width, height);
    std::vector<float> rgb(size_t(width) * height * 3);
    const float gain = std::exp2(options.exposure);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float* src = beauty.data + y * beauty.rowStride + x * beauty.pixelStride;
            float* dst = &rgb[(size_t(y) * width + x) * 3];
            for (int c = 0; c < 3; ++c) dst[c] = src[c] * gain;  // premultiplied: over black
        }
    try {
        OCIO::ConstConfigRcPtr config = loadOcioConfig();
        const std::string display = options.display.empty() ? config->getDefaultDisplay() : options.display;
        bool displayFound = false;
        for (int i = 0; i < config->getNumDisplays(); ++i)
            displayFound |= display == config->getDisplay(i);
        if (!displayFound)
            fail(Status::InvalidArgument, "OpenColorIO display '" + display + "' is not in the config");
        const std::string view = options.view.empty() ? config->getDefaultView(display.c_str()) : options.view;
        bool viewFound = false;
        for (int i = 0; i < config->getNumViews(display.c_str()); ++i)
            viewFound |= view == config->getView(display.c_str(), i);
        if (!viewFound)
            fail(Status::InvalidArgument, "OpenColorIO view '" + view + "' is not a view of display '" +
                                              display + "'");
        OCIO::ConstProcessorRcPtr processor = config->getProcessor(
            OCIO::ROLE_SCENE_LINEAR, display.c_str(), view.c_str(), OCIO::TRANSFORM_DIR_FORWARD);
        OCIO::PackedImageDesc desc(rgb.data(), width, height, 3);
        processor->getDefaultCPUProcessor()->apply(desc);
    } catch (const OCIO::Exception& e) {
        fail(Status::InvalidArgument, std::string("OpenColorIO: ") + e.what());
    }
    for (float& v : rgb) v = std::clamp(v, 0.0f, 1.0f);
    auto out = OIIO::ImageOutput::create(path);
    if (!out) fail(Status::Io, "no image writer for '" + path + "': " + OIIO::geterror());
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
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
