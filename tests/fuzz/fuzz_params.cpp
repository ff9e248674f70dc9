// libFuzzer harness: a byte string read as a sequence of parameter settings (name chosen from
// the registry or made up, typed value), then handed to every consumer. Bad values must be
// refused with a status; nothing may crash.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "lightgraph.h"

namespace {

struct Reader {
    const uint8_t* data;
    size_t size, at = 0;
    uint8_t byte() { return at < size ? data[at++] : 0; }
    double number() {
        double v = 0;
        uint8_t raw[8] = {};
        for (int i = 0; i < 8; ++i) raw[i] = byte();
        std::memcpy(&v, raw, sizeof v);
        return v;
    }
    // A fuzzed integer (converting an out-of-range double would itself be undefined).
    int64_t integer() {
        const double v = number();
        return std::isfinite(v) && std::fabs(v) < 9e18 ? int64_t(v) : int64_t(byte()) - 128;
    }
    std::string text() {
        const size_t n = byte() % 24;
        std::string s;
        for (size_t i = 0; i < n; ++i) s += char(byte());
        return s;
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static lg_context* context = [] {
        lg_context* c = nullptr;
        lg_context_create(&c);
        lg_context_set_threads(c, 1);
        lg_context_set_memory_limit(c, 64u << 20);
        return c;
    }();
    static lg_volume* volume = [] {
        const float d[8] = {1, 0.5f, 0.25f, 1, 0, 1, 0.5f, 1};
        const double origin[3] = {0, 0, 0};
        lg_volume* v = nullptr;
        lg_volume_create_dense(context, d, d, 2, 2, 2, 0.5, origin, &v);
        return v;
    }();
    Reader in{data, size};
    size_t count = 0;
    lg_param_count(&count);
    lg_params* params = nullptr;
    lg_params_create(&params);
    const int settings = in.byte() % 8;
    for (int s = 0; s < settings; ++s) {
        std::string name;
        const uint8_t pick = in.byte();
        if (pick < 224 && count > 0) {
            const char* n = nullptr;
            lg_param_describe(pick % count, nullptr, &n, nullptr, nullptr);
            name = n;
        } else {
            name = in.text();
        }
        switch (in.byte() % 4) {
            case 0: lg_params_set_int(params, name.c_str(), in.integer()); break;
            case 1: lg_params_set_float(params, name.c_str(), in.number()); break;
            case 2: lg_params_set_float3(params, name.c_str(), in.number(), in.number(), in.number()); break;
            default: lg_params_set_string(params, name.c_str(), in.text().c_str());
        }
    }
    lg_scene* scene = nullptr;
    lg_light* light = nullptr;
    lg_camera* camera = nullptr;
    const char* types[] = {"distant", "point", "environment", "spot"};
    if (lg_light_create(context, types[in.byte() % 4], params, &light) != LG_OK) light = nullptr;
    if (lg_scene_create(context, volume, light ? &light : nullptr, light ? 1 : 0, params, &scene) != LG_OK) {
        lg_scene_create(context, volume, light ? &light : nullptr, light ? 1 : 0, nullptr, &scene);
    }
    if (lg_camera_create(context, params, &camera) != LG_OK) lg_camera_create(context, nullptr, &camera);
    float pixels[4 * 4 * 4];
    const lg_aov_buffer buffer = {LG_AOV_BEAUTY, 0, pixels, 4, 16};
    lg_render_tile(context, scene, camera, nullptr, params, 4, 4, 0, 0, 4, 4, &buffer, 1);
    lg_params* small = nullptr;  // keep graph work bounded whatever the fuzzed parameters say
    lg_params_create(&small);
    lg_params_set_int(small, "iterations", 1);
    lg_params_set_int(small, "points", 8);
    lg_graph* graph = nullptr;
    lg_graph_create(context, scene, small, &graph);
    // Likewise the bake's path-traced probes (their range is tested in tests/c): a few hundred.
    lg_params_set_int(params, "probes", 16 + in.byte() * 2);
    lg_msg* msg = nullptr;
    if (graph && lg_msg_bake(context, graph, scene, params, &msg) == LG_OK) lg_msg_release(msg);
    lg_graph_release(graph);
    lg_params_destroy(small);
    lg_camera_release(camera);
    lg_scene_release(scene);
    lg_light_release(light);
    lg_params_destroy(params);
    return 0;
}
