#include "core/render_mode.h"

#include <cstring>

namespace fluoray {

const char *RenderModeName(RenderMode mode) {
    switch (mode) {
        case RenderMode::Dvr:
            return "dvr";
        case RenderMode::Mip:
            return "mip";
        case RenderMode::Cmip:
            return "cmip";
    }
    return "?";
}

bool ParseRenderMode(const char *name, RenderMode *mode) {
    if (!std::strcmp(name, "dvr")) return *mode = RenderMode::Dvr, true;
    if (!std::strcmp(name, "mip")) return *mode = RenderMode::Mip, true;
    if (!std::strcmp(name, "cmip")) return *mode = RenderMode::Cmip, true;
    return false;
}

bool ParseColormapSource(const char *name, ColormapSource *source) {
    struct Entry {
        const char *name;
        ColormapSource source;
    };
    static const Entry entries[] = {{"intensity", ColormapSource::Intensity},
                                    {"x", ColormapSource::X},
                                    {"y", ColormapSource::Y},
                                    {"z", ColormapSource::Z},
                                    {"gradient", ColormapSource::Gradient}};
    for (const Entry &e : entries)
        if (!std::strcmp(name, e.name)) return *source = e.source, true;
    return false;
}

const char *ColormapSourceName(ColormapSource source) {
    switch (source) {
    case ColormapSource::Intensity: return "intensity";
    case ColormapSource::X: return "x";
    case ColormapSource::Y: return "y";
    case ColormapSource::Z: return "z";
    case ColormapSource::Gradient: return "gradient";
    }
    return "?";
}

const char *InterpolationName(Interpolation interpolation) {
    return interpolation == Interpolation::Nearest ? "nearest" : "linear";
}

bool ParseInterpolation(const char *name, Interpolation *interpolation) {
    if (!std::strcmp(name, "linear")) return *interpolation = Interpolation::Linear, true;
    if (!std::strcmp(name, "nearest")) return *interpolation = Interpolation::Nearest, true;
    return false;
}

}  // namespace fluoray
