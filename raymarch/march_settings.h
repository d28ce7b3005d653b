// What a march computes, besides the transfer function: the mode, interpolation, early
// termination, the extra per-pixel outputs and the clip box.
#pragma once

#include "core/box.h"
#include "core/colormap.h"
#include "core/render_mode.h"
#include "raymarch/sampler.h"

namespace fluoray {

// The shadow's depth pass (spec section 5): a pixel's surface is its nearest sample whose
// t²·A reaches this (the transferred value squared times the channel's alpha).
constexpr float kSurfaceAlpha = 0.05f;

struct MarchSettings {
    RenderMode mode = RenderMode::Dvr;
    Interpolation interpolation = Interpolation::Linear;
    // DVR stops a ray once its accumulated alpha reaches this (what is left can change a
    // pixel by at most 1 − earlyTermination). Above 1: never stop early.
    float earlyTermination = 0.999f;
    // Fill ChannelImage::surfaceDepth (for the shadow overlay).
    bool surfaceDepth = false;
    // Colour-mapped MIP: the attribute and the range mapped to u in [0, 1].
    ColormapSource colormapSource = ColormapSource::Intensity;
    float colormapLow = 0.0f, colormapHigh = 1.0f;
    // DVR with the colour map as transfer function (spec section 3): each sample's colour
    // is the map's colour at u = ColormapRange(v, colormapLow, colormapHigh) (v the scaled
    // value, step 1) in place of the channel's colour and luminance. The fast marcher
    // leaves such a march to the reference (FastMarchSupports).
    bool colormapDvr = false;
    ColormapName colormapName = ColormapName::Rainbow;
    float colormapInverse = 1.0f;  // ±1
    // Clip box as fractions of the volume per axis ([0,1]³ = no clipping).
    Box clip{glm::vec3(0.0f), glm::vec3(1.0f)};
    // Fog / depth attenuation intensity ([C], spec section 1); 0 = off.
    float fog = 0.0f;
    // FluoRender compatibility (render/scene_renderer.cpp, .vrp projects only). Fog range:
    // with fogEnd > fogStart the fog depth is |depth − fogEye| and ramps from fogStart to
    // fogEnd; otherwise (the spec) from the clip box's nearest to its farthest depth.
    float fogEye = 0.0f, fogStart = 0.0f, fogEnd = 0.0f;
    // The gradient's z step is min(1, nz/nx) voxels (FluoRender's min(1/nx, 1/nz) in
    // texture units) instead of the spec's one texel per axis.
    bool fluorenderGradient = false;
    // Samples per voxel are r·stepScale, the opacity correction keeps k = 1/r. 1: the spec.
    float stepScale = 1.0f;
    // FluoRender's slice planes (fluorender/slices.h, FluoRenderSlices): with sliceSpacing
    // > 0 a ray's samples are where it crosses the world planes dot(x, sliceNormal) =
    // sliceFar − k·sliceSpacing/r (k = 0, 1, ...; r the sample rate), the positions of
    // FluoRender's view-aligned slices, instead of the steps from its entry into the clip
    // box; the step is then the planes' spacing along the ray and stepScale is not used.
    // The opacity correction keeps k = 1/r: each slice is one sample at FluoRender's rate.
    glm::vec3 sliceNormal{0.0f, 0.0f, 1.0f};
    float sliceFar = 0.0f, sliceSpacing = 0.0f;
    // Use the plain reference marcher (integrator.h) instead of the fast one
    // (fast_march.h); both give the same image, the reference only more slowly.
    bool reference = false;
};

}  // namespace fluoray
