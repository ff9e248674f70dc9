// libFuzzer harness: arbitrary text as a JSON scene file of the command line, with a --set
// override drawn from it too. Every outcome must be a Failure with a message, never a crash.
#include <cstdint>
#include <string>

#include "scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static lg_context* context = [] {
        lg_context* c = nullptr;
        lg_context_create(&c);
        lg_context_set_threads(c, 1);
        return c;
    }();
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        nlohmann::json scene = nlohmann::json::parse(text, nullptr, true, true);
        const size_t newline = text.rfind('\n');
        if (newline != std::string::npos) applyOverrides(scene, {text.substr(newline + 1)});
        if (scene.is_object()) {  // keep the volume tiny whatever the input asks for
            scene["volume"] = {{"procedural", "cloud"}, {"resolution", 8}};
            if (scene.contains("multiple_scattering") && scene["multiple_scattering"].is_object())
                scene["multiple_scattering"]["graph"] = {{"iterations", 1}, {"points", 8}};
        }
        SceneSetup setup = buildScene(context, scene, "fuzz.json", "/nonexistent");
        (void)setup;
    } catch (const Failure&) {
    } catch (const nlohmann::json::exception&) {
    }
    return 0;
}
