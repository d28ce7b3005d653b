// Transfer-function parameters of one channel, named as in the spec (section 1) from the
// CLI flag through the scene file to this struct and the formula. Defaults are FluoRender
// 2.26's shipped defaults. Evaluation lives in raymarch/transfer_function_eval.h.
#pragma once

#include <algorithm>

#include <glm/glm.hpp>

namespace fluoray {

struct TransferFunction {
    float gamma3d = 0.7f;       // γ3, "falloff"; the shader uses e = 1/γ3. UI 0.1–4
    float offset = 1.0f;        // m, "saturation"
    float boundary = 0.0f;      // b, "extract boundary" (gradient threshold). UI 0–0.5
    float low = 0.0f;           // lo, low threshold
    float high = 1.0f;          // hi, high threshold
    float softness = 0.0f;      // w, soft-threshold width
    glm::vec3 color{1.0f};      // C, hue and saturation of the channel colour
    float luminance = 1.0f;     // L, the V of the colour in HSV ([C] model)
    float alpha = 0.7f;         // A
    bool transparent = false;   // alpha power p = 2 when on, else 1
    bool alphaEnabled = true;   // false: "solid" mode, (C·t, 1)
    bool invert = false;        // v = 1 − |s|·x
    float sampleRate = 2.0f;    // r: samples per voxel along the ray. UI 0.1–5
    bool shading = false;       // headlight shading inside DVR (spec section 2)
    float lowShading = 1.0f;    // ambient-like term a' = 2 − lowShading. UI 0–2
    float highShading = 10.0f;  // ns, specular exponent. UI 0–10

    float AlphaPower() const { return transparent ? 2.0f : 1.0f; }
    bool operator==(const TransferFunction &) const = default;
};

// The channel colour with its HSV value replaced by the luminance L: in [C] the colour
// is HSV(hue, sat, L). Scaling RGB by L / max(RGB) keeps hue and saturation.
inline glm::vec3 EffectiveColor(const TransferFunction &tf) {
    float v = std::max(tf.color.r, std::max(tf.color.g, tf.color.b));
    if (!(v > 0.0f)) return glm::vec3(0.0f);
    return tf.color * (tf.luminance / v);
}

}  // namespace fluoray
