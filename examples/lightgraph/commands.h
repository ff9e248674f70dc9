// The `lightgraph` subcommands other than demo. Each returns the process exit code:
// 0 ok, 1 runtime error, 2 usage or input error.
#pragma once

#include <exception>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

struct CommonOptions {
    bool quiet = false, verbose = false;
    int threads = 0;
};

struct RenderOptions {
    std::string scenePath, exrPath, previewPath;
    std::vector<std::string> overrides;
    std::string contactSheet;  // one PNG with beauty, single, multiple and emission side by side
    std::string graphDumpDir;  // PLY of every graph iteration (the original's -geoDump)
    std::string daskAddress;   // render on a Dask cluster through the Python binding (lightgraph.farm)
    // Colour management: the scene's color_config and output.display/view/look ("" keeps the scene's).
    std::string colorConfig, display, view, look;
    // bake: the file for a host renderer (lg_msg_write_with_emission) rather than the grid alone.
    bool forHost = false;
};

// `render --dask ADDRESS`: hands the command over to `python -m lightgraph.farm` (the Python
// binding's farm front end; interpreter $LIGHTGRAPH_PYTHON, else python3). Returns only on failure.
int runRenderOnDask(const RenderOptions& options, const CommonOptions& common);

int runRender(const RenderOptions& options, const CommonOptions& common);
// Renders an already parsed scene (`where` names it in messages; paths resolve from baseDir).
int renderScene(const nlohmann::json& scene, const std::string& where, const std::string& baseDir,
                const RenderOptions& options, const CommonOptions& common);
int runBake(const RenderOptions& options, const CommonOptions& common);
// `info FILE.vdb` lists a file's grids; `info --ocio` the colour config's working space, colour
// spaces, displays with their views, and looks (`colorConfig`, else $OCIO, else the built-in one).
int runInfo(const std::string& path, bool ocio, const std::string& colorConfig, const CommonOptions& common);
int runParams(const std::string& scope, const std::string& format);

// Exit code for a failure status: 2 for bad input, 1 for anything else.
int exitCodeFor(int status);

// Anything but a Failure is a defect of the command line (fuzz_scene and fuzz_flags hunt for
// them); it still ends in a message on stderr and exit code 1, not an abort.
int reportUnexpected(const std::exception& e, const char* command);
