// FluoRender compatibility for one frame (core/scene.h, FluoRenderCompat; .vrp projects
// only): what FluoRender 2.26 does differently from the spec, turned into the renderer's
// generic FrameSetup. docs/fluorender-fidelity.md gives the evidence for each rule.
// - The pinned rotation centre (pin, or autoPin past a displayed zoom of 10) picks the
//   voxel under the canvas centre in the first visible channel (fluorender/pick.h) and
//   moves the camera onto it when that moves the object by more than ten voxels.
// - The fog measures |eye-space z| from FluoRender's eye and ramps over the |z| of the
//   first channel's clipped box's extremes (VRenderGLView::CalcFogRange), starting at
//   the pinned voxel's depth when that lies inside.
// - The blend buffer: channels are drawn at s = FluoRenderBlendScale(...) of the canvas
//   and magnified by a GL_LINEAR lookup (fluorender/blend_buffer.h).
// - The interactive draw samples at half the rate, in view-aligned slices.
// - The gradient's z step is min(1/nx, 1/nz) in texture units (VOL_GRAD_COMPUTE).
// - The shadow's depth pass spans FluoRender's projection (−farclip/100 to farclip
//   orthographic, nearclip to farclip perspective, from its eye), and its filter's zoom is
//   max(scale, 1).
// - A clip face through a column of pixel centres leaves both columns unlit (an inset of
//   1e-5 of the extent).
#pragma once

#include "core/frame_setup.h"
#include "core/scene.h"
#include "core/volume.h"

namespace fluoray {

// `first` is the scene's first visible channel and `firstVolume` its volume at the frame;
// `view` the scene's camera.
FrameSetup FluoRenderFrameSetup(const Scene &scene, const Channel &first, const Volume &firstVolume,
                                const Camera &view);

}  // namespace fluoray
