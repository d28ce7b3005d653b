// FluoRender's blend buffer (FluoRender compatibility, .vrp projects only; see
// core/scene.h, FluoRenderCompat::blendScale, and docs/fluorender-fidelity.md).
//
// FluoRender 2.26 draws every volume (VolumeRenderer::draw_volume) into an RGBA32F
// framebuffer of its own, `blend_hi`, sized int(n·s + 0.5) for an n-pixel canvas with
// s = clamp(1/zoomData, 0.5, 2), and draws that buffer back onto the canvas through a
// GL_LINEAR texture lookup on a full-viewport quad. zoomData = scale / sf121, where
// sf121 = 2·radius/(spacing.y·height) is the zoom at which one voxel covers one pixel
// (VRenderGLView::Get121ScaleFactor). So a view zoomed in past two pixels per voxel is
// drawn at half resolution and magnified, one zoomed out past half a pixel per voxel at
// double resolution and averaged 2 × 2. The shadow's depth pass (DrawOLShadows) takes
// the same path. Magnified 2×, a sharp edge becomes the ramp 1/4, 3/4 seen in FluoRender's
// images (a smoothing close to [1/4, 1/2, 1/4]).
//
// An interactive draw (imode_ && adaptive_: the view is being moved, or FluoRender's
// movie export asked for the frame through VRenderView::RefreshGL, whose `interactive`
// defaults to true) uses another buffer, `blend_int`, with s = clamp(1/zoomData, 0.1, 1):
// the golgi view at scale 1.35 is drawn at 160 × 149 pixels for a 934 × 870 canvas
// (5.8 canvas pixels per buffer pixel, one voxel each) and magnified the same way.
#pragma once

#include "core/image.h"

namespace fluoray {

// s for FluoRender's view `scale` (m_scale_factor), bounds `radius`, the current volume's
// y spacing and the canvas height. The renderer starts at s = 1 and moves only by more
// than 0.05 (or back to exactly 1), so a computed s within 0.05 of 1 stays 1. Returns 1
// for degenerate input.
// With `interactive`, the interactive buffer's s = clamp(1/zoomData, 0.1, 1) instead.
double FluoRenderBlendScale(double scale, double radius, double spacingY, int height,
                            bool interactive = false);

// The buffer's extent for a canvas extent n: int(n·s + 0.5), at least 1.
int BlendBufferExtent(int n, double s);

// What the GL_LINEAR lookup does to a buffer of src's size drawn onto width × height:
// pixel (i, j) samples at texel coordinate ((i + ½)·w/W − ½, (j + ½)·h/H − ½), bilinear
// between the four nearest texel centres, clamped to the edge (CLAMP_TO_EDGE).
// - image.rgba, maxValue and attribute are resampled as they are;
// - surfaceDepth is resampled as window depth (src's depthNear/depthFar/orthographic,
//   imagespace/shadow.h WindowDepth, +infinity reading 1), as FluoRender's depth pass
//   stores it, and turned back into eye depth (window depth 1 back into +infinity);
// - image.depth (nearest-sample depth, +infinity where none) from its finite taps only,
//   their weights renormalised; +infinity where every tap with weight is infinite.
// The depth range and projection flag are copied. Same-size input is returned unchanged.
ChannelImage ResampleChannel(const ChannelImage &src, int width, int height);

}  // namespace fluoray
