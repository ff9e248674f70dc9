#include "scene_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

using nlohmann::json;

namespace {

// A value as a message shows it: invalid UTF-8 (a `--set` value that is not JSON is kept as raw
// bytes) replaced rather than thrown on, and long values cut short.
std::string shown(const json& value) {
    std::string text = value.dump(-1, ' ', false, json::error_handler_t::replace);
    if (text.size() > 200) text = text.substr(0, 200) + "...";
    return text;
}

[[noreturn]] void bad(const std::string& where, const std::string& path, const std::string& why) {
    throw Failure{where + ": " + (path.empty() ? "" : path + ": ") + why, LG_ERROR_INVALID_ARGUMENT};
}

// The registry, as scope -> name -> type.
const std::map<std::string, std::map<std::string, lg_param_type>>& registry() {
    static const auto table = [] {
        std::map<std::string, std::map<std::string, lg_param_type>> t;
        size_t count = 0;
        lg_param_count(&count);
        for (size_t i = 0; i < count; ++i) {
            const char *scope, *name;
            lg_param_type type;
            lg_param_describe(i, &scope, &name, &type, nullptr);
            t[scope][name] = type;
        }
        return t;
    }();
    return table;
}

std::string ownersOf(const std::string& name) {
    std::string owners;
    for (const auto& [scope, names] : registry())
        if (names.count(name)) owners += (owners.empty() ? "" : ", ") + scope;
    return owners;
}

// Sets one JSON value as parameter `name` of `scope`, checking its JSON type against the registry.
void setParam(Params& params, const std::string& scope, const std::string& name, const json& value,
              const std::string& where, const std::string& path) {
    const auto& names = registry().at(scope);
    const auto it = names.find(name);
    if (it == names.end()) {
        const std::string owners = ownersOf(name);
        if (!owners.empty()) bad(where, path, "'" + name + "' is not a " + scope + " parameter (it is a " + owners + " one)");
        // Unknown everywhere: let the library say so, with its suggestion.
        Params probe;
        lg_params_set_float(probe.get(), name.c_str(), 0);
        bad(where, path, lg_last_error());
    }
    const auto expect = [&](bool ok, const char* what) {
        if (!ok) bad(where, path, "expected " + std::string(what) + ", got " + shown(value));
    };
    lg_status status = LG_OK;
    switch (it->second) {
        case LG_PARAM_INT:
            expect((value.is_number_integer() && !(value.is_number_unsigned() && value.get<uint64_t>() > uint64_t(INT64_MAX))) ||
                       (value.is_number_float() && std::fabs(value.get<double>()) < 9.2e18 &&
                                                 value.get<double>() == std::trunc(value.get<double>())),
                   "an integer");
            status = lg_params_set_int(params.get(), name.c_str(), value.get<int64_t>());
            break;
        case LG_PARAM_FLOAT:
            expect(value.is_number(), "a number");
            status = lg_params_set_float(params.get(), name.c_str(), value.get<double>());
            break;
        case LG_PARAM_FLOAT3:
            if (value.is_number()) {  // one number for all three components
                status = lg_params_set_float3(params.get(), name.c_str(), value.get<double>(), value.get<double>(),
                                              value.get<double>());
                break;
            }
            expect(value.is_array() && value.size() == 3 && value[0].is_number() && value[1].is_number() &&
                       value[2].is_number(),
                   "a number or an array of three numbers");
            status = lg_params_set_float3(params.get(), name.c_str(), value[0].get<double>(), value[1].get<double>(),
                                          value[2].get<double>());
            break;
        default:
            expect(value.is_string(), "a string");
            status = lg_params_set_string(params.get(), name.c_str(), value.get<std::string>().c_str());
    }
    if (status != LG_OK) bad(where, path, lg_last_error());
}

void requireObject(const json& value, const std::string& where, const std::string& path) {
    if (!value.is_object()) bad(where, path, "expected an object, got " + shown(value));
}

// Fills `params` with every key of `object` except `structural` ones, for `scope`.
std::unique_ptr<Params> paramsOf(const json& object, const std::string& scope, const std::set<std::string>& structural,
                                 const std::string& where, const std::string& path) {
    auto params = std::make_unique<Params>();
    if (object.is_null()) return params;
    requireObject(object, where, path);
    for (const auto& [key, value] : object.items())
        if (!structural.count(key)) setParam(*params, scope, key, value, where, path + "." + key);
    return params;
}

std::string resolve(const std::string& baseDir, const std::string& path) {
    if (path.empty() || path[0] == '/' || baseDir.empty()) return path;
    return baseDir + "/" + path;
}

std::string stringAt(const json& object, const char* key, const std::string& where, const std::string& path) {
    const json& v = object.at(key);
    if (!v.is_string()) bad(where, path + "." + key, "expected a string, got " + shown(v));
    return v.get<std::string>();
}

const std::set<std::string> kSections = {"description", "color_config", "volume", "shading", "lights", "camera",
                                         "render", "multiple_scattering", "output"};

}  // namespace

namespace {

// "FILE:LINE:COLUMN" (1-based) of a byte offset into a scene text.
std::string locate(const std::string& where, const std::string& text, size_t offset) {
    size_t line = 1, column = 1;
    for (size_t i = 0; i < offset && i < text.size(); ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
    return where + ":" + std::to_string(line) + ":" + std::to_string(column);
}

// The offset of the first '[' or '{' nested deeper than kMaxSceneDepth, or npos. Brackets in
// strings and comments do not count, as the parser skips them; a closing bracket with nothing
// open ends the scan, since the parser stops there with a syntax error of its own.
size_t firstTooDeep(const std::string& text) {
    size_t depth = 0;
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (c == '"') {
            for (++i; i < text.size() && text[i] != '"'; ++i)
                if (text[i] == '\\') ++i;
        } else if (c == '/' && i + 1 < text.size() && (text[i + 1] == '/' || text[i + 1] == '*')) {
            i = text[i + 1] == '/' ? text.find('\n', i) : text.find("*/", i + 2);
            if (i == std::string::npos) return i;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxSceneDepth) return i;
        } else if (c == ']' || c == '}') {
            if (depth-- == 0) return std::string::npos;
        }
    }
    return std::string::npos;
}

// Validates the text as the DOM parser will read it and keeps where the first error is: a
// DOM parse reports a number out of range (1e400) without its position.
class ErrorLocator : public nlohmann::json_sax<json> {
public:
    size_t offset = 0;
    std::string message;
    bool null() override { return true; }
    bool boolean(bool) override { return true; }
    bool number_integer(number_integer_t) override { return true; }
    bool number_unsigned(number_unsigned_t) override { return true; }
    bool number_float(number_float_t, const string_t&) override { return true; }
    bool string(string_t&) override { return true; }
    bool binary(binary_t&) override { return true; }
    bool start_object(std::size_t) override { return true; }
    bool key(string_t&) override { return true; }
    bool end_object() override { return true; }
    bool start_array(std::size_t) override { return true; }
    bool end_array() override { return true; }
    bool parse_error(std::size_t position, const std::string& token, const json::exception& error) override {
        // A syntax error stops at the byte after the one at fault; a number out of range (a
        // parse error only to SAX) after its token, so point at the token's start.
        if (dynamic_cast<const json::parse_error*>(&error)) offset = position > 0 ? position - 1 : 0;
        else offset = position >= token.size() ? position - token.size() : 0;
        message = error.what();
        return false;
    }
};

}  // namespace

json parseScene(const std::string& text, const std::string& where) {
    if (text.size() > kMaxSceneBytes)
        throw Failure{where + ": larger than " + std::to_string(kMaxSceneBytes >> 20) + " MB, the most a scene file may be",
                      LG_ERROR_INVALID_ARGUMENT};
    const size_t deep = firstTooDeep(text);
    if (deep != std::string::npos)
        throw Failure{locate(where, text, deep) + ": nested deeper than " + std::to_string(kMaxSceneDepth) +
                          " levels (a scene needs fewer than 10)",
                      LG_ERROR_INVALID_ARGUMENT};
    ErrorLocator locator;
    if (!json::sax_parse(text, &locator, json::input_format_t::json, /*strict=*/true, /*ignore_comments=*/true)) {
        std::string why = locator.message;
        // Drop "[json.exception.parse_error.101] parse error at line 2, column 15: ", said below.
        for (const char* prefix : {"] ", ": "}) {
            const size_t start = why.find(prefix);
            if (start != std::string::npos && (prefix[0] == ']' || why.compare(0, 11, "parse error") == 0))
                why = why.substr(start + 2);
        }
        throw Failure{locate(where, text, locator.offset) + ": " + why,
                      LG_ERROR_INVALID_ARGUMENT};
    }
    return json::parse(text, nullptr, true, /*ignore_comments=*/true);
}

json readSceneFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Failure{"cannot read scene file '" + path + "'", LG_ERROR_IO};
    // Read at most one chunk past the limit, so that /dev/zero or a pipe cannot exhaust memory.
    std::string text;
    char chunk[1 << 16];
    while (text.size() <= kMaxSceneBytes && (in.read(chunk, sizeof chunk) || in.gcount() > 0))
        text.append(chunk, size_t(in.gcount()));
    if (in.bad()) throw Failure{"cannot read scene file '" + path + "' (is it a directory?)", LG_ERROR_IO};
    return parseScene(text, path);
}

void applyOverrides(json& scene, const std::vector<std::string>& overrides) {
    for (const std::string& o : overrides) {
        const size_t eq = o.find('=');
        if (eq == std::string::npos || eq == 0)
            throw Failure{"--set '" + o + "': expected KEY=VALUE, e.g. shading.density_scale=2", LG_ERROR_INVALID_ARGUMENT};
        const std::string key = o.substr(0, eq), text = o.substr(eq + 1);
        if (firstTooDeep(text) != std::string::npos)
            throw Failure{"--set '" + key + "=...': the value is nested deeper than " + std::to_string(kMaxSceneDepth) +
                              " levels",
                          LG_ERROR_INVALID_ARGUMENT};
        if (size_t(std::count(key.begin(), key.end(), '.')) >= kMaxSceneDepth)
            throw Failure{"--set: the key has more than " + std::to_string(kMaxSceneDepth) + " parts",
                          LG_ERROR_INVALID_ARGUMENT};
        json value = json::parse(text, nullptr, false);
        if (value.is_discarded()) value = text;  // not JSON: a plain string
        std::string pointer;
        std::istringstream parts(key);
        std::string part;
        std::string parent;         // the key up to the current part, for messages
        const json* node = &scene;  // where the path stands so far in the scene, while it exists
        while (std::getline(parts, part, '.')) {
            // A key holds '/' or '~' literally: escaped as JSON pointers want (RFC 6901), or
            // "a/99999999" would address an array element the index checks below never saw.
            std::string token;
            for (const char c : part) token += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
            pointer += "/" + token;
            // An array index may address an element or append one, never pad the array up to it
            // (lights.99999999=... would allocate that many nulls). Past the end of the document a
            // numeric part creates an array (as nlohmann's pointers do), which has no elements yet.
            const bool digits = !part.empty() && part.find_first_not_of("0123456789") == std::string::npos;
            if ((!node || node->is_null()) && digits && part != "0")  // a null becomes an array here
                throw Failure{"--set '" + o + "': index " + part + " is past the end of '" + parent + "' (size 0)",
                              LG_ERROR_INVALID_ARGUMENT};
            if (node && node->is_array()) {
                if (digits && (part.size() > 9 || std::stoul(part) > node->size()))
                    throw Failure{"--set '" + o + "': index " + part + " is past the end of '" + parent +
                                      "' (size " + std::to_string(node->size()) + ")",
                                  LG_ERROR_INVALID_ARGUMENT};
                node = digits && std::stoul(part) < node->size() ? &(*node)[std::stoul(part)] : nullptr;
            } else if (node && node->is_object() && node->contains(part)) {
                node = &(*node)[part];
            } else {
                node = nullptr;
            }
            parent += (parent.empty() ? "" : ".") + part;
        }
        try {
            scene[json::json_pointer(pointer)] = value;
        } catch (const json::exception& e) {
            throw Failure{"--set '" + o + "': " + e.what(), LG_ERROR_INVALID_ARGUMENT};
        }
    }
}

SceneSetup buildScene(lg_context* context, const json& scene, const std::string& where, const std::string& baseDir) {
    requireObject(scene, where, "");
    for (const auto& [key, value] : scene.items())
        if (!kSections.count(key)) {
            std::string all;
            for (const auto& s : kSections) all += (all.empty() ? "" : ", ") + s;
            bad(where, key, "unknown section (sections: " + all + ")");
        }
    SceneSetup setup;

    // The OpenColorIO config every colour of the scene is read under (before any light is made).
    if (scene.contains("color_config")) {
        const json& config = scene["color_config"];
        if (!config.is_string()) bad(where, "color_config", "expected the path of a .ocio file, got " + shown(config));
        const std::string path = config.get<std::string>().empty() ? "" : resolve(baseDir, config.get<std::string>());
        check(lg_context_set_color_config(context, path.c_str()), where + ": color_config");
    }

    // volume: a file or a procedural volume.
    if (!scene.contains("volume")) bad(where, "volume", "missing (give \"file\" or \"procedural\")");
    const json& volume = scene["volume"];
    requireObject(volume, where, "volume");
    if (volume.contains("file") == volume.contains("procedural"))
        bad(where, "volume", "give exactly one of \"file\" and \"procedural\"");
    if (volume.contains("file")) {
        const auto params = paramsOf(volume, "volume", {"file"}, where, "volume");
        const std::string file = resolve(baseDir, stringAt(volume, "file", where, "volume"));
        check(lg_volume_open(context, file.c_str(), params->get(), setup.volume.out()), where + ": volume.file");
    } else {
        const auto params = paramsOf(volume, "procedural", {"procedural"}, where, "volume");
        const std::string kind = stringAt(volume, "procedural", where, "volume");
        check(lg_volume_create_procedural(context, kind.c_str(), params->get(), setup.volume.out()),
              where + ": volume.procedural");
    }

    // lights
    std::vector<lg_light*> lightHandles;
    if (scene.contains("lights")) {
        const json& lights = scene["lights"];
        if (!lights.is_array()) bad(where, "lights", "expected an array of lights");
        for (size_t i = 0; i < lights.size(); ++i) {
            const std::string path = "lights[" + std::to_string(i) + "]";
            requireObject(lights[i], where, path);
            if (!lights[i].contains("type")) bad(where, path, "missing \"type\" (distant, point or environment)");
            const std::string type = stringAt(lights[i], "type", where, path);
            json light = lights[i];
            if (light.contains("map") && light["map"].is_string())
                light["map"] = resolve(baseDir, light["map"].get<std::string>());
            const auto params = paramsOf(light, "light", {"type"}, where, path);
            Light handle;
            check(lg_light_create(context, type.c_str(), params->get(), handle.out()), where + ": " + path);
            lightHandles.push_back(handle.get());
            setup.lights.push_back(std::move(handle));
        }
    }

    const auto shading = paramsOf(scene.value("shading", json()), "shading", {}, where, "shading");
    check(lg_scene_create(context, setup.volume.get(), lightHandles.data(), lightHandles.size(), shading->get(),
                          setup.scene.out()),
          where + ": shading");
    const auto camera = paramsOf(scene.value("camera", json()), "camera", {}, where, "camera");
    check(lg_camera_create(context, camera->get(), setup.camera.out()), where + ": camera");

    const json render = scene.value("render", json::object());
    requireObject(render, where, "render");
    const auto dimension = [&](const char* key, int fallback) {
        if (!render.contains(key)) return fallback;
        const json& v = render[key];
        if (!v.is_number_integer() || v.get<int64_t>() < 1 || v.get<int64_t>() > 65536)
            bad(where, std::string("render.") + key, "expected an integer from 1 to 65536, got " + shown(v));
        return int(v.get<int64_t>());
    };
    setup.width = dimension("width", 960);
    setup.height = dimension("height", 540);
    setup.render = paramsOf(render, "render", {"width", "height", "light_cache"}, where, "render");
    if (render.contains("light_cache")) setup.lightCache = resolve(baseDir, stringAt(render, "light_cache", where, "render"));

    const json ms = scene.value("multiple_scattering", json());
    if (!ms.is_null()) {
        requireObject(ms, where, "multiple_scattering");
        for (const auto& [key, value] : ms.items())
            if (key != "enabled" && key != "graph" && key != "bake" && key != "cache" && key != "rebake")
                bad(where, "multiple_scattering." + key, "unknown key (keys: enabled, graph, bake, cache, rebake)");
        const json enabled = ms.value("enabled", json(true));
        if (!enabled.is_boolean()) bad(where, "multiple_scattering.enabled", "expected true or false");
        setup.multipleScattering = enabled.get<bool>();
        const json rebake = ms.value("rebake", json(false));
        if (!rebake.is_boolean()) bad(where, "multiple_scattering.rebake", "expected true or false");
        setup.rebake = rebake.get<bool>();
        if (ms.contains("cache")) setup.msgCache = resolve(baseDir, stringAt(ms, "cache", where, "multiple_scattering"));
        setup.graph = paramsOf(ms.value("graph", json()), "graph", {}, where, "multiple_scattering.graph");
        setup.bake = paramsOf(ms.value("bake", json()), "msg", {}, where, "multiple_scattering.bake");
    } else {
        setup.graph = std::make_unique<Params>();
        setup.bake = std::make_unique<Params>();
    }

    const json output = scene.value("output", json());
    setup.image = paramsOf(output, "image", {"exr", "preview"}, where, "output");
    if (output.is_object()) {
        if (output.contains("exr")) setup.exrPath = resolve(baseDir, stringAt(output, "exr", where, "output"));
        if (output.contains("preview")) setup.previewPath = resolve(baseDir, stringAt(output, "preview", where, "output"));
    }
    return setup;
}

SceneSetup prepareScene(lg_context* context, json scene, const std::vector<std::string>& overrides,
                        const std::string& where, const std::string& baseDir) {
    applyOverrides(scene, overrides);
    return buildScene(context, scene, where, baseDir);
}
