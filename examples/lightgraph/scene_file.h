// JSON scene files (docs/scene-format.md): parsing with line/column errors, `--set` overrides,
// and building the library objects. Every message names the JSON key at fault.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_support.h"

// Reads a scene file; a syntax error is a Failure naming file, line and column.
nlohmann::json readSceneFile(const std::string& path);

// Applies "a.b.c=value" overrides (value parsed as JSON when it is valid JSON, else taken as a
// string); array elements are addressed by index ("lights.0.intensity=5").
void applyOverrides(nlohmann::json& scene, const std::vector<std::string>& overrides);

// Everything a render or a bake needs, built from a scene.
struct SceneSetup {
    Volume volume;
    std::vector<Light> lights;
    Scene scene;
    Camera camera;
    std::unique_ptr<Params> render, graph, bake, image;
    int width = 960, height = 540;
    bool multipleScattering = false;
    bool rebake = false;
    std::string msgCache;              // "" for none
    std::string exrPath, previewPath;  // from the scene's "output" ("" if absent)
};

// `where` names the scene file in messages; relative paths resolve against `baseDir`.
SceneSetup buildScene(lg_context* context, const nlohmann::json& scene, const std::string& where,
                      const std::string& baseDir);
