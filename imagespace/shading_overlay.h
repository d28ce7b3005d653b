// The shading overlay for MIP (spec section 5, last paragraph; the paper's section 4.4).
// The channel is rendered a second time as white, shaded DVR with normal compositing
// (premultiplied, composited over nothing); over a white background that render is
//   overlay = rgb_shaded + (1 − A_total)·1
// per RGB component, and the (colour-mapped) MIP is multiplied by it:
//   rgb_out = rgb_mip · overlay, alpha_out = alpha_mip, depth from the MIP.
// A white render has equal R, G, B, so the overlay is grey and the hue is unchanged;
// where the shaded render is transparent the overlay is 1 (no change).
// Conventions as in imagespace/tone_map.h (dst takes the MIP's size; false when the two
// images differ in size).
#pragma once

#include <glm/glm.hpp>

#include "core/image.h"

namespace fluoray {

inline glm::vec4 ShadingOverlayPixel(glm::vec4 mip, glm::vec4 shaded) {
    const float open = 1.0f - shaded.a;
    return {mip.r * (shaded.r + open), mip.g * (shaded.g + open), mip.b * (shaded.b + open), mip.a};
}

bool ShadingOverlay(Image &dst, const Image &mip, const Image &shadedWhite, ROI roi = {});
Image ShadingOverlay(const Image &mip, const Image &shadedWhite);

}  // namespace fluoray
