// Scenes as the service's clients see them: the scene file's JSON (io/scene_file.h,
// docs/scene-format.md) with each data file named by its dataset name
// (serve/data_roots.h) instead of a path.
//
// PATCH semantics (docs/serve.md): a patch is merged into the session's current scene
// JSON as an RFC 7386 merge patch, except that arrays of objects ("layers", "channels",
// "meshes") merge element by element, by index ({} leaves an element as it is); any other
// array and any other value replaces what was there, and null removes a key (so it takes
// its default). The merged JSON is then read by ParseScene, the scene file's own
// validation, whose errors name the JSON path.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/scene.h"
#include "serve/data_roots.h"

namespace fluoray::serve {

// The merge described above. Throws ApiError(400) naming the JSON path where an array
// patch is longer than the array it patches.
nlohmann::json MergePatch(const nlohmann::json &target, const nlohmann::json &patch,
                          const std::string &path = "");

// A client's scene JSON as a Scene: dataset names resolved (DataRoots::Resolve, so only
// files under the roots), then ParseScene. Throws ApiError: 400 naming the JSON path of
// a bad value (as ParseScene words it), 403/404 from Resolve naming the "file" field.
Scene SceneFromClient(const nlohmann::json &scene, const DataRoots &roots);

// The scene as clients see it: SceneToJson with paths replaced by dataset names.
nlohmann::json SceneToClient(const Scene &scene, const DataRoots &roots);

// Splits a fluoray::Error message from ParseScene ("scene: /a/b: what") into the JSON
// path ("/a/b") and the message; the path is "" when there is none.
std::string ErrorPath(const std::string &message);

}  // namespace fluoray::serve
