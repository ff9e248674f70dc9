// A renderable scene: a volume, its shading and its lights. Immutable; shares its parts.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "scene/lights.h"
#include "scene/shading.h"
#include "volume/volume.h"

namespace lg {

class LightCacheStore;

struct Scene {
    std::shared_ptr<const Volume> volume;
    Shading shading;
    // Lights that can contribute (black lights are dropped at construction).
    std::vector<std::shared_ptr<const Light>> lights;
    // What shadow rays would find, built on first use by the renders of this scene (never null
    // for scenes made by lg_scene_create).
    std::shared_ptr<LightCacheStore> lightCaches;
    // The colour space its colours are in and its renders come out in (the colour config's
    // scene_linear role when it was made).
    std::string workingSpace;
    // Emission is modelled only when the volume has an emission grid and shading emits.
    bool emits() const { return shading.emits && volume->hasEmission(); }
};

}  // namespace lg
