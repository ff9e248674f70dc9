// Renders the pixels of one tile of an image into caller-owned AOV buffers, in parallel.
// Every pixel's random numbers are keyed by (seed, pixel, sample): results do not depend on
// tiling, tile order or thread count.
#pragma once

#include "core/context.h"
#include "render/settings.h"
#include "scene/camera.h"
#include "scene/scene.h"

namespace lg {

struct TileRegion {
    int imageWidth, imageHeight;
    int x0, y0, width, height;
};

class Msg;

// `msg` (may be null) adds multiple scattering. Throws Status::Cancelled if the context's
// progress callback cancels.
void renderTile(const Context& context, const Scene& scene, const Camera& camera, const Msg* msg,
                const RenderSettings& settings, const TileRegion& region, const AovTargets& targets);

}  // namespace lg
