#include "core/scene.h"

#include <cstring>

namespace fluoray {

const char *GroupModeName(GroupMode mode) {
    switch (mode) {
        case GroupMode::Depth:
            return "depth";
        case GroupMode::Layered:
            return "layered";
        case GroupMode::Composite:
            return "composite";
    }
    return "?";
}

bool ParseGroupMode(const char *name, GroupMode *mode) {
    if (!std::strcmp(name, "depth")) return *mode = GroupMode::Depth, true;
    if (!std::strcmp(name, "layered")) return *mode = GroupMode::Layered, true;
    if (!std::strcmp(name, "composite")) return *mode = GroupMode::Composite, true;
    return false;
}

namespace {
struct Link {
    const char *name;
    void (*copy)(TransferFunction &dst, const TransferFunction &src);
};
#define FLUORAY_LINK(key, field)                                                       \
    Link {                                                                             \
        key, [](TransferFunction &d, const TransferFunction &s) { d.field = s.field; } \
    }
const Link kLinks[] = {
    FLUORAY_LINK("gamma3d", gamma3d),
    FLUORAY_LINK("offset", offset),
    FLUORAY_LINK("boundary", boundary),
    FLUORAY_LINK("low", low),
    FLUORAY_LINK("high", high),
    FLUORAY_LINK("softness", softness),
    FLUORAY_LINK("luminance", luminance),
    FLUORAY_LINK("alpha", alpha),
    FLUORAY_LINK("transparent", transparent),
    FLUORAY_LINK("alpha_enabled", alphaEnabled),
    FLUORAY_LINK("invert", invert),
    FLUORAY_LINK("sample_rate", sampleRate),
    FLUORAY_LINK("shading", shading),
    FLUORAY_LINK("low_shading", lowShading),
    FLUORAY_LINK("high_shading", highShading),
};
#undef FLUORAY_LINK
}  // namespace

bool IsLinkableParameter(const std::string &name) {
    for (const Link &l : kLinks)
        if (name == l.name) return true;
    return false;
}

void ApplyLinks(Scene &scene) {
    for (Group &g : scene.layers) {
        if (g.channels.size() < 2) continue;
        for (const std::string &name : g.links)
            for (const Link &l : kLinks)
                if (name == l.name)
                    for (size_t c = 1; c < g.channels.size(); ++c)
                        l.copy(g.channels[c].tf, g.channels[0].tf);
    }
}

glm::vec3 DefaultChannelColor(int channel, int count) {
    if (count <= 1) return glm::vec3(1.0f);
    static const glm::vec3 rgb[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    return channel < 3 ? rgb[channel] : glm::vec3(1.0f);
}

}  // namespace fluoray
