// `lightgraph`: the command-line renderer. This version has the `demo` command; the scene-file
// commands (render, bake, info, params) build on the same public C API.
#include <CLI/CLI.hpp>

#include "demo.h"
#include "lightgraph.h"

int main(int argc, char** argv) {
    CLI::App app{"lightgraph — volume rendering with LightGraph multiple scattering"};
    app.require_subcommand(1);
    app.set_version_flag("--version", lg_version_string());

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
    if (*demoCommand) return runDemo(demo);
    return 2;
}
