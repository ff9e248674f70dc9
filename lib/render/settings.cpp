#include "render/settings.h"

#include "core/params.h"

namespace lg {

RenderSettings RenderSettings::fromParams(const ParamReader& params) {
    RenderSettings s;
    s.samples = int(params.getInt("samples"));
    s.seed = uint32_t(params.getInt("seed"));
    s.primaryStep = params.getFloat("primary_step");
    s.shadowStep = params.getFloat("shadow_step");
    s.cutoff = float(params.getFloat("cutoff"));
    s.msBounces = int(params.getInt("ms_bounces"));
    return s;
}

}  // namespace lg
