// The built-in demo scene: the procedural cloud under a warm sun and a blue sky.
#pragma once

#include <string>

struct DemoOptions {
    std::string exrPath = "demo.exr";
    std::string previewPath = "demo.png";
    int width = 960, height = 540, samples = 4, resolution = 128, threads = 0;
    int iterations = 25;  // LightGraph iterations for multiple scattering; 0 = single scattering only
    std::string msgPath;  // where to cache the multiple-scattering grid ('' = not written)
    bool quiet = false;
};

// Renders the demo; returns a process exit code (0 ok, 1 runtime error).
int runDemo(const DemoOptions& options);
