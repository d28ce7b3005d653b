#include "api/default_scene.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.h"

namespace fluoray {

void DefaultImageSize(const DatasetInfo &info, int *width, int *height) {
    const double aspect = (info.size.x * info.spacing.x) / (info.size.y * info.spacing.y);
    *width = aspect >= 1.0 ? 512 : std::max(1, int(std::lround(512 * aspect)));
    *height = aspect >= 1.0 ? std::max(1, int(std::lround(512 / aspect))) : 512;
}

const char *ChannelColorsName(ChannelColors colors) {
    return colors == ChannelColors::Spec ? "spec" : "file";
}

bool ParseChannelColors(const std::string &text, ChannelColors *colors) {
    if (text == "file")
        *colors = ChannelColors::File;
    else if (text == "spec")
        *colors = ChannelColors::Spec;
    else
        return false;
    return true;
}

Scene DefaultScene(const std::vector<std::string> &files, const std::vector<DatasetInfo> &infos,
                   int channel, ChannelColors colors) {
    if (files.empty() || files.size() != infos.size())
        throw Error("a default scene needs one dataset description per file");
    std::vector<std::pair<size_t, int>> picks;  // (file index, channel)
    for (size_t f = 0; f < files.size(); ++f) {
        const DatasetInfo &info = infos[f];
        if (info.channels < 1) throw FileError(files[f], "has no channels");
        if (channel >= info.channels || channel < -1)
            throw FileError(files[f], "channel " + std::to_string(channel) + " is outside 0 to " +
                                          std::to_string(info.channels - 1));
        if (channel >= 0)
            picks.push_back({f, channel});
        else
            for (int c = 0; c < info.channels; ++c) picks.push_back({f, c});
    }
    Scene scene;
    Group g;
    g.name = "default";
    for (size_t i = 0; i < picks.size(); ++i) {
        const auto [f, c] = picks[i];
        const DatasetInfo &info = infos[f];
        Channel ch;
        ch.name = c < int(info.channelInfo.size()) && !info.channelInfo[size_t(c)].name.empty()
                      ? info.channelInfo[size_t(c)].name
                      : "channel " + std::to_string(c);
        ch.source = VolumeRef{files[f], c, -1};
        ch.tf.color = DefaultChannelColor(int(i), int(picks.size()));
        if (colors == ChannelColors::File && c < int(info.channelInfo.size())) {
            const ChannelInfo &stated = info.channelInfo[size_t(c)];
            if (stated.hasColor && stated.color != glm::vec3(0.0f))
                ch.tf.color = glm::clamp(stated.color, 0.0f, 1.0f);
        }
        g.channels.push_back(ch);
    }
    scene.layers.push_back(g);
    DefaultImageSize(infos[0], &scene.width, &scene.height);
    return scene;
}

}  // namespace fluoray
