// Tone-mapping parameters of a group or of the view (spec section 4). Applied by
// imagespace/tone_map.h; held here because scenes (core/) carry them.
#pragma once

#include <glm/glm.hpp>

namespace fluoray {

// Per-RGB-component parameters in spec units: Γ is the exponent, B the brightness before
// the remap f(B) of step 2, H the equalization blend. Defaults leave the image unchanged.
struct ToneParams {
    ToneParams() = default;
    // The synced form: the same value for R, G and B.
    ToneParams(float gamma_, float brightness_, float equalize_)
        : gamma(gamma_), brightness(brightness_), equalize(equalize_) {}
    ToneParams(glm::vec3 gamma_, glm::vec3 brightness_, glm::vec3 equalize_)
        : gamma(gamma_), brightness(brightness_), equalize(equalize_) {}

    glm::vec3 gamma{1.0f};       // Γ, exponent per RGB component
    glm::vec3 brightness{1.0f};  // B, per RGB component, before f(B)
    glm::vec3 equalize{0.0f};    // H in [0, 1], per RGB component

    bool operator==(const ToneParams &) const = default;
};

}  // namespace fluoray
