// Image input without OpenImageIO in the process (lib/image/exr.cpp, image_io.cpp,
// plugin_loader.cpp): EXR maps through OpenEXR keep float values beyond half's range, honour the
// data window, read Y as grey and refuse what has no colour channels or is cut short; writing and
// reading EXRs never loads the OpenImageIO plugin, and the first PNG does (found through
// $LIGHTGRAPH_IMAGE_PLUGIN, which ctest points at the built module). Links OpenEXR, not OIIO.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>

#include "core/error.h"
#include "image/image_io.h"

// Last: cmocka's fail() and skip() macros would rename the core's and OpenEXR's functions.
extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>
}

namespace {

std::string tmpPath(const std::string& name) {
    const char* dir = std::getenv("LG_TEST_TMP");
    return std::string(dir && *dir ? dir : "/tmp") + "/image_files_" + name;
}

// Writes float channels `names` (each `values`, row-major over the window) with OpenEXR itself.
void writeChannels(const std::string& path, const Imath::Box2i& window, const std::vector<std::string>& names,
                   const std::vector<float>& values) {
    Imf::Header header(Imath::Box2i(Imath::V2i(0, 0), Imath::V2i(63, 31)), window);
    Imf::FrameBuffer frame;
    const int width = window.max.x - window.min.x + 1;
    for (const std::string& name : names) {
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
        frame.insert(name, Imf::Slice::Make(Imf::FLOAT, values.data(), window, sizeof(float), sizeof(float) * width));
    }
    Imf::OutputFile file(path.c_str(), header);
    file.setFrameBuffer(frame);
    file.writePixels(window.max.y - window.min.y + 1);
}

bool processHas(const char* library) {
    std::ifstream maps("/proc/self/maps");
    std::string line;
    while (std::getline(maps, line))
        if (line.find(library) != std::string::npos) return true;
    return false;
}

lg::Status statusOf(const std::string& path, std::string& message) {
    try {
        lg::readRgbImage(path);
    } catch (const lg::Error& e) {
        message = e.what();
        return e.status();
    }
    return lg::Status::Ok;
}

void exr_maps_keep_floats_and_their_data_window(void**) {
    const Imath::Box2i window(Imath::V2i(5, 3), Imath::V2i(12, 6));  // 8×4, not at the origin
    std::vector<float> values(32);
    for (size_t i = 0; i < values.size(); ++i) values[i] = 0.25f * float(i);
    values[9] = 3.0e6f;  // a sun far beyond half's 65504
    const std::string path = tmpPath("window.exr");
    writeChannels(path, window, {"R", "G", "B", "A"}, values);
    const lg::RgbImage image = lg::readRgbImage(path);
    assert_int_equal(image.width, 8);
    assert_int_equal(image.height, 4);
    for (size_t p = 0; p < values.size(); ++p)
        for (int c = 0; c < 3; ++c) assert_true(image.rgb[p * 3 + c] == values[p]);
    assert_string_equal(image.colorSpace.c_str(), "");
}

void luminance_exrs_are_grey_and_colourless_ones_are_refused(void**) {
    const Imath::Box2i window(Imath::V2i(0, 0), Imath::V2i(3, 1));
    const std::vector<float> values = {1, 2, 3, 4, 5, 6, 7, 8};
    const std::string grey = tmpPath("grey.exr");
    writeChannels(grey, window, {"Y"}, values);
    const lg::RgbImage image = lg::readRgbImage(grey);
    for (size_t p = 0; p < values.size(); ++p)
        for (int c = 0; c < 3; ++c) assert_true(image.rgb[p * 3 + c] == values[p]);

    const std::string depth = tmpPath("depth.exr");
    writeChannels(depth, window, {"Z", "mask"}, values);
    std::string message;
    assert_int_equal(int(statusOf(depth, message)), int(lg::Status::Format));
    assert_non_null(std::strstr(message.c_str(), "no R, G, B or Y channel (it has: Z, mask)"));

    // A file cut short after its header: a Format error, not a crash.
    const std::string whole = tmpPath("whole.exr"), cut = tmpPath("cut.exr");
    writeChannels(whole, window, {"R", "G", "B"}, values);
    std::ifstream in(whole, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() * 2 / 3));
    assert_int_equal(int(statusOf(cut, message)), int(lg::Status::Format));
    assert_non_null(std::strstr(message.c_str(), cut.c_str()));

    // NaN in a map is refused with the pixel named.
    std::vector<float> nan = values;
    nan[6] = std::nanf("");
    writeChannels(whole, window, {"R", "G", "B"}, nan);
    assert_int_equal(int(statusOf(whole, message)), int(lg::Status::Format));
    assert_non_null(std::strstr(message.c_str(), "non-finite value at pixel 2, 1"));
}

void exrs_never_load_openimageio_and_a_png_does(void**) {
    // Everything above, and an EXR written and read back, ran without OpenImageIO.
    const int w = 3, h = 2;
    std::vector<float> beauty(size_t(w) * h * 4, 0.5f);
    lg::ImageLayer layer;
    layer.channels = {"R", "G", "B", "A"};
    layer.data = beauty.data();
    layer.pixelStride = 4;
    layer.rowStride = 4 * w;
    const std::string exr = tmpPath("out.exr");
    lg::checkImagePath(exr);
    lg::writeExr(exr, w, h, {layer}, lg::ExrOptions{});
    assert_true(lg::readRgbImage(exr).rgb[0] == 0.5f);
    assert_false(processHas("libOpenImageIO"));

    const std::string png = tmpPath("out.png");
    lg::checkImagePath(png);
    assert_true(processHas("libOpenImageIO"));
    lg::writePreview(png, w, h, layer, *lg::ColorConfig::builtin(), lg::DisplayOptions{});
    const lg::RgbImage back = lg::readRgbImage(png);
    assert_int_equal(back.width, w);
    assert_string_equal(back.colorSpace.c_str(), "sRGB");
}

}  // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(exr_maps_keep_floats_and_their_data_window),
        cmocka_unit_test(luminance_exrs_are_grey_and_colourless_ones_are_refused),
        cmocka_unit_test(exrs_never_load_openimageio_and_a_png_does),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
