// lg_image_write round trips, read back with OpenImageIO directly: EXR layer and channel
// names, values, half floats, legacy naming; the colour-managed preview's encoding; errors, and
// the same errors from lg_image_check_path before anything is written.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <sys/stat.h>

extern "C" {
#include "test_util.h"
}

namespace {

lg_context* ctx;

std::string tmpPath(const char* name) { return std::string(test_tmp_dir()) + "/" + name; }

struct Images {
    int w = 5, h = 3;
    std::vector<float> beauty, single, emission;
    Images() : beauty(size_t(w) * h * 4), single(size_t(w) * h * 3), emission(size_t(w) * h * 3) {
        for (size_t i = 0; i < beauty.size(); ++i) beauty[i] = 0.01f * float(i) + 0.5f;
        for (size_t i = 0; i < single.size(); ++i) single[i] = -1.0f + 0.25f * float(i);  // unclamped, negative too
        for (size_t i = 0; i < emission.size(); ++i) emission[i] = 100.0f + float(i);
    }
    std::vector<lg_aov_buffer> buffers() {
        return {{LG_AOV_BEAUTY, 0, beauty.data(), 4, 4 * w},
                {LG_AOV_SINGLE, 0, single.data(), 3, 3 * w},
                {LG_AOV_EMISSION, 0, emission.data(), 3, 3 * w}};
    }
};

std::vector<float> readAll(const std::string& path, OIIO::ImageSpec& spec) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) fail_msg("cannot read back %s: %s", path.c_str(), OIIO::geterror().c_str());
    spec = in->spec();
    std::vector<float> pixels(size_t(spec.width) * spec.height * spec.nchannels);
    assert_true(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
    return pixels;
}

int channelIndex(const OIIO::ImageSpec& spec, const std::string& name) {
    for (int c = 0; c < spec.nchannels; ++c)
        if (spec.channelnames[c] == name) return c;
    fail_msg("channel %s is missing", name.c_str());
    return -1;
}

void exrRoundTrip(void**) {
    Images img;
    auto buffers = img.buffers();
    const std::string path = tmpPath("roundtrip.exr");
    LG_CHECK(lg_image_write(ctx, path.c_str(), img.w, img.h, buffers.data(), buffers.size(), nullptr));
    OIIO::ImageSpec spec;
    const std::vector<float> px = readAll(path, spec);
    assert_int_equal(spec.width, img.w);
    assert_int_equal(spec.height, img.h);
    assert_int_equal(spec.nchannels, 10);
    assert_true(spec.format == OIIO::TypeDesc::FLOAT);
    assert_string_equal(spec.get_string_attribute("compression").c_str(), "zip");
    const char* names[] = {"R", "G", "B", "A", "single.R", "single.G", "single.B", "emission.R", "emission.G", "emission.B"};
    for (const char* n : names) channelIndex(spec, n);
    for (int y = 0; y < img.h; ++y)
        for (int x = 0; x < img.w; ++x) {
            const float* p = &px[(size_t(y) * img.w + x) * spec.nchannels];
            const size_t i = size_t(y) * img.w + x;
            assert_true(p[channelIndex(spec, "A")] == img.beauty[i * 4 + 3]);
            assert_true(p[channelIndex(spec, "G")] == img.beauty[i * 4 + 1]);
            assert_true(p[channelIndex(spec, "single.B")] == img.single[i * 3 + 2]);
            assert_true(p[channelIndex(spec, "emission.R")] == img.emission[i * 3 + 0]);
        }
}

// Under the built-in config the EXR names its space and Rec.709's primaries with D65 white; an
// output space converts every RGB layer (here sRGB-encoded, exact by the sRGB formula), never alpha.
void exrNamesItsColourSpace(void**) {
    Images img;
    auto buffers = img.buffers();
    const std::string path = tmpPath("tagged.exr");
    LG_CHECK(lg_image_write(ctx, path.c_str(), img.w, img.h, buffers.data(), buffers.size(), nullptr));
    OIIO::ImageSpec spec;
    readAll(path, spec);
    assert_string_equal(spec.get_string_attribute("colorSpace").c_str(), "Linear Rec.709");
    const OIIO::ParamValue* xy = spec.find_attribute("chromaticities");
    assert_non_null(xy);
    const float expected[8] = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
    for (int i = 0; i < 8; ++i) assert_true(static_cast<const float*>(xy->data())[i] == expected[i]);

    lg_params* p = test_params();
    LG_CHECK(lg_params_set_string(p, "output_color_space", "srgb_tx"));  // an alias of the built-in sRGB
    LG_CHECK(lg_image_write(ctx, path.c_str(), img.w, img.h, buffers.data(), buffers.size(), p));
    const std::vector<float> px = readAll(path, spec);
    assert_string_equal(spec.get_string_attribute("colorSpace").c_str(), "sRGB");
    const auto encode = [](double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055; };
    for (size_t i = 0; i < size_t(img.w) * img.h; ++i) {
        const float* q = &px[i * spec.nchannels];
        for (int c = 0; c < 3; ++c)
            if (std::fabs(q[channelIndex(spec, std::string(1, "RGB"[c]))] - encode(img.beauty[i * 4 + c])) > 2e-4)
                fail_msg("pixel %zu channel %d: %g, expected %g", i, c, q[c], encode(img.beauty[i * 4 + c]));
        assert_true(q[channelIndex(spec, "A")] == img.beauty[i * 4 + 3]);
        assert_true(std::fabs(q[channelIndex(spec, "emission.G")] - encode(img.emission[i * 3 + 1])) <= 2e-4 * 10);
    }
    LG_CHECK(lg_params_set_string(p, "output_color_space", "ACES2065-1"));
    LG_EXPECT_ERROR(lg_image_write(ctx, path.c_str(), img.w, img.h, buffers.data(), buffers.size(), p),
                    LG_ERROR_INVALID_ARGUMENT, "not a colour space of the OpenColorIO config");
    lg_params_destroy(p);
}

void exrHalfAndLegacyNames(void**) {
    Images img;
    auto buffers = img.buffers();
    lg_params* p = test_params();
    LG_CHECK(lg_params_set_int(p, "half", 1));
    LG_CHECK(lg_params_set_string(p, "aov_naming", "legacy"));
    LG_CHECK(lg_params_set_string(p, "compression", "piz"));
    const std::string path = tmpPath("legacy.exr");
    LG_CHECK(lg_image_write(ctx, path.c_str(), img.w, img.h, buffers.data(), buffers.size(), p));
    OIIO::ImageSpec spec;
    const std::vector<float> px = readAll(path, spec);
    assert_true(spec.format == OIIO::TypeDesc::HALF);
    const int direct = channelIndex(spec, "direct.R");
    channelIndex(spec, "emission.B");
    for (size_t i = 0; i < size_t(img.w) * img.h; ++i)
        assert_true(std::fabs(px[i * spec.nchannels + direct] - img.single[i * 3]) <= 1e-3f * (1 + std::fabs(img.single[i * 3])));
    LG_CHECK(lg_params_set_string(p, "aov_naming", "fancy"));
    LG_EXPECT_ERROR(lg_image_write(ctx, path.c_str(), img.w, img.h, buffers.data(), buffers.size(), p),
                    LG_ERROR_INVALID_ARGUMENT, "aov_naming");
    LG_CHECK(lg_params_set_string(p, "aov_naming", "default"));
    LG_CHECK(lg_params_set_string(p, "compression", "lzma"));
    LG_EXPECT_ERROR(lg_image_write(ctx, path.c_str(), img.w, img.h, buffers.data(), buffers.size(), p),
                    LG_ERROR_INVALID_ARGUMENT, "compression");
    lg_params_destroy(p);
}

void previewIsColourManaged(void**) {
    // Linear 0.5 encodes to sRGB 0.7354 (188/255); 0.0031308 is the curve's knee; 1 and above clip.
    const int w = 4, h = 1;
    float beauty[16] = {0.5f, 0.5f, 0.5f, 1, 0.0f, 0.0031308f, 1.0f, 1, 4.0f, 0.2140f, 0.0f, 1, 0, 0, 0, 0};
    lg_aov_buffer b = {LG_AOV_BEAUTY, 0, beauty, 4, 4 * w};
    const std::string path = tmpPath("preview.png");
    LG_CHECK(lg_image_write(ctx, path.c_str(), w, h, &b, 1, nullptr));
    OIIO::ImageSpec spec;
    const std::vector<float> px = readAll(path, spec);
    assert_int_equal(spec.nchannels, 3);
    assert_true(spec.format == OIIO::TypeDesc::UINT8);
    const int expected[12] = {188, 188, 188, 0, 10, 255, 255, 128, 0, 0, 0, 0};
    for (int i = 0; i < 12; ++i) {
        const int got = int(std::lround(px[i] * 255));
        if (std::abs(got - expected[i]) > 1) fail_msg("preview channel %d: %d, expected %d", i, got, expected[i]);
    }
    // One stop of exposure doubles the linear value before the display transform.
    lg_params* p = test_params();
    LG_CHECK(lg_params_set_float(p, "exposure", 1));
    LG_CHECK(lg_image_write(ctx, path.c_str(), w, h, &b, 1, p));
    const std::vector<float> brighter = readAll(path, spec);
    assert_int_equal(std::lround(brighter[0] * 255), 255);  // 0.5 * 2 = 1.0
    LG_CHECK(lg_params_set_string(p, "display", "P3-D65"));
    LG_EXPECT_ERROR(lg_image_write(ctx, path.c_str(), w, h, &b, 1, p), LG_ERROR_INVALID_ARGUMENT, "P3-D65");
    LG_CHECK(lg_params_set_string(p, "display", "sRGB"));
    LG_CHECK(lg_params_set_string(p, "view", "Filmic"));
    LG_EXPECT_ERROR(lg_image_write(ctx, path.c_str(), w, h, &b, 1, p), LG_ERROR_INVALID_ARGUMENT, "Filmic");
    LG_CHECK(lg_params_set_string(p, "view", "Raw"));
    LG_CHECK(lg_image_write(ctx, path.c_str(), w, h, &b, 1, p));
    lg_params_destroy(p);
}

void writeErrors(void**) {
    Images img;
    auto buffers = img.buffers();
    LG_EXPECT_ERROR(lg_image_write(ctx, "/nonexistent/dir/out.exr", img.w, img.h, buffers.data(), buffers.size(), nullptr),
                    LG_ERROR_IO, "/nonexistent/dir/out.exr");
    LG_EXPECT_ERROR(lg_image_write(ctx, tmpPath("noext").c_str(), img.w, img.h, buffers.data(), buffers.size(), nullptr),
                    LG_ERROR_INVALID_ARGUMENT, "extension");
    LG_EXPECT_ERROR(lg_image_write(ctx, tmpPath("p.png").c_str(), img.w, img.h, buffers.data() + 1, 1, nullptr),
                    LG_ERROR_INVALID_ARGUMENT, "beauty");
    LG_EXPECT_ERROR(lg_image_write(ctx, tmpPath("z.exr").c_str(), 0, img.h, buffers.data(), buffers.size(), nullptr),
                    LG_ERROR_INVALID_ARGUMENT, "image size");
    LG_EXPECT_ERROR(lg_image_write(ctx, nullptr, img.w, img.h, buffers.data(), buffers.size(), nullptr),
                    LG_ERROR_INVALID_ARGUMENT, "'path'");
}

// lg_image_check_path says up front what lg_image_write would refuse, and writes nothing.
void checkPathBeforeWriting(void**) {
    LG_CHECK(lg_image_check_path(tmpPath("ok.exr").c_str()));
    LG_CHECK(lg_image_check_path(tmpPath("ok.PNG").c_str()));
    LG_CHECK(lg_image_check_path("relative.exr"));
    assert_null(std::fopen(tmpPath("ok.exr").c_str(), "r"));
    LG_EXPECT_ERROR(lg_image_check_path("/nonexistent/dir/out.exr"), LG_ERROR_IO, "'/nonexistent/dir' does not exist");
    LG_EXPECT_ERROR(lg_image_check_path(tmpPath("noext").c_str()), LG_ERROR_INVALID_ARGUMENT, "no file extension");
    LG_EXPECT_ERROR(lg_image_check_path(tmpPath("out.xyz").c_str()), LG_ERROR_INVALID_ARGUMENT, "'.xyz'");
    LG_EXPECT_ERROR(lg_image_check_path(test_tmp_dir()), LG_ERROR_INVALID_ARGUMENT, "no file extension");
    const std::string directory = tmpPath("dir.exr");
    assert_int_equal(mkdir(directory.c_str(), 0755) == 0 || errno == EEXIST, 1);
    LG_EXPECT_ERROR(lg_image_check_path(directory.c_str()), LG_ERROR_IO, "is a directory");
    LG_EXPECT_ERROR(lg_image_check_path(nullptr), LG_ERROR_INVALID_ARGUMENT, "'path'");
}

int setup(void**) { return lg_context_create(&ctx) == LG_OK ? 0 : -1; }
int teardown(void**) { return lg_context_release(ctx) == LG_OK ? 0 : -1; }

}  // namespace

int main() {
    const CMUnitTest tests[] = {
        cmocka_unit_test(exrRoundTrip),
        cmocka_unit_test(exrHalfAndLegacyNames),
        cmocka_unit_test(previewIsColourManaged),
        cmocka_unit_test(exrNamesItsColourSpace),
        cmocka_unit_test(writeErrors),
        cmocka_unit_test(checkPathBeforeWriting),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
