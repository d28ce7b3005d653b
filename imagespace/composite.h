// Compositing operators for channel and group results (spec section 6), on premultiplied
// RGBA. Depth of the result is the nearer of the two (min) in every operator.
//   Add:  a + b per component, unclamped (composite mode; clamped only at display).
//   Over: front + (1 − front.a)·back (layered mode, front in layer order).
// Conventions as in imagespace/tone_map.h: dst takes the first operand's size; false when
// the operands differ in size. dst may be either operand.
#pragma once

#include <algorithm>

#include <glm/glm.hpp>

#include "core/image.h"

namespace fluoray {

inline glm::vec4 AddPixel(glm::vec4 a, glm::vec4 b) {
    return a + b;
}
inline glm::vec4 OverPixel(glm::vec4 front, glm::vec4 back) {
    return front + (1.0f - front.a) * back;
}

bool Add(Image &dst, const Image &a, const Image &b, ROI roi = {});
bool Over(Image &dst, const Image &front, const Image &back, ROI roi = {});
Image Add(const Image &a, const Image &b);
Image Over(const Image &front, const Image &back);

}  // namespace fluoray
