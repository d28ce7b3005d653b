// Scene files: JSON (docs/scene-format.md). Every key is optional and takes FluoRender's
// default; unknown keys, wrong types and out-of-range values are errors that name the
// file and the JSON path ("scene.json: /layers/0/channels/1/alpha: 1.5 is outside 0 to 1").
#pragma once

#include <string>

#include "core/scene.h"

namespace fluoray {

constexpr int kSceneVersion = 1;

// Reads a scene file; relative data paths are resolved against the file's folder.
Scene ReadSceneFile(const std::string &path);

// Parses scene JSON text. `name` is used in error messages; `baseDir` resolves relative
// data paths ("" leaves them as written).
Scene ParseScene(const std::string &text, const std::string &name, const std::string &baseDir);

// The scene as JSON, every parameter written out (a complete, editable starting point).
std::string SceneToJson(const Scene &scene);

}  // namespace fluoray
