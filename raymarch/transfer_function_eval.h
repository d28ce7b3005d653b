// Evaluation of the five-parameter transfer function (spec section 1) per sample, in
// float. TransferFunctionConstants is set up once per channel and frame (Commit), so the
// per-sample function is a handful of operations and never allocates or throws.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

#include "core/math.h"
#include "core/pow.h"
#include "core/transfer_function.h"
#include "core/volume.h"

namespace fluoray {

struct TransferFunctionConstants {
    float normScale = 1.0f, normBias = 0.0f;  // raw → x
    float s = 1.0f;                           // spec's scalar scale (sign: invert)
    bool invert = false;
    float lo = 0.0f, hi = 1.0f, w = 0.0f;
    float boundary = 0.0f;
    float offset = 1.0f;
    float e = 1.0f;                  // 1/γ3
    float tMin = 0.0f, tMax = 1.0f;  // ε and u of step 5
    float p = 1.0f;                  // alpha power
    float k = 1.0f;                  // opacity correction exponent
    bool colorByT = true;            // p ≤ 1.1: colour carries t
    glm::vec3 color{1.0f};           // C with luminance applied
    float alpha = 1.0f;              // A
    bool solid = false;              // alpha disabled
};

// Sets up the constants. `k` is the opacity-correction exponent (1/r for DVR, 1 for MIP).
TransferFunctionConstants CommitTransferFunction(const TransferFunction &tf, const Volume &volume,
                                                 float k);

// Steps 1–5: the scaled value v and the curve value t. Returns false when the sample is
// rejected by the thresholds (step 2). `g` is the gradient magnitude (used only when
// boundary > 0).
inline bool EvaluateIntensity(const TransferFunctionConstants &c, float x, float g, float *vOut,
                              float *tOut) {
    // 1. Scale (inverted: 1 − |s|·x).
    float v = c.invert ? 1.0f - c.s * x : c.s * x;
    *vOut = v;
    // 2. Hard reject outside the thresholds widened by the soft width.
    if (v < c.lo - c.w || (c.hi < 1.0f && v > c.hi + c.w)) return false;
    // 3. Soft ramp (only with w > 0).
    if (c.w > 0.0f) {
        if (v < c.lo)
            v *= (v - c.lo + c.w) / c.w;
        else if (c.hi < 1.0f && v > c.hi)
            v *= (c.hi + c.w - v) / c.w;
    }
    // 4. Boundary extraction by gradient magnitude.
    if (c.boundary > 0.0f) v *= Clamp(g / c.boundary, 0.0f, 1.0f + 10.0f * c.boundary);
    // 5. Intensity curve (core/pow.h: free for e = 1, i.e. γ3 = 1 and every MIP of
    // colour-mapped MIP).
    *tOut = PowF(Clamp(v / c.offset, c.tMin, c.tMax), c.e);
    return true;
}

// Steps 6–7: premultiplied, alpha-scaled sample colour from t.
inline glm::vec4 SampleColor(const TransferFunctionConstants &c, float t) {
    if (c.solid) return glm::vec4(c.color * t, 1.0f);
    float tp = PowF(t, c.p);
    float as = c.k == 1.0f ? tp : 1.0f - PowF(1.0f - tp, c.k);
    glm::vec3 rgb = c.color * (as * (c.colorByT ? t : 1.0f));
    return glm::vec4(c.alpha * rgb, c.alpha * as);
}

}  // namespace fluoray
