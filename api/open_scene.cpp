#include "api/open_scene.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "api/default_scene.h"
#include "api/volume_ref.h"
#include "core/error.h"
#include "core/text.h"
#include "io/scene_file.h"
#include "io/vrp.h"

namespace fluoray {

InputKind InputKindOf(const std::string &path) {
    const std::string ext = Lower(std::filesystem::path(path).extension().string());
    if (ext == ".json") return InputKind::SceneFile;
    if (IsProjectFile(path)) return InputKind::Project;
    return InputKind::DataFile;
}

OpenedScene OpenScene(const std::string &path, VolumeProvider &volumes, ChannelColors colors) {
    OpenedScene out;
    out.kind = InputKindOf(path);
    switch (out.kind) {
        case InputKind::SceneFile: {
            std::ifstream in(path, std::ios::binary);
            if (!in) throw FileError(path, "cannot open scene file");
            std::stringstream text;
            text << in.rdbuf();
            out.keyframes = ParseKeyframes(text.str(), path);
            std::string dir = std::filesystem::path(path).parent_path().string();
            out.scene =
                ParseScene(WithoutKeyframes(text.str(), path), path, dir.empty() ? "." : dir);
            break;
        }
        case InputKind::Project:
            out.scene = ReadProject(path, &out.warnings);
            break;
        case InputKind::DataFile:
            out.scene = DefaultScene({path}, {volumes.Info(path)}, -1, colors);
            break;
    }
    return out;
}

std::vector<std::string> SceneFiles(const Scene &scene) {
    std::vector<std::string> files;
    for (const Group &g : scene.layers)
        for (const Channel &c : g.channels) {
            const std::string address = DatasetAddress(c.source);
            if (std::find(files.begin(), files.end(), address) == files.end())
                files.push_back(address);
        }
    return files;
}

}  // namespace fluoray
