// 2D tone mapping (spec section 4): gamma, brightness ("luminance") and scale-space
// equalization of one channel's (or group's) image, and the view-level pass that puts the
// composited picture over the background.
//
// Conventions of the imagespace/ operations, stated once (OpenImageIO ImageBufAlgo style):
// - `bool Op(Image &dst, const Image &src, ..., ROI roi = {})` does one operation. It
//   returns false, leaving dst untouched, when the inputs do not fit together (sizes
//   differ); it never throws. If dst does not have src's size it is first made a copy of
//   src; then only the pixels inside roi (default: all, clipped to the image) are written.
//   dst may be src (in place).
// - `Image Op(const Image &src, ...)` is the value form; it throws fluoray::Error naming the
//   operation where the bool form would return false.
// - Work is split into rows (or fixed tiles) run with core/parallel.h; each pixel's result
//   is computed on its own, in a fixed order, so output is bit-identical for any thread
//   count. The thread count is the process-wide one (SetThreadCount).
// - Colour is premultiplied RGBA, as the ray marcher writes it (and as FluoRender's
//   framebuffer holds it): the tone map operates on the stored premultiplied colour.
//   Depth is carried through unchanged.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "core/image.h"
#include "core/tone_params.h"
#include "imagespace/pyramid.h"

namespace fluoray {

// ToneParams lives in core/tone_params.h: scenes (core/) hold it too.

// Step 2, the paper's f(L): B if B ≤ 1; 1/(2 − B) if 1 < B < 2; 256 if B ≥ 2.
// Continuous with a continuous derivative at B = 1 (both sides have slope 1).
inline float BrightnessRemap(float b) {
    if (b <= 1.0f) return b;
    if (b < 2.0f) return 1.0f / (2.0f - b);
    return 256.0f;
}

// x^e as every tone-mapping path computes it (the reference, the fused pass and the view
// pass use this one function, so they stay bit-identical). e = 1 returns x itself. For
// 0 < e ≠ 1: x > 0 finite goes through log2 and exp2 in double — log2 of the mantissa m in
// [√½, √2] by the atanh series 2/ln2·(s + s³/3 + … + s¹¹/11), s = (m − 1)/(m + 1),
// |s| ≤ 0.172 (truncation ≤ 3e-11 absolute), exp2 of the fraction f ∈ [−½, ½] by the
// Taylor series of e^(f·ln2) to degree 10 (truncation ≤ 1e-12 relative) — then rounded to
// float once. For e ≤ 10 (gamma ≥ 0.1) the double result is within 1e-9 relative of the
// exact x^e, so the float is within half an ulp plus that (≤ 6.1e-8 relative) of it, and
// within 1.2e-7 of std::pow, for results in the normal float range. x = 0 gives 0,
// x = +∞ gives +∞, x < 0 or NaN give NaN (as std::pow for the non-integer exponents gamma
// uses); results past the float range saturate to +∞ or 0. e ≤ 0 falls back to std::pow.
// Branch-free, so loops over it vectorise; several times faster than std::pow.
float GammaPow(float x, float e);
// out[i] = GammaPow(in[i], e) for i < n; out may be in.
void GammaPowRow(float *out, const float *in, int n, float e);

// Buffers ToneMap can reuse from call to call (the pyramid levels: 4 MiB for a 1024²
// frame, which costs page faults when allocated anew). Optional; results never depend on
// what a workspace held before.
struct ToneMapWorkspace {
    std::vector<PyramidLevel> pyramid;
    // Per level, the horizontal taps of the region's columns as planes: the level indices
    // i0, i1 relative to a base per chunk of 8 columns, and the weight f (see
    // tone_map.cpp, LevelRowChunks).
    struct Taps {
        std::vector<int> base, rel0, rel1, i0, i1;
        std::vector<float> f;
        bool chunked = true;
    };
    std::vector<Taps> taps;
};

// Steps 2–7 for one pixel: c the stored colour, levels[k − 1] = c_k (already max'ed with
// 0.001) for k = 1…5.
glm::vec3 ToneMapPixel(glm::vec3 c, const glm::vec3 levels[5], const ToneParams &params);

// The tone map, fused: pyramid levels are sampled row by row into small buffers and the
// formula applied in the same pass; no full-resolution intermediate is written. Equal,
// bit for bit, to ToneMapReference.
bool ToneMap(Image &dst, const Image &src, const ToneParams &params, ROI roi = {},
             ToneMapWorkspace *workspace = nullptr);
Image ToneMap(const Image &src, const ToneParams &params);

// The readable whole-buffer version: build the pyramid, upsample each level 1…5 to a full
// resolution buffer, then apply ToneMapPixel. The specification in code for ToneMap.
bool ToneMapReference(Image &dst, const Image &src, const ToneParams &params, ROI roi = {});

// The view-level pass (spec section 4, last paragraph) on the composited premultiplied
// picture: c = f(B)·c^Γ, then (1 − H)c + H·c/(c + 1); alpha a' = clamp(2a − a², 0, 1); then
// over the background: rgb_out = rgb + (1 − a')·background, alpha_out = a' (coverage).
glm::vec4 ViewPassPixel(glm::vec4 c, const ToneParams &params, glm::vec3 background);
bool ViewPass(Image &dst, const Image &src, const ToneParams &params, glm::vec3 background,
              ROI roi = {});
Image ViewPass(const Image &src, const ToneParams &params, glm::vec3 background);

}  // namespace fluoray
