// Colour-mapped MIP's per-pixel attribute u (spec section 3): the chosen property of the
// brightest sample — its scaled value v, a coordinate, or its gradient magnitude — mapped
// through the colour-map range to [0, 1]. One function for every marcher.
#pragma once

#include <glm/glm.hpp>

#include "core/math.h"
#include "raymarch/integrator.h"
#include "raymarch/sampler.h"

namespace fluoray {

// bestV: the scaled value v of the brightest sample (step 1); bestP: its index-space
// position.
template <typename T>
float MipAttribute(const MarchContext &ctx, const VoxelGrid<T> &grid, float bestV,
                   glm::vec3 bestP) {
    const MarchSettings &s = ctx.settings;
    float a = 0.0f;
    switch (s.colormapSource) {
        case ColormapSource::Intensity:
            a = bestV;
            break;
        // [C]: coordinates enter as 1 − coord, coord normalised to [0, 1].
        case ColormapSource::X:
            a = 1.0f - (bestP.x + 0.5f) / ctx.gridSize.x;
            break;
        case ColormapSource::Y:
            a = 1.0f - (bestP.y + 0.5f) / ctx.gridSize.y;
            break;
        case ColormapSource::Z:
            a = 1.0f - (bestP.z + 0.5f) / ctx.gridSize.z;
            break;
        case ColormapSource::Gradient:
            a = ctx.gradientScale *
                glm::length(
                    CentralDifference(grid, bestP, ctx.settings.interpolation, ctx.gradientStepZ));
            break;
    }
    float range = s.colormapHigh - s.colormapLow;
    return Saturate(range != 0.0f ? (a - s.colormapLow) / range : 0.0f);
}

}  // namespace fluoray
