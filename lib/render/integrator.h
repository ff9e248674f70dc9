// Single-scattering ray marcher: the physical integral ∫ T σ_s p E T_light dt (isotropic
// phase p = 1/4π) plus emission ∫ T j dt, evaluated on a jittered lattice of steps with the
// exact per-step opacity weight, so that it converges to a path tracer's single scattering.
// One Integrator per thread: it owns the thread's traversal and sampling state.
#pragma once

#include <memory>

#include "core/math.h"
#include "core/rng.h"
#include "render/settings.h"
#include "scene/camera.h"
#include "scene/scene.h"

namespace lg {

// What one camera sample gathers.
struct RadianceSample {
    Rgb single, multiple, emission;
    Rgb transmittance{1.0f};
};

// Which terms a render needs (terms nobody reads are not computed).
struct IntegratorNeeds {
    bool lights = true;
    bool emission = true;
    bool multiple = true;  // only with a multiple-scattering grid
};

class Msg;
class LightCaches;

class Integrator {
public:
    // `msg` (may be null) supplies multiple scattering, `caches` (may be null: exact shadow rays)
    // the lights' transmittance; both must outlive the integrator.
    Integrator(const Scene& scene, const RenderSettings& settings, IntegratorNeeds needs, const Msg* msg,
               const LightCaches* caches = nullptr);
    ~Integrator();
    Integrator(const Integrator&) = delete;
    Integrator& operator=(const Integrator&) = delete;

    // Marches the world ray eye + t * direction (unit), t >= 0.
    RadianceSample trace(Vec3 eye, Vec3 direction, RandomStream& rng);

private:
    struct State;
    std::unique_ptr<State> state_;
};

}  // namespace lg
