#include "render/tile.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/rng.h"
#include "render/integrator.h"
#include "scene/light_cache.h"
#include "scene/scene.h"

namespace lg {

namespace {

void writeRgb(const AovTarget& target, int x, int y, Rgb value) {
    float* p = target.at(x, y);
    p[0] = value.r;
    p[1] = value.g;
    p[2] = value.b;
}

}  // namespace

void renderTile(const Context& context, const Scene& scene, const Camera& camera, const Msg* msg,
                const RenderSettings& settings, const TileRegion& region, const AovTargets& targets) {
    IntegratorNeeds needs;
    needs.lights = targets.wants(Aov::Beauty) || targets.wants(Aov::Single);
    needs.emission = targets.wants(Aov::Beauty) || targets.wants(Aov::Emission);
    needs.multiple = targets.wants(Aov::Beauty) || targets.wants(Aov::Multiple);
    // Built (or found) before the tile's progress starts: the build reports its own. Traced
    // bounces read them too, so a tile asking for the multiple AOV alone sees the same light.
    const bool tracesBounces = needs.multiple && msg && settings.msBounces > 0;
    std::shared_ptr<const LightCaches> caches;
    if ((needs.lights || tracesBounces) && settings.lightCache.enabled && scene.lightCaches && !scene.lights.empty())
        caches = scene.lightCaches->get(context, scene, settings.lightCache);
    Progress progress(context, "render", uint64_t(region.height) * uint64_t(region.width));
    constexpr int kChunk = 32;  // pixels between progress reports (and cancellation checks)
    const float invSamples = 1.0f / float(settings.samples);

    context.run([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, region.height), [&](const tbb::blocked_range<int>& rows) {
            Integrator integrator(scene, settings, needs, msg, caches.get());
            for (int row = rows.begin(); row != rows.end(); ++row) {
                if (progress.cancelled()) return;
                const int py = region.y0 + row;
                for (int col = 0; col < region.width; ++col) {
                    if (col % kChunk == kChunk - 1 && !progress.advance(kChunk)) return;
                    const int px = region.x0 + col;
                    const uint64_t pixel = uint64_t(py) * uint64_t(region.imageWidth) + uint64_t(px);
                    Rgb single, multiple, emission;
                    float transmittance = 0;
                    for (int s = 0; s < settings.samples; ++s) {
                        RandomStream rng(hashKey(settings.seed, pixel, uint64_t(s)));
                        const float jx = rng.uniform(), jy = rng.uniform();
                        const Vec3 dir = camera.direction(px + jx, py + jy, region.imageWidth, region.imageHeight);
                        const RadianceSample r = integrator.trace(camera.eye(), dir, rng);
                        single += r.single;
                        multiple += r.multiple;
                        emission += r.emission;
                        transmittance += r.transmittance.mean();
                    }
                    single = single * invSamples;
                    multiple = multiple * invSamples;
                    emission = emission * invSamples;
                    if (targets.wants(Aov::Beauty)) {
                        float* p = targets[Aov::Beauty].at(col, row);
                        const Rgb beauty = single + multiple + emission;
                        p[0] = beauty.r;
                        p[1] = beauty.g;
                        p[2] = beauty.b;
                        p[3] = 1.0f - transmittance * invSamples;
                    }
                    if (targets.wants(Aov::Single)) writeRgb(targets[Aov::Single], col, row, single);
                    if (targets.wants(Aov::Multiple)) writeRgb(targets[Aov::Multiple], col, row, multiple);
                    if (targets.wants(Aov::Emission)) writeRgb(targets[Aov::Emission], col, row, emission);
                }
                progress.advance(uint64_t(region.width % kChunk));
            }
        });
    });
    progress.throwIfCancelled();
}

}  // namespace lg
