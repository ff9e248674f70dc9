#include "image/exr.h"

#include <cstdio>
#include <ctime>
#include <exception>
#include <fstream>
#include <map>
#include <new>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfVersion.h>

#include "core/error.h"

namespace lg::exr {

namespace {

const std::map<std::string, Imf::Compression>& compressions() {
    static const std::map<std::string, Imf::Compression> byName = {
        {"none", Imf::NO_COMPRESSION}, {"rle", Imf::RLE_COMPRESSION}, {"zip", Imf::ZIP_COMPRESSION},
        {"zips", Imf::ZIPS_COMPRESSION}, {"piz", Imf::PIZ_COMPRESSION}};
    return byName;
}

Imf::Compression compressionNamed(const std::string& name) {
    const auto found = compressions().find(name);
    if (found == compressions().end()) fail(Status::InvalidArgument, "unknown EXR compression '" + name + "'");
    return found->second;
}

// The standard capDate ("YYYY:MM:DD hh:mm:ss", local time) and its utcOffset.
void addCaptureTime(Imf::Header& header) {
    const std::time_t now = std::time(nullptr);
    std::tm local{};
    if (!localtime_r(&now, &local)) return;
    char text[32];
    if (std::strftime(text, sizeof text, "%Y:%m:%d %H:%M:%S", &local) == 0) return;
    Imf::addCapDate(header, text);
    Imf::addUtcOffset(header, float(-local.tm_gmtoff));  // seconds to add to local time for UTC
}

}  // namespace

bool isCompression(const std::string& name) { return compressions().count(name) != 0; }

bool isExrFile(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    char magic[4] = {};
    return file.read(magic, sizeof magic) && Imf::isImfMagic(magic);
}

void write(const std::string& path, int width, int height, const std::vector<OutputChannel>& channels,
           const OutputHeader& options) {
    Imf::Header header(width, height);
    header.compression() = compressionNamed(options.compression);
    header.insert("Software", Imf::StringAttribute("LightGraph"));
    addCaptureTime(header);
    if (!options.colorSpace.empty()) header.insert("colorSpace", Imf::StringAttribute(options.colorSpace));
    if (const float* xy = options.chromaticities)
        Imf::addChromaticities(header, Imf::Chromaticities(Imath::V2f(xy[0], xy[1]), Imath::V2f(xy[2], xy[3]),
                                                           Imath::V2f(xy[4], xy[5]), Imath::V2f(xy[6], xy[7])));
    try {
        // OpenEXR writes slices of the channels' own type: half channels get a converted copy.
        std::vector<Imath::half> halves(options.half ? size_t(width) * height * channels.size() : 0);
        Imf::FrameBuffer frame;
        for (size_t c = 0; c < channels.size(); ++c) {
            const OutputChannel& channel = channels[c];
            if (options.half) {
                Imath::half* out = halves.data() + c;
                for (int y = 0; y < height; ++y)
                    for (int x = 0; x < width; ++x)
                        out[(size_t(y) * width + x) * channels.size()] =
                            Imath::half(channel.data[y * channel.rowStride + x * channel.pixelStride]);
                header.channels().insert(channel.name, Imf::Channel(Imf::HALF));
                frame.insert(channel.name, Imf::Slice(Imf::HALF, (char*)out, channels.size() * sizeof(Imath::half),
                                                      channels.size() * width * sizeof(Imath::half)));
            } else {
                header.channels().insert(channel.name, Imf::Channel(Imf::FLOAT));
                frame.insert(channel.name, Imf::Slice(Imf::FLOAT, (char*)channel.data,
                                                      channel.pixelStride * sizeof(float),
                                                      channel.rowStride * sizeof(float)));
            }
        }
        Imf::OutputFile file(path.c_str(), header);
        file.setFrameBuffer(frame);
        file.writePixels(height);
    } catch (const std::bad_alloc&) {
        fail(Status::OutOfMemory, "writing '" + path + "': out of memory");
    } catch (const std::exception& e) {
        fail(Status::Io, "cannot write '" + path + "': " + e.what());
    }
}

plugin::PluginImage read(const std::string& path) {
    try {
        Imf::InputFile file(path.c_str());
        const Imf::Header& header = file.header();
        const Imath::Box2i window = header.dataWindow();
        const long long width = (long long)window.max.x - window.min.x + 1;
        const long long height = (long long)window.max.y - window.min.y + 1;
        if (width <= 0 || height <= 0) fail(Status::Format, "image '" + path + "' has no pixels");
        if (double(width) * double(height) > 1e9) fail(Status::Format, "image '" + path + "' is too large");

        // Colour channels by name, as OpenEXR's own RGBA interface picks them.
        const Imf::ChannelList& list = header.channels();
        std::vector<std::string> names;
        if (list.findChannel("R") && list.findChannel("G") && list.findChannel("B")) names = {"R", "G", "B"};
        else if (list.findChannel("Y")) names = {"Y"};
        else if (list.begin() != list.end() && ++list.begin() == list.end()) names = {list.begin().name()};
        if (names.empty()) {
            std::string found;
            for (auto c = list.begin(); c != list.end(); ++c) found += std::string(found.empty() ? "" : ", ") + c.name();
            fail(Status::Format, "EXR image '" + path + "' has no R, G, B or Y channel (it has: " +
                                     (found.empty() ? "none" : found) + ")");
        }
        for (const std::string& name : names) {
            const Imf::Channel* channel = list.findChannel(name.c_str());
            if (channel->xSampling != 1 || channel->ySampling != 1)
                fail(Status::Format, "EXR image '" + path + "': channel " + name + " is subsampled");
        }

        plugin::PluginImage image;
        image.width = int(width);
        image.height = int(height);
        image.channels = int(names.size());
        image.pixels.resize(size_t(width) * size_t(height) * names.size());
        const size_t xStride = sizeof(float) * names.size(), yStride = xStride * size_t(width);
        Imf::FrameBuffer frame;
        for (size_t c = 0; c < names.size(); ++c)
            frame.insert(names[c], Imf::Slice::Make(Imf::FLOAT, image.pixels.data() + c, window, xStride, yStride));
        file.setFrameBuffer(frame);
        file.readPixels(window.min.y, window.max.y);
        if (const auto* space = header.findTypedAttribute<Imf::StringAttribute>("colorSpace"))
            image.colorSpace = space->value();
        return image;
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        fail(Status::OutOfMemory, "reading image '" + path + "': out of memory");
    } catch (const std::exception& e) {
        fail(Status::Format, "reading EXR image '" + path + "' failed: " + e.what());
    }
}

}  // namespace lg::exr
