// A ray o + t·d, t in [tMin, tMax]. World space is physical (microns): a volume of
// n voxels at spacing s spans [0, n·s] on each axis (spec section 9).
#pragma once

#include <glm/glm.hpp>

#include "core/math.h"

namespace fluoray {

struct Ray {
    glm::vec3 o{0.0f};
    glm::vec3 d{0.0f, 0.0f, 1.0f};
    float tMin = 0.0f;
    float tMax = kInfinity;

    glm::vec3 At(float t) const { return o + t * d; }
};

}  // namespace fluoray
