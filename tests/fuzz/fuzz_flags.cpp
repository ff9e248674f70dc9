// libFuzzer harness: the original LightGraph command line (legacy.cpp), one argument per line of
// the input, after "-vdbIn <a small cloud>". Parsing and the scene it maps to must end in a
// Failure with a message or a scene the scene builder accepts or refuses cleanly, never a crash.
#include <cstdint>
#include <string>
#include <unistd.h>
#include <vector>

#include "legacy.h"
#include "scene_file.h"

namespace {

struct Fixture {
    lg_context* context = nullptr;
    std::string vdb;
    Fixture() {
        lg_context_create(&context);
        lg_context_set_threads(context, 1);
        lg_params* params = nullptr;
        lg_params_create(&params);
        lg_params_set_int(params, "resolution", 8);
        lg_volume* volume = nullptr;
        lg_volume_create_procedural(context, "cloud", params, &volume);
        vdb = "/tmp/lg_fuzz_flags_" + std::to_string(getpid()) + ".vdb";
        lg_volume_write(volume, vdb.c_str());
        lg_volume_release(volume);
        lg_params_destroy(params);
    }
    ~Fixture() { unlink(vdb.c_str()); }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static Fixture fixture;
    std::vector<std::string> args = {"-vdbIn", fixture.vdb};
    std::string arg;
    for (size_t i = 0; i < size; ++i) {
        if (data[i] == '\n') {
            args.push_back(arg);
            arg.clear();
        } else {
            arg += char(data[i]);
        }
    }
    if (!arg.empty()) args.push_back(arg);
    try {
        nlohmann::json scene = legacyScene(args);
        // Whatever the flags ask for, keep the work small: the parsing and mapping are under test.
        scene["render"]["width"] = 4;
        scene["render"]["height"] = 4;
        scene["multiple_scattering"]["graph"]["iterations"] = 1;
        scene["multiple_scattering"]["graph"]["points"] = 8;
        const SceneSetup setup = prepareScene(fixture.context, std::move(scene), {}, "command line", "/nonexistent");
        (void)setup;
    } catch (const Failure&) {  // only the command line's own errors: any other exception is a finding
    }
    return 0;
}
