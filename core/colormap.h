// Colour maps (spec section 3): the math both the ray marcher (colour map as transfer
// function) and the image-space colour-mapped MIP pass need, so it lives in core/.
//
// Conventions, stated once:
// - u is the colour-map coordinate, normally in [0, 1] (ColormapRange maps a value to it);
//   it is not clamped on the way in, every result component is clamped to [0, 1].
// - inv is FluoRender's "colormap inverse", +1 or −1 (only its sign is used where the
//   spec writes "if inv > 0"; elsewhere it multiplies, as in the spec's formulas).
// - c1, c2 are the channel's colours used by the [H] maps (primary–secondary, high-key,
//   low-key, increased transparency); the [C] maps ignore them.
#pragma once

#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "core/math.h"

namespace fluoray {

enum class ColormapName {
    Rainbow,
    Hot,
    Cool,
    Diverging,
    Monochrome,
    PrimarySecondary,
    HighKey,
    LowKey,
    IncreasedTransparency,
};

// Names as written on the command line and in scene files: "rainbow", "hot", "cool",
// "diverging", "monochrome", "primary-secondary", "high-key", "low-key",
// "increased-transparency" ('_' is accepted for '-').
inline std::string_view ColormapNameString(ColormapName name) {
    switch (name) {
        case ColormapName::Rainbow:
            return "rainbow";
        case ColormapName::Hot:
            return "hot";
        case ColormapName::Cool:
            return "cool";
        case ColormapName::Diverging:
            return "diverging";
        case ColormapName::Monochrome:
            return "monochrome";
        case ColormapName::PrimarySecondary:
            return "primary-secondary";
        case ColormapName::HighKey:
            return "high-key";
        case ColormapName::LowKey:
            return "low-key";
        case ColormapName::IncreasedTransparency:
            return "increased-transparency";
    }
    return "rainbow";
}

// Returns false (and leaves *name alone) when the text names no colour map.
inline bool ParseColormapName(std::string_view text, ColormapName *name) {
    std::string s(text);
    for (char &ch : s) {
        if (ch == '_') ch = '-';
        if (ch >= 'A' && ch <= 'Z') ch = char(ch - 'A' + 'a');
    }
    for (int i = 0; i <= int(ColormapName::IncreasedTransparency); ++i) {
        if (s == ColormapNameString(ColormapName(i))) {
            *name = ColormapName(i);
            return true;
        }
    }
    return false;
}

// (value − lo)/(hi − lo) clamped to [0, 1]; 0 when the range is empty or inverted.
inline float ColormapRange(float value, float lo, float hi) {
    if (!(hi > lo)) return 0.0f;
    return Saturate((value - lo) / (hi - lo));
}

// The colour of map `name` at u (spec section 3), each component clamped to [0, 1].
// Inverse (inv < 0): rainbow, hot, cool and monochrome use the spec's own inverse
// formulas (rainbow swaps the R and B ramps, cool swaps R and G, hot and monochrome
// flip their ramps); the spec gives no inverse for diverging and the [H] maps, so they
// mirror the coordinate, u → 1 − u.
inline glm::vec3 Colormap(ColormapName name, float u, float inv, glm::vec3 c1 = glm::vec3(1.0f),
                          glm::vec3 c2 = glm::vec3(0.0f)) {
    const bool inverse = inv < 0.0f;
    glm::vec3 c(0.0f);
    switch (name) {
        case ColormapName::Rainbow:
            c = {(4.0f * u - 2.0f) * inv, u < 0.5f ? 4.0f * u : 4.0f - 4.0f * u,
                 (2.0f - 4.0f * u) * inv};
            break;
        case ColormapName::Hot:
            c = {2.0f * inv * u + (inverse ? 2.0f : 0.0f), inv * (4.0f * u - 2.0f),
                 4.0f * inv * u + (inverse ? 1.0f : -3.0f)};
            break;
        case ColormapName::Cool:
            c = inverse ? glm::vec3(1.0f - u, u, 1.0f) : glm::vec3(u, 1.0f - u, 1.0f);
            break;
        case ColormapName::Diverging: {
            float v = inverse ? 1.0f - u : u;
            c = v < 0.5f ? glm::vec3(0.9f * v + 0.25f, 0.8f * v + 0.3f, 0.75f - 0.1f * v)
                         : glm::vec3(0.7f, 1.4f - 1.4f * v, 1.25f - 1.1f * v);
            break;
        }
        case ColormapName::Monochrome:
            c = glm::vec3((inverse ? 1.0f : 0.0f) + inv * u);
            break;
        case ColormapName::PrimarySecondary: {
            float v = inverse ? 1.0f - u : u;
            c = {Mix(c2.r, c1.r, v), Mix(c2.g, c1.g, v), Mix(c2.b, c1.b, v)};
            break;
        }
        case ColormapName::HighKey: {
            float v = inverse ? 1.0f - u : u;
            c = {Mix(1.0f, c1.r, v), Mix(1.0f, c1.g, v), Mix(1.0f, c1.b, v)};
            break;
        }
        case ColormapName::LowKey: {
            float v = inverse ? 1.0f - u : u;
            c = {Mix(c1.r, 0.1f * c1.r, v), Mix(c1.g, 0.1f * c1.g, v), Mix(c1.b, 0.1f * c1.b, v)};
            break;
        }
        case ColormapName::IncreasedTransparency: {
            float v = inverse ? 1.0f - u : u;
            c = {Mix(0.0f, c1.r, v), Mix(0.0f, c1.g, v), Mix(0.0f, c1.b, v)};
            break;
        }
    }
    return {Saturate(c.r), Saturate(c.g), Saturate(c.b)};
}

}  // namespace fluoray
