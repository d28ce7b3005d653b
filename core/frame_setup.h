// How one frame's marches are set up beyond what each channel says: the knobs that
// FluoRender compatibility turns (fluorender/frame.h) and the spec leaves at their
// identity. The renderer (render/scene_renderer.h) reads them and never asks why.
#pragma once

#include "core/camera.h"

namespace fluoray {

struct FrameSetup {
    Camera camera;  // the view (FluoRender's pinned centre may have moved it)
    // Every channel is marched at BlendBufferExtent(n, marchScale) pixels for an n-pixel
    // view and resampled onto the view (fluorender/blend_buffer.h, ResampleChannel); 1:
    // marched at the view's size.
    double marchScale = 1.0;
    float sampleRateScale = 1.0f;  // every channel's sample rate is multiplied by this
    // Samples where FluoRender's view-aligned slices cut each ray (fluorender/slices.h,
    // MarchSettings::sliceSpacing), with the opacity exponent of the channel's own rate,
    // instead of r per voxel from the ray's entry into the clip box.
    bool slices = false;
    bool gradientZStep = false;  // MarchSettings::fluorenderGradient
    // The clip box shrunk by this fraction of the extent on every side (0: as given).
    float clipInset = 0.0f;
    // The fog ramp in camera depths from fogEye (fogRange false: the clip box's nearest
    // to farthest depth, spec section 5).
    bool fogRange = false;
    float fogEye = 0.0f, fogStart = 0.0f, fogEnd = 0.0f;
    // The shadow's window depth spans shadowNear..shadowFar in camera depths (equal: the
    // march's clip-box range).
    float shadowNear = 0.0f, shadowFar = 0.0f;
    double shadowZoom = 0.0;  // the shadow filter's zoom; 0: the camera's
};

}  // namespace fluoray
