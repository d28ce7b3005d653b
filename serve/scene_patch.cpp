#include "serve/scene_patch.h"

#include "core/error.h"
#include "io/scene_file.h"
#include "serve/http_message.h"

namespace fluoray::serve {

using nlohmann::json;

namespace {

bool AllObjects(const json &a) {
    for (const json &e : a)
        if (!e.is_object()) return false;
    return !a.empty();
}

// Applies `map` to the "file" of every channel and mesh of a scene JSON.
template <typename F>
void ForEachFile(json &scene, F &&map) {
    if (scene.is_object() && scene.contains("layers") && scene["layers"].is_array()) {
        json &layers = scene["layers"];
        for (size_t i = 0; i < layers.size(); ++i) {
            json &l = layers[i];
            if (!l.is_object()) continue;
            std::string at = "/layers/" + std::to_string(i);
            if (l.contains("channel") && l["channel"].is_object() && l["channel"].contains("file"))
                map(l["channel"]["file"], at + "/channel/file");
            if (l.contains("group") && l["group"].is_object() && l["group"].contains("channels") &&
                l["group"]["channels"].is_array()) {
                json &ch = l["group"]["channels"];
                for (size_t j = 0; j < ch.size(); ++j)
                    if (ch[j].is_object() && ch[j].contains("file"))
                        map(ch[j]["file"], at + "/group/channels/" + std::to_string(j) + "/file");
            }
        }
    }
    if (scene.is_object() && scene.contains("meshes") && scene["meshes"].is_array()) {
        json &m = scene["meshes"];
        for (size_t k = 0; k < m.size(); ++k)
            if (m[k].is_object() && m[k].contains("file"))
                map(m[k]["file"], "/meshes/" + std::to_string(k) + "/file");
    }
}

}  // namespace

json MergePatch(const json &target, const json &patch, const std::string &path) {
    if (patch.is_object()) {
        json out = target.is_object() ? target : json::object();
        for (auto it = patch.begin(); it != patch.end(); ++it) {
            if (it.value().is_null())
                out.erase(it.key());
            else
                out[it.key()] = MergePatch(out.contains(it.key()) ? out[it.key()] : json(),
                                           it.value(), path + "/" + it.key());
        }
        return out;
    }
    if (patch.is_array() && target.is_array() && AllObjects(patch) && AllObjects(target)) {
        if (patch.size() > target.size())
            throw ApiError(400,
                           "the patch has " + std::to_string(patch.size()) +
                               " elements where the scene has " + std::to_string(target.size()),
                           path.empty() ? "/" : path);
        json out = target;
        for (size_t i = 0; i < patch.size(); ++i)
            out[i] = MergePatch(target[i], patch[i], path + "/" + std::to_string(i));
        return out;
    }
    return patch;
}

std::string ErrorPath(const std::string &message) {
    // "name: /path: what"
    size_t a = message.find(": /");
    if (a == std::string::npos) return "";
    size_t b = message.find(": ", a + 2);
    return message.substr(a + 2, b == std::string::npos ? std::string::npos : b - a - 2);
}

Scene SceneFromClient(const json &sceneIn, const DataRoots &roots) {
    if (!sceneIn.is_object()) throw ApiError(400, "the scene must be a JSON object", "scene");
    json scene = sceneIn;
    ForEachFile(scene, [&](json &file, const std::string &at) {
        if (!file.is_string()) throw ApiError(400, "expected a dataset name", at);
        file = roots.Resolve(file.get<std::string>(), at);
    });
    try {
        return ParseScene(scene.dump(), "scene", "");
    } catch (const Error &e) {
        std::string msg = e.what();
        if (msg.rfind("scene: ", 0) == 0) msg = msg.substr(7);
        throw ApiError(400, msg, ErrorPath(e.what()));
    }
}

json SceneToClient(const Scene &scene, const DataRoots &roots) {
    json j = json::parse(SceneToJson(scene));
    ForEachFile(j, [&](json &file, const std::string &) {
        std::string name = roots.NameOf(file.get<std::string>());
        file = name.empty() ? json("") : json(name);
    });
    return j;
}

}  // namespace fluoray::serve
