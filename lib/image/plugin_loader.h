// Finds and loads the OpenImageIO plugin (image_plugin.h) once per process, on first use.
#pragma once

#include <string>

#include "image/image_plugin.h"

namespace lg {

// The loaded plugin. Throws Unsupported, naming `purpose` (e.g. "writing 'x.png'") and every
// place it looked, when the module is missing or from another build. Thread-safe.
//
// It looks, in order, at $LIGHTGRAPH_IMAGE_PLUGIN (the module's path), beside the library
// (build trees, the Python package) and in a lightgraph/ directory beside it (installs).
const plugin::ImagePlugin& imagePlugin(const std::string& purpose);

}  // namespace lg
