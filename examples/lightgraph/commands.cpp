#include "commands.h"

#include <chrono>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <vector>

#include <unistd.h>

#include "cli_support.h"
#include "progress.h"
#include "scene_file.h"

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::string directoryOf(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? "" : path.substr(0, slash);
}

// scene.json -> scene.exr in the working directory.
std::string defaultExr(const std::string& scenePath) {
    std::string name = scenePath.substr(scenePath.find_last_of('/') + 1);
    const size_t dot = name.find_last_of('.');
    return (dot == std::string::npos ? name : name.substr(0, dot)) + ".exr";
}

// The preview a render writes: --preview's; else, when -o moved the EXR, the scene's preview
// beside it, named after it with the preview's own extension (out/a.exr -> out/a.png), so that
// -o never leaves a file by the scene; else the scene's.
std::string previewPathFor(const RenderOptions& options, const std::string& scenePreview, const std::string& exr) {
    if (!options.previewPath.empty()) return options.previewPath;
    if (scenePreview.empty() || options.exrPath.empty()) return scenePreview;
    std::string extension = std::filesystem::path(scenePreview).extension().string();
    return std::filesystem::path(exr).replace_extension(extension.empty() ? ".png" : extension).string();
}

// A grid file (.vdb) can be written at `path`: its directory exists and is writable.
void checkGridPath(const std::string& path, const std::string& what) {
    const size_t slash = path.find_last_of('/');
    const std::string directory = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
    if (access(directory.c_str(), W_OK) != 0)
        throw Failure{what + ": cannot write '" + path + "': directory '" + directory + "' " +
                          (errno == ENOENT ? "does not exist" : "is not writable"),
                      LG_ERROR_IO};
}

// Every file a render will write is checked before the work starts, not after it.
void checkOutputs(const SceneSetup& s, const std::vector<std::string>& images) {
    for (const std::string& image : images)
        if (!image.empty()) check(lg_image_check_path(image.c_str()), "output");
    if (!s.msgCache.empty() && (s.rebake || !std::ifstream(s.msgCache)))
        checkGridPath(s.msgCache, "multiple_scattering.cache");
    if (!s.lightCache.empty()) checkGridPath(s.lightCache, "render.light_cache");
}

struct Loaded {
    Context context;
    SceneSetup setup;
};

// The command line's colour options over the scene's own.
void applyColorOptions(nlohmann::json& scene, const RenderOptions& options) {
    if (!options.colorConfig.empty()) {
        char* absolute = realpath(options.colorConfig.c_str(), nullptr);
        if (!absolute)
            throw Failure{"--color-config: cannot open '" + options.colorConfig + "': " + std::strerror(errno), LG_ERROR_IO};
        scene["color_config"] = std::string(absolute);
        std::free(absolute);
    }
    const std::pair<const char*, const std::string*> outputs[] = {
        {"display", &options.display}, {"view", &options.view}, {"look", &options.look}};
    for (const auto& [key, value] : outputs) {
        if (value->empty()) continue;
        if (!scene.contains("output") || !scene["output"].is_object()) scene["output"] = nlohmann::json::object();
        scene["output"][key] = *value;
    }
}

Loaded load(nlohmann::json scene, const std::string& where, const std::string& baseDir, const RenderOptions& options,
            const CommonOptions& common, ProgressPrinter& progress) {
    applyColorOptions(scene, options);
    Loaded l;
    check(lg_context_create(l.context.out()));
    check(lg_context_set_threads(l.context.get(), common.threads));
    progress.attach(l.context.get());
    attachLogPrinter(l.context.get(), common.verbose);
    l.setup = prepareScene(l.context.get(), std::move(scene), options.overrides, where, baseDir);
    return l;
}

// Beauty, single, multiple and emission side by side, each over black, as one preview image.
void writeContactSheet(lg_context* context, const std::string& path, int w, int h, const std::vector<float>* aovs[4],
                       const lg_params* image) {
    std::vector<float> sheet(size_t(4) * w * h * 4, 0.0f);
    for (int a = 0; a < 4; ++a) {
        const int channels = a == 0 ? 4 : 3;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const float* src = &(*aovs[a])[(size_t(y) * w + x) * channels];
                float* dst = &sheet[(size_t(y) * 4 * w + size_t(a) * w + x) * 4];
                dst[0] = src[0];
                dst[1] = src[1];
                dst[2] = src[2];
                dst[3] = 1;
            }
    }
    const lg_aov_buffer buffer = {LG_AOV_BEAUTY, 0, sheet.data(), 4, 16 * int64_t(w)};
    check(lg_image_write(context, path.c_str(), 4 * w, h, &buffer, 1, image), "--contact-sheet");
}

// The scene's light caches from render.light_cache when that file holds this scene's; true
// when read. A file of another scene's caches (a light or the density changed) is rebuilt after;
// anything else there (not light caches, corrupt) is an error, never overwritten.
bool readLightCaches(Loaded& l, const CommonOptions& common) {
    const std::string& path = l.setup.lightCache;
    if (path.empty() || !std::ifstream(path)) return false;
    const lg_status status = lg_scene_read_light_caches(l.context.get(), l.setup.scene.get(), path.c_str());
    if (status == LG_OK) {
        if (common.verbose) std::printf("light caches: read %s\n", path.c_str());
        return true;
    }
    if (status != LG_ERROR_INVALID_ARGUMENT) check(status, "render.light_cache");
    if (!common.quiet) std::fprintf(stderr, "render.light_cache: %s; rebuilding them\n", lg_last_error());
    return false;
}

// The multiple-scattering grid: read from the cache when it exists, else baked (and cached).
Msg multipleScattering(Loaded& l, const CommonOptions& common, const std::string& graphDumpDir = "") {
    Msg msg;
    SceneSetup& s = l.setup;
    if (!s.msgCache.empty() && !s.rebake && std::ifstream(s.msgCache)) {
        check(lg_msg_read(l.context.get(), s.scene.get(), s.msgCache.c_str(), msg.out()), "multiple_scattering.cache");
        if (common.verbose) std::printf("multiple scattering: read %s\n", s.msgCache.c_str());
        return msg;
    }
    const auto start = Clock::now();
    Graph graph;
    check(lg_graph_create(l.context.get(), s.scene.get(), s.graph->get(), graph.out()), "multiple_scattering.graph");
    const double graphSeconds = secondsSince(start);
    check(lg_msg_bake(l.context.get(), graph.get(), nullptr, s.bake->get(), msg.out()), "multiple_scattering.bake");
    if (!s.msgCache.empty()) check(lg_msg_write(msg.get(), s.msgCache.c_str()), "multiple_scattering.cache");
    if (!graphDumpDir.empty()) {
        size_t iterations = 0;
        lg_graph_iteration_count(graph.get(), &iterations);
        for (size_t i = 0; i < iterations; ++i) {
            char name[32];
            std::snprintf(name, sizeof name, "/graph_%04zu.ply", i);
            check(lg_graph_write_ply(graph.get(), msg.get(), i, (graphDumpDir + name).c_str()), "graph dump");
        }
    }
    if (common.verbose) {
        double points, edges, paths, lighting, diffusion, raster;
        lg_graph_stage_seconds(graph.get(), "points", &points);
        lg_graph_stage_seconds(graph.get(), "edges", &edges);
        lg_graph_stage_seconds(graph.get(), "paths", &paths);
        lg_msg_stage_seconds(msg.get(), "lighting", &lighting);
        lg_msg_stage_seconds(msg.get(), "diffusion", &diffusion);
        lg_msg_stage_seconds(msg.get(), "rasterization", &raster);
        std::printf("create-graph %.2f s (CPU: points %.2f, edges %.2f, paths %.2f)\n", graphSeconds, points, edges, paths);
        std::printf("bake-MSG     %.2f s (CPU: lighting %.2f, diffusion %.2f; rasterization %.2f)\n",
                    secondsSince(start) - graphSeconds, lighting, diffusion, raster);
        double probes = 0, estimated = 0, energy = 0, ratio = 0, graphError = 0, msToSingle = 0, skipped = 0, probeSeconds = 0;
        lg_msg_quality(msg.get(), "probes", &probes);
        lg_msg_quality(msg.get(), "skipped", &skipped);
        lg_msg_quality(msg.get(), "estimated_error", &estimated);
        lg_msg_quality(msg.get(), "energy_error", &energy);
        lg_msg_quality(msg.get(), "graph_ratio", &ratio);
        lg_msg_quality(msg.get(), "graph_error", &graphError);
        lg_msg_quality(msg.get(), "ms_to_single", &msToSingle);
        lg_msg_quality(msg.get(), "seconds", &probeSeconds);
        if (skipped > 0)
            std::printf("quality      multiple scattering %.2f%% of single: bake skipped\n", 100 * msToSingle);
        else if (probes > 0)
            std::printf("quality      estimated MS error %.1f%% (energy +/-%.1f%%; graph alone x%.2f, error %.1f%%), "
                        "MS/SS %.2f, %d probes in %.2f s\n",
                        100 * estimated, 100 * energy, ratio, 100 * graphError, msToSingle, int(probes), probeSeconds);
        else
            std::printf("quality      not calibrated (calibration off)\n");
    }
    return msg;
}

int report(const Failure& f, const char* command) {
    std::fprintf(stderr, "lightgraph %s: %s\n", command, f.message.c_str());
    return exitCodeFor(f.status);
}


}  // namespace

int exitCodeFor(int status) { return status == LG_ERROR_INVALID_ARGUMENT ? 2 : 1; }

int reportUnexpected(const std::exception& e, const char* command) {
    const bool memory = dynamic_cast<const std::bad_alloc*>(&e) != nullptr;
    std::fprintf(stderr, "lightgraph %s: %s%s\n", command, memory ? "out of memory: " : "internal error (please report): ",
                 e.what());
    return 1;
}

int runRender(const RenderOptions& options, const CommonOptions& common) {
    try {
        return renderScene(readSceneFile(options.scenePath), options.scenePath, directoryOf(options.scenePath), options,
                           common);
    } catch (const Failure& f) {
        return report(f, "render");
    } catch (const std::exception& e) {
        return reportUnexpected(e, "render");
    }
}

int renderScene(const nlohmann::json& scene, const std::string& where, const std::string& baseDir,
                const RenderOptions& options, const CommonOptions& common) {
    try {
        ProgressPrinter progress(common.quiet);
        const auto start = Clock::now();
        Loaded l = load(scene, where, baseDir, options, common, progress);
        SceneSetup& s = l.setup;
        const std::string exr = !options.exrPath.empty() ? options.exrPath
                                : !s.exrPath.empty()     ? s.exrPath
                                                         : defaultExr(options.scenePath);
        const std::string preview = previewPathFor(options, s.previewPath, exr);
        checkOutputs(s, {exr, preview, options.contactSheet});
        const double loadSeconds = secondsSince(start);
        const bool cachesRead = readLightCaches(l, common);  // before the bake, which reads them too
        Msg msg;
        if (s.multipleScattering) msg = multipleScattering(l, common, options.graphDumpDir);
        if (!s.lightCache.empty() && !cachesRead)
            check(lg_scene_write_light_caches(l.context.get(), s.scene.get(), s.render->get(), s.lightCache.c_str()),
                  "render.light_cache");

        const int w = s.width, h = s.height;
        std::vector<float> beauty(size_t(w) * h * 4), single(size_t(w) * h * 3), multiple(single.size()),
            emission(single.size());
        const lg_aov_buffer buffers[] = {
            {LG_AOV_BEAUTY, 0, beauty.data(), 4, 4 * int64_t(w)},
            {LG_AOV_SINGLE, 0, single.data(), 3, 3 * int64_t(w)},
            {LG_AOV_MULTIPLE, 0, multiple.data(), 3, 3 * int64_t(w)},
            {LG_AOV_EMISSION, 0, emission.data(), 3, 3 * int64_t(w)},
        };
        const auto renderStart = Clock::now();
        check(lg_render_tile(l.context.get(), s.scene.get(), s.camera.get(), msg.get(), s.render->get(), w, h, 0, 0, w,
                             h, buffers, 4),
              "render");
        const double renderSeconds = secondsSince(renderStart);
        check(lg_image_write(l.context.get(), exr.c_str(), w, h, buffers, 4, s.image->get()), "output");
        if (!preview.empty()) check(lg_image_write(l.context.get(), preview.c_str(), w, h, buffers, 1, s.image->get()), "output");
        if (!options.contactSheet.empty()) {
            const std::vector<float>* aovs[4] = {&beauty, &single, &multiple, &emission};
            writeContactSheet(l.context.get(), options.contactSheet, w, h, aovs, s.image->get());
        }
        if (common.verbose) std::printf("load %.2f s, render %.2f s (%dx%d)\n", loadSeconds, renderSeconds, w, h);
        if (!common.quiet)
            std::printf("wrote %s%s%s\n", exr.c_str(), preview.empty() ? "" : ", ", preview.c_str());
        return 0;
    } catch (const Failure& f) {
        return report(f, "render");
    } catch (const std::exception& e) {
        return reportUnexpected(e, "render");
    }
}

int runBake(const RenderOptions& options, const CommonOptions& common) {
    try {
        ProgressPrinter progress(common.quiet);
        Loaded l = load(readSceneFile(options.scenePath), options.scenePath, directoryOf(options.scenePath), options,
                        common, progress);
        l.setup.msgCache = options.exrPath;  // -o: where the grid goes
        l.setup.rebake = true;
        checkGridPath(options.exrPath, "-o");
        Msg msg = multipleScattering(l, common);
        if (options.forHost) check(lg_msg_write_with_emission(msg.get(), options.exrPath.c_str()), "-o");
        double voxel = 0;
        uint64_t active = 0;
        lg_msg_info(msg.get(), &voxel, &active);
        if (!common.quiet)
            std::printf("wrote %s (%llu active voxels of %g)\n", options.exrPath.c_str(), (unsigned long long)active, voxel);
        return 0;
    } catch (const Failure& f) {
        return report(f, "bake");
    } catch (const std::exception& e) {
        return reportUnexpected(e, "bake");
    }
}

int runRenderOnDask(const RenderOptions& options, const CommonOptions& common) {
    if (!options.contactSheet.empty() || !options.graphDumpDir.empty()) {
        std::fprintf(stderr, "lightgraph: --contact-sheet and --graph-dump are not available with --dask\n");
        return 2;
    }
    if (!options.colorConfig.empty() || !options.display.empty() || !options.view.empty() || !options.look.empty()) {
        std::fprintf(stderr, "lightgraph: with --dask, give the colour config and display/view/look in the scene "
                             "file (color_config, output.display ...), not as options\n");
        return 2;
    }
    const char* python = std::getenv("LIGHTGRAPH_PYTHON");
    std::vector<std::string> args = {python && *python ? python : "python3", "-m", "lightgraph.farm", "render",
                                     options.scenePath, "--dask", options.daskAddress};
    if (!options.exrPath.empty()) args.insert(args.end(), {"-o", options.exrPath});
    if (!options.previewPath.empty()) args.insert(args.end(), {"--preview", options.previewPath});
    for (const std::string& o : options.overrides) args.insert(args.end(), {"--set", o});
    if (common.quiet) args.push_back("-q");
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    std::fprintf(stderr, "lightgraph: --dask needs the Python binding (bindings/python) with distributed: cannot run %s: %s\n",
                 argv[0], std::strerror(errno));
    return 1;
}

namespace {

void printColorNames(lg_context* context, int32_t kind, const char* display, const char* indent) {
    size_t count = 0;
    check(lg_color_name_count(context, kind, display, &count), "--ocio");
    for (size_t i = 0; i < count; ++i) {
        const char* name = nullptr;
        check(lg_color_name(context, kind, display, i, &name), "--ocio");
        std::printf("%s%s\n", indent, name);
    }
}

int printColorConfig(lg_context* context) {
    const char *source = nullptr, *working = nullptr;
    check(lg_context_color_config(context, &source, &working), "--ocio");
    std::printf("OpenColorIO config: %s\nworking space (scene_linear): %s\ncolour spaces:\n", source, working);
    printColorNames(context, LG_COLOR_SPACES, nullptr, "  ");
    std::printf("displays and their views:\n");
    size_t displays = 0;
    check(lg_color_name_count(context, LG_COLOR_DISPLAYS, nullptr, &displays), "--ocio");
    for (size_t d = 0; d < displays; ++d) {
        const char* display = nullptr;
        check(lg_color_name(context, LG_COLOR_DISPLAYS, nullptr, d, &display), "--ocio");
        std::printf("  %s\n", display);
        printColorNames(context, LG_COLOR_VIEWS, display, "    ");
    }
    std::printf("looks:\n");
    printColorNames(context, LG_COLOR_LOOKS, nullptr, "  ");
    return 0;
}

}  // namespace

int runInfo(const std::string& path, bool ocio, const std::string& colorConfig, const CommonOptions&) {
    try {
        Context context;
        check(lg_context_create(context.out()));
        if (!colorConfig.empty()) check(lg_context_set_color_config(context.get(), colorConfig.c_str()), "--color-config");
        if (ocio) return printColorConfig(context.get());
        if (path.empty()) throw Failure{"info: give a .vdb file, or --ocio for the colour config", LG_ERROR_INVALID_ARGUMENT};
        lg_vdb_info* info = nullptr;
        check(lg_vdb_inspect(context.get(), path.c_str(), &info));
        size_t count = 0;
        lg_vdb_info_grid_count(info, &count);
        std::printf("%s: %zu grid%s\n", path.c_str(), count, count == 1 ? "" : "s");
        for (size_t i = 0; i < count; ++i) {
            const char *name, *type;
            uint64_t voxels;
            double h, lo[3], hi[3], vmin, vmax;
            lg_vdb_info_grid(info, i, &name, &type, &voxels, &h, lo, hi, &vmin, &vmax);
            std::printf("  %-12s %-7s %10llu active voxels, voxel %g, bounds [%g %g %g] .. [%g %g %g]", name, type,
                        (unsigned long long)voxels, h, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
            if (std::string(type) == "float" && voxels > 0) std::printf(", values %g .. %g", vmin, vmax);
            std::printf("\n");
        }
        lg_vdb_info_release(info);
        return 0;
    } catch (const Failure& f) {
        return report(f, "info");
    } catch (const std::exception& e) {
        return reportUnexpected(e, "info");
    }
}

namespace {

std::string describeNumber(lg_param_type type, const double v[3]) {
    char text[128];
    if (type == LG_PARAM_INT) std::snprintf(text, sizeof text, "%lld", (long long)v[0]);
    else if (type == LG_PARAM_FLOAT) std::snprintf(text, sizeof text, "%g", v[0]);
    else std::snprintf(text, sizeof text, "%g, %g, %g", v[0], v[1], v[2]);
    return text;
}

const char* typeName(lg_param_type type) {
    switch (type) {
        case LG_PARAM_INT: return "int";
        case LG_PARAM_FLOAT: return "float";
        case LG_PARAM_FLOAT3: return "float3";
        default: return "string";
    }
}

}  // namespace

int runParams(const std::string& scope, const std::string& format) {
    size_t count = 0;
    lg_param_count(&count);
    bool any = false;
    if (format == "markdown")
        std::printf("# Parameters\n\nGenerated by `lightgraph params --format markdown` from the library's registry.\n");
    std::string lastScope;
    for (size_t i = 0; i < count; ++i) {
        const char *s, *name, *doc, *defString;
        lg_param_type type;
        double lo, hi, def[3];
        lg_param_describe(i, &s, &name, &type, &doc);
        if (!scope.empty() && scope != s) continue;
        any = true;
        lg_param_bounds(i, &lo, &hi);
        lg_param_default(i, def, &defString);
        const std::string defaultText = type == LG_PARAM_STRING ? "\"" + std::string(defString) + "\"" : describeNumber(type, def);
        char range[96] = "";
        if (type != LG_PARAM_STRING) std::snprintf(range, sizeof range, "%g .. %g", lo, hi);
        if (format == "markdown") {
            if (lastScope != s) std::printf("\n## %s\n\n| name | type | default | range | description |\n|---|---|---|---|---|\n", s);
            std::printf("| `%s` | %s | %s | %s | %s |\n", name, typeName(type), defaultText.c_str(), range, doc);
        } else {
            std::printf("%-10s %-26s %-6s default %-24s %s%s\n    %s\n", s, name, typeName(type), defaultText.c_str(),
                        range[0] ? "range " : "", range, doc);
        }
        lastScope = s;
    }
    if (!any) {
        std::fprintf(stderr, "lightgraph params: no parameters in scope '%s'\n", scope.c_str());
        return 2;
    }
    return 0;
}
