// How a channel is rendered, as scenes (core/) and the ray marcher (raymarch/) name it.
#pragma once

namespace fluoray {

enum class RenderMode { Dvr, Mip, Cmip };
// The projected attribute u of colour-mapped MIP (spec section 3).
enum class ColormapSource { Intensity, X, Y, Z, Gradient };
enum class Interpolation { Linear, Nearest };

const char *RenderModeName(RenderMode mode);
bool ParseRenderMode(const char *name, RenderMode *mode);
const char *ColormapSourceName(ColormapSource source);
bool ParseColormapSource(const char *name, ColormapSource *source);
const char *InterpolationName(Interpolation interpolation);
bool ParseInterpolation(const char *name, Interpolation *interpolation);

}  // namespace fluoray
