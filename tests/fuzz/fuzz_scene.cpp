// libFuzzer harness: arbitrary bytes as the text of a scene file, through exactly what
// `lightgraph render SCENE.json --set LINE` runs before rendering (parseScene, then
// prepareScene), with the override drawn from the input's last line. Every outcome must be a
// Failure with a message: any other exception escaping here is a finding, as it would abort the
// command line without the last-resort handler.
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
        nlohmann::json scene = parseScene(text, "fuzz.json");
        // Keep the volume tiny whatever the input asks for (the volume is built here; the graph
        // and the render are not, so their sizes do not matter).
        if (scene.is_object()) scene["volume"] = {{"procedural", "cloud"}, {"resolution", 8}};
        std::vector<std::string> overrides;
        const size_t newline = text.rfind('\n');
        if (newline != std::string::npos && text.compare(newline + 1, 6, "volume") != 0)
            overrides.push_back(text.substr(newline + 1));
        const SceneSetup setup = prepareScene(context, std::move(scene), overrides, "fuzz.json", "/nonexistent");
        (void)setup;
    } catch (const Failure&) {
    }
    return 0;
}
