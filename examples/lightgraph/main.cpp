// `lightgraph`: the command-line renderer, on the public C API only.
//   lightgraph render SCENE.json [-o out.exr] [--preview out.png] [--set key=value ...]
//   lightgraph bake SCENE.json -o ms.vdb      lightgraph info FILE.vdb | --ocio
//   lightgraph params [--scope S] [--format text|markdown]      lightgraph demo
//   lightgraph render -vdbIn a.vdb -exrOut a.exr ...   (the original LightGraph's flags)
// Exit codes: 0 ok, 1 runtime error, 2 usage or input error.
#include <CLI/CLI.hpp>

#include "commands.h"
#include "demo.h"
#include "legacy.h"
#include "lightgraph.h"

int main(int argc, char** argv) {
    // The original LightGraph's single-dash flags (`lightgraph render -vdbIn a.vdb ...`).
    if (argc > 1 && std::string(argv[1]) == "render") {
        const std::vector<std::string> rest(argv + 2, argv + argc);
        if (isLegacyCommandLine(rest)) return runLegacy(rest);
    }
    CLI::App app{"lightgraph — volume rendering with LightGraph multiple scattering"};
    app.require_subcommand(1);
    app.set_version_flag("--version", lg_version_string());
    CommonOptions common;
    const auto addCommon = [&](CLI::App* command) {
        command->add_flag("-q,--quiet", common.quiet, "No progress or summary");
        command->add_flag("-v,--verbose", common.verbose, "Per-stage timing summary and the library's info lines");
        command->add_option("--threads", common.threads, "Worker threads (0 = all)")->check(CLI::Range(0, 4096));
    };

    RenderOptions render;
    CLI::App* renderCommand = app.add_subcommand("render", "Render a JSON scene (docs/scene-format.md) to EXR");
    renderCommand->add_option("scene", render.scenePath, "Scene file (.json)")->required();
    renderCommand->add_option("-o,--output", render.exrPath, "EXR with all AOVs (default: the scene's, else SCENE.exr)");
    renderCommand->add_option("--preview", render.previewPath,
                              "Colour-managed preview (PNG/JPEG; default: the scene's, beside the EXR when -o is given)");
    renderCommand->add_option("--set", render.overrides, "Override a scene value: KEY=VALUE, e.g. render.samples=16");
    renderCommand->add_option("--dask", render.daskAddress,
                              "Render on a Dask cluster (scheduler address) through the Python binding");
    renderCommand->add_option("--contact-sheet", render.contactSheet,
                              "Also write one PNG with beauty, single, multiple and emission side by side");
    renderCommand->add_option("--color-config", render.colorConfig,
                              "OpenColorIO config to render under (default: the scene's color_config, else $OCIO, "
                              "else the built-in one)");
    renderCommand->add_option("--display", render.display, "Preview: OpenColorIO display (`info --ocio` lists them)");
    renderCommand->add_option("--view", render.view, "Preview: OpenColorIO view of the display");
    renderCommand->add_option("--look", render.look, "Preview: OpenColorIO look");
    addCommon(renderCommand);

    RenderOptions bake;
    CLI::App* bakeCommand = app.add_subcommand("bake", "Bake a scene's multiple-scattering grid to a .vdb");
    bakeCommand->add_option("scene", bake.scenePath, "Scene file (.json)")->required();
    bakeCommand->add_option("-o,--output", bake.exrPath, "Multiple-scattering grid (.vdb)")->required();
    bakeCommand->add_option("--set", bake.overrides, "Override a scene value: KEY=VALUE");
    bakeCommand->add_option("--color-config", bake.colorConfig, "OpenColorIO config to bake under");
    bakeCommand->add_flag("--for-host", bake.forHost,
                          "Also write the volume's density and the grid ms_emission (the emission per unit "
                          "length at its voxels), for a host renderer's shader");
    addCommon(bakeCommand);

    std::string infoPath, infoColorConfig;
    bool infoOcio = false;
    CLI::App* infoCommand = app.add_subcommand("info", "List the grids of a .vdb file, or the colour config (--ocio)");
    infoCommand->add_option("file", infoPath, "OpenVDB file");
    infoCommand->add_flag("--ocio", infoOcio, "List the OpenColorIO config: working space, spaces, displays, views, looks");
    infoCommand->add_option("--color-config", infoColorConfig, "OpenColorIO config for --ocio (default $OCIO, else built-in)");

    std::string scope, format = "text";
    CLI::App* paramsCommand = app.add_subcommand("params", "Every parameter: type, default, range, description");
    paramsCommand->add_option("--scope", scope, "Only this scope (volume, shading, light, camera, render, graph, msg, image)");
    paramsCommand->add_option("--format", format, "text or markdown")->check(CLI::IsMember({"text", "markdown"}));

    DemoOptions demo;
    CLI::App* demoCommand = app.add_subcommand("demo", "Render the built-in procedural cloud (no file needed)");
    demoCommand->add_option("-o,--output", demo.exrPath, "EXR with all AOVs")->capture_default_str();
    demoCommand->add_option("--preview", demo.previewPath, "Colour-managed preview (PNG/JPEG); '' for none")
        ->capture_default_str();
    demoCommand->add_option("--width", demo.width, "Image width")->check(CLI::Range(1, 65536))->capture_default_str();
    demoCommand->add_option("--height", demo.height, "Image height")->check(CLI::Range(1, 65536))->capture_default_str();
    demoCommand->add_option("--samples", demo.samples, "Samples per pixel")->check(CLI::Range(1, 65536))->capture_default_str();
    demoCommand->add_option("--resolution", demo.resolution, "Voxels across the cloud")
        ->check(CLI::Range(4, 1024))->capture_default_str();
    demoCommand->add_option("--threads", demo.threads, "Worker threads (0 = all)")->check(CLI::Range(0, 4096));
    demoCommand->add_option("--iterations", demo.iterations, "LightGraph iterations (0: single scattering only)")
        ->check(CLI::Range(0, 1000000))->capture_default_str();
    demoCommand->add_option("--msg", demo.msgPath, "Also write the multiple-scattering grid to this .vdb");
    demoCommand->add_flag("-q,--quiet", demo.quiet, "No progress or summary");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;  // usage errors exit with 2
    }
    if (*renderCommand) return render.daskAddress.empty() ? runRender(render, common) : runRenderOnDask(render, common);
    if (*bakeCommand) return runBake(bake, common);
    if (*infoCommand) return runInfo(infoPath, infoOcio, infoColorConfig, common);
    if (*paramsCommand) return runParams(scope, format);
    if (*demoCommand) return runDemo(demo);
    return 2;
}
