// libFuzzer harness: arbitrary bytes as a .vdb file, opened as a volume, inspected, and read as
// a multiple-scattering grid. Every outcome must be a status, never a crash or a leak.
#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>

#include "lightgraph.h"

namespace {

struct Fixture {
    lg_context* context = nullptr;
    lg_scene* scene = nullptr;
    std::string path;
    Fixture() {
        lg_context_create(&context);
        lg_context_set_threads(context, 1);
        const float one = 1;
        const double origin[3] = {0, 0, 0};
        lg_volume* volume = nullptr;
        lg_volume_create_dense(context, &one, nullptr, 1, 1, 1, 1.0, origin, &volume);
        lg_scene_create(context, volume, nullptr, 0, nullptr, &scene);
        lg_volume_release(volume);
        path = "/tmp/lg_fuzz_vdb_" + std::to_string(getpid()) + ".vdb";
    }
    ~Fixture() { unlink(path.c_str()); }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static Fixture fixture;
    FILE* f = std::fopen(fixture.path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    lg_volume* volume = nullptr;
    if (lg_volume_open(fixture.context, fixture.path.c_str(), nullptr, &volume) == LG_OK) lg_volume_release(volume);
    lg_vdb_info* info = nullptr;
    if (lg_vdb_inspect(fixture.context, fixture.path.c_str(), &info) == LG_OK) lg_vdb_info_release(info);
    lg_msg* msg = nullptr;
    if (lg_msg_read(fixture.context, fixture.scene, fixture.path.c_str(), &msg) == LG_OK) lg_msg_release(msg);
    return 0;
}
