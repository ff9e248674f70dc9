// JSON scene files (docs/scene-format.md): parsing with line/column errors, `--set` overrides,
// and building the library objects. Every message names the JSON key at fault.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_support.h"

// Limits on scene files: a scene needs a few KB and fewer than 10 levels of nesting; the limits
// keep a damaged or hostile file from exhausting memory or the stack (copies of a JSON value
// recurse through its levels).
constexpr size_t kMaxSceneBytes = size_t(64) << 20;
constexpr size_t kMaxSceneDepth = 256;

// Parses a scene's text; any malformed input (syntax, numbers out of range, nesting or size over
// the limits) is a Failure naming `where`, line and column.
nlohmann::json parseScene(const std::string& text, const std::string& where);

// Reads and parses a scene file (at most kMaxSceneBytes).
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
    std::string lightCache;            // render.light_cache: "" for none
    std::string exrPath, previewPath;  // from the scene's "output" ("" if absent)
};

// `where` names the scene file in messages; relative paths resolve against `baseDir`. A JSON
// value of the wrong kind anywhere is a Failure naming it, never a json exception.
SceneSetup buildScene(lg_context* context, const nlohmann::json& scene, const std::string& where,
                      const std::string& baseDir);

// What `lightgraph render SCENE.json` and `bake` do before any work: applies the overrides and
// builds the scene, with every error a Failure (the fuzz_scene harness drives this function).
SceneSetup prepareScene(lg_context* context, nlohmann::json scene, const std::vector<std::string>& overrides,
                        const std::string& where, const std::string& baseDir);
