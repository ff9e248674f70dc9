#include "image/plugin_loader.h"

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <vector>

#include <dlfcn.h>

#include "core/error.h"
#include "lightgraph.h"

namespace lg {

namespace {

namespace fs = std::filesystem;

struct LoadResult {
    const plugin::ImagePlugin* plugin = nullptr;
    std::string failures;  // one "path: why" per place tried
};

// The directory of the binary this code is linked into (liblightgraph, or a program that links
// the library's objects), found from one of its own addresses.
fs::path ownDirectory() {
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&imagePlugin), &info) == 0 || !info.dli_fname) return {};
    std::error_code error;
    const fs::path self = fs::canonical(info.dli_fname, error);
    return error ? fs::path(info.dli_fname).parent_path() : self.parent_path();
}

std::vector<fs::path> candidates() {
    if (const char* forced = std::getenv("LIGHTGRAPH_IMAGE_PLUGIN"); forced && *forced) return {fs::path(forced)};
    const fs::path here = ownDirectory();
    return {here / plugin::kImagePluginFile, here / "lightgraph" / plugin::kImagePluginFile};
}

LoadResult load() {
    LoadResult result;
    for (const fs::path& path : candidates()) {
        const auto note = [&](const std::string& why) {
            result.failures += "\n  " + path.string() + ": " + why;
        };
        std::error_code error;
        if (!fs::exists(path, error)) {
            note("absent");
            continue;
        }
        // Never closed: the plugin lives as long as the process, like OpenImageIO's own state.
        void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!module) {
            const char* why = dlerror();
            note(why ? why : "dlopen failed");
            continue;
        }
        using Entry = const plugin::ImagePlugin* (*)();
        const auto entry = reinterpret_cast<Entry>(dlsym(module, plugin::kImagePluginEntry));
        const plugin::ImagePlugin* found = entry ? entry() : nullptr;
        if (!found) {
            note(std::string("no ") + plugin::kImagePluginEntry);
        } else if (found->abi != plugin::kImagePluginAbi || found->libraryVersion != LG_VERSION_NUMBER) {
            note("built for another LightGraph (version " + std::to_string(found->libraryVersion) + ", plugin ABI " +
                 std::to_string(found->abi) + "; this library is " + std::to_string(LG_VERSION_NUMBER) + ", " +
                 std::to_string(plugin::kImagePluginAbi) + ")");
        } else {
            result.plugin = found;
            return result;
        }
    }
    return result;
}

}  // namespace

const plugin::ImagePlugin& imagePlugin(const std::string& purpose) {
    static std::once_flag once;
    static LoadResult loaded;
    std::call_once(once, [] { loaded = load(); });
    if (!loaded.plugin)
        fail(Status::Unsupported, purpose + " needs LightGraph's OpenImageIO plugin (" + plugin::kImagePluginFile +
                                      ": every image format but EXR), which could not be loaded; looked at:" +
                                      loaded.failures + "\n(set LIGHTGRAPH_IMAGE_PLUGIN to its path)");
    return *loaded.plugin;
}

}  // namespace lg
