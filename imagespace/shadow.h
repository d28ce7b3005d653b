// The shadow overlay (spec section 5, [C] classic): depth-buffer unsharp masking after
// Luft et al. Depth edges cast a soft darkening onto the pixels behind them.
//
// The filter, per pixel p (the spec's steps 2–3; the literal code is ShadowLiteral):
// - Depth d is in WINDOW-depth units, as in FluoRender's depth buffer. The ChannelImage
//   holds eye depth z in world units (surfaceDepth, the spec's step 1 depth; image.depth
//   when surfaceDepth is empty), converted with its depthNear n / depthFar f (or
//   f = n + ShadowParams::depthRange when that is > 0):
//   orthographic d = (z − n)/(f − n); perspective d = f(z − n)/(z(f − n)) (the GL depth
//   of an eye depth z). Pixels with infinite depth (no sample) get d = 1. d is clamped
//   to [0, 1] like a depth buffer; a degenerate range (f ≤ n) makes d = 1 everywhere.
// - ∇d = (d(x+1) − d(x−1), d(y+1) − d(y−1)), indices clamped at the image border
//   (CLAMP_TO_EDGE), x to the right and y down the rows. Strength q = clamp(|∇d|²·K, 0, 1)
//   with K = 1e6 orthographic, 2e10 perspective.
// - Only where the channel alpha > 0 (elsewhere shade = 1):
//   Σ = Σ_{i,j ∈ [−25, 24], (i,j) ≠ (0,0)} density · w_a · q_nb · w_dist, the neighbour nb =
//   p + (i, j), with δ = (i/W, j/H), a = δ̂·∇̂d_nb, w_a = 1 if a < −0.3 else max(0.7 − a, 0),
//   w_dist = (i² + j²)^−0.54 · clamp(zoom, 0.4, 3), density = clamp(0.02 + 0.015(3 − zoom),
//   0.02, 0.05). Then shade = clamp(1 − clamp(Σ, 0, 1)·darkness, 0.01, 1).
//   The centre tap (0, 0) is excluded: its distance weight 0^−0.54 is infinite and its
//   direction δ̂ undefined (the shader's own 15-tap version zeroes it the same way).
//   δ and ∇d use the same axes, so the y-down rows give the same a as GL's y-up texture.
// - Choices the spec leaves open, stated: neighbours outside the image contribute nothing
//   (a GL CLAMP_TO_EDGE fetch would repeat the border pixel's q once per tap past the
//   border, an artefact, not part of the model); a neighbour with q = 0 contributes 0 (its
//   ∇̂d is undefined, the shader would produce NaN·0). Each term is evaluated in float as
//   ((density·w_a)·q)·w_dist and the sum Σ is accumulated in double.
//
// Which side darkens: at a step from near (small d) to far (large d), ∇d points from near
// to far. A far pixel sees the edge in the direction −∇d, so a ≈ −1 and w_a = 1; a near
// pixel looking straight at the edge has a ≈ +1 and w_a = 0, and only taps more than ~45°
// off the normal (a < 0.7) reach it. The far side is darkened strongly, the near side
// only by a faint oblique halo close to the edge.
//
// Conventions as in imagespace/tone_map.h; the shade buffers have W·H floats, index
// x + W·y. Functions return false when the ChannelImage's buffers do not match its size.
#pragma once

#include <cstdint>
#include <vector>

#include "core/image.h"

namespace fluoray {

struct ShadowParams {
    float darkness = 0.67f;  // the shadow intensity, UI 0–1 ([C] default 0.67)
    float zoom = 1.0f;       // the view's zoom factor
    // far − near of the depth buffer d is measured in (world units); 0: the ChannelImage's
    // own depthFar − depthNear. K = 1e6 is tuned to FluoRender's depth buffer, whose range
    // is far wider than the object (orthographic: near = −far/100, far = 100·radius, see
    // core/fluorender_camera.h, i.e. 101·radius). The marcher's near/far hug the clip box,
    // so every d step is ~50× larger, q ~2500× larger, and q saturates on any sloped
    // surface: the whole surface darkens by `darkness` instead of only behind depth edges.
    // Pass 101·radius here to see FluoRender's shadows (docs/imagespace.md).
    float depthRange = 0.0f;
};

// What the filter reads at a neighbour: its strength q and unit depth gradient ∇̂d
// (0 where q = 0).
struct ShadowSource {
    float q = 0.0f, nx = 0.0f, ny = 0.0f;
};

// Buffers the fast filter can reuse from call to call: a frame's big allocations cost
// page faults (about 6 µs per 4 KiB page on the development VM, 20 ms for a 1024² frame's
// buffers). Optional; results never depend on what a workspace held before.
struct ShadowWorkspace {
    std::vector<float> depth;      // window depth, W·H
    std::vector<uint32_t> count;   // per-column prefix counts of sources
    std::vector<int> rows;         // per column, the rows holding a source
    std::vector<float> q, nx, ny;  // the sources as planes, zero-padded around the image
};

// Window depth of eye depth z (see above).
float WindowDepth(float z, float depthNear, float depthFar, bool orthographic);

// The literal filter: all 2,499 taps for every pixel. The specification in code; slow.
bool ShadowLiteral(std::vector<float> &shade, const ChannelImage &src, const ShadowParams &params);

// The same result, cheaper: each pixel counts the sources (q > 0) in its window from
// per-column prefix counts. With few sources (≤ 48) it visits only those, in the literal's
// order, summing in double like the literal (bit-identical Σ). With many, 16 neighbouring
// pixels walk the 256 nearest taps together (16 SIMD lanes: one AVX-512 register, two
// AVX2 or four SSE2 ones, picked at load time) in chunks of 64 taps summed in float and
// added to a double total, stopping once all 16 have Σ ≥ 1 (every term is ≥ 0, so the
// clamped Σ is then exact). If more than 4 are still below 1 the group walks the rest
// the same way; otherwise those pixels finish alone, row by row over the window, each
// stopping as soon as its own Σ reaches 1. A float sum of ≤ 64 non-negative terms is
// within 63·2^−24 ≈ 3.8e-6 of exact relative to the sum, so the shade is within
// 3.8e-6·darkness of ShadowLiteral's: under the 1e-5 the tests require. Deterministic for
// any thread count (each pixel's work and order depend only on the data).
bool Shadow(std::vector<float> &shade, const ChannelImage &src, const ShadowParams &params,
            ShadowWorkspace *workspace = nullptr);

// dst = src with RGB multiplied by shade (alpha and depth unchanged): spec step 4.
bool ApplyShade(Image &dst, const Image &src, const std::vector<float> &shade, ROI roi = {});

// Shadow (fast) then ApplyShade onto src.image.
bool ShadowOverlay(Image &dst, const ChannelImage &src, const ShadowParams &params, ROI roi = {});
Image ShadowOverlay(const ChannelImage &src, const ShadowParams &params);

}  // namespace fluoray
