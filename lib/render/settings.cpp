#include "render/settings.h"

#include "core/error.h"
#include "core/params.h"

namespace lg {

RenderSettings RenderSettings::fromParams(const ParamReader& params) {
    RenderSettings s;
    s.samples = int(params.getInt("samples"));
    s.seed = uint32_t(params.getInt("seed"));
    s.primaryStep = params.getFloat("primary_step");
    s.primaryStepMax = params.getFloat("primary_step_max");
    s.primaryOpticalStep = params.getFloat("primary_optical_step");
    s.shadowStep = params.getFloat("shadow_step");
    s.cutoff = float(params.getFloat("cutoff"));
    s.msBounces = int(params.getInt("ms_bounces"));
    const std::string cache = params.getString("shadow_cache");
    if (cache != "on" && cache != "off")
        fail(Status::InvalidArgument, "parameter 'shadow_cache' is '" + cache + "'; expected on or off");
    s.lightCache.enabled = cache == "on";
    s.lightCache.resolution = int(params.getInt("shadow_cache_resolution"));
    s.lightCache.environmentResolution = int(params.getInt("environment_cache_resolution"));
    s.lightCache.environmentSamples = int(params.getInt("environment_cache_samples"));
    s.legacyQuadrature = params.getChoice("quadrature", {"unbiased", "legacy"}) == "legacy";
    if (s.legacyQuadrature) {
        if (s.msBounces > 0)
            fail(Status::InvalidArgument, "parameter 'ms_bounces' is " + std::to_string(s.msBounces) +
                                              ": traced bounces need quadrature 'unbiased'");
        s.lightCache.enabled = false;  // the original marched every shadow ray
    }
    return s;
}

}  // namespace lg
