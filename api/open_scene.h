// A scene from whatever a user names: a scene file (.json, its key frames split off), a
// FluoRender project (.vrp), or a data file (its default scene, api/default_scene.h).
// The CLI's render, scene and movie commands, `fluoray serve` and the Python module's
// Scene.from_file all open inputs here, so each kind of input means the same everywhere.
#pragma once

#include <string>
#include <vector>

#include "api/default_scene.h"
#include "core/scene.h"
#include "io/keyframes.h"
#include "render/scene_renderer.h"

namespace fluoray {

enum class InputKind { SceneFile, Project, DataFile };
// By extension: .json is a scene file, .vrp a project, anything else a data file.
InputKind InputKindOf(const std::string &path);

struct OpenedScene {
    InputKind kind = InputKind::DataFile;
    Scene scene;
    std::vector<Keyframe> keyframes;    // a scene file's "keyframes" (io/keyframes.h)
    std::vector<std::string> warnings;  // what a project sets that fluoray does not render
};

// Relative data paths in scene files and projects are resolved against the file's
// folder. A data file's header comes from `volumes.Info` (its voxels are not read), and
// its default scene's colours from `colors`. Throws fluoray::Error naming the file and
// what is wrong.
OpenedScene OpenScene(const std::string &path, VolumeProvider &volumes,
                      ChannelColors colors = ChannelColors::File);

// Every dataset a scene's channels read, in first-use order: the files, as dataset
// addresses (io/format.h) where a channel names a series of its own.
std::vector<std::string> SceneFiles(const Scene &scene);

}  // namespace fluoray
