// The scale-space pyramid of the tone mapper's equalization (spec section 4 step 1): the
// CPU counterpart of a GL mipmap of the channel image, and its bilinear lookup.
//
// Conventions, stated once (they are the GL rules the shader relies on):
// - Level 0 is the image itself. Level k+1 has size max(1, floor(Wk/2)) × max(1,
//   floor(Hk/2)) (the GL mip size rule). Its pixel (x, y) is the mean of the level-k
//   block of columns {2x, 2x+1} × rows {2y, 2y+1} (a box filter). When Wk is odd the last
//   column of level k+1 also takes column 2x+2, so its block is 3 wide and no pixel of
//   level k is dropped (each of the 3 columns weighs 1/3); rows likewise; a size-1 axis
//   stays 1 (its block is the single column or row). The block mean is separable: rows are
//   averaged first, then columns.
// - A level is sampled at a full-resolution pixel's centre: normalised coordinate
//   u = (x + 0.5)/W, level pixel coordinate px = u·Wk − 0.5 (and the same for y), then
//   bilinear between floor(px) and floor(px) + 1 with both indices clamped to [0, Wk − 1]
//   (GL_LINEAR with CLAMP_TO_EDGE). Interpolation is vertical first, then horizontal, each
//   a GLSL mix; weights are exact floats (GPUs round them to 8 bits; we do not).
// - Only the RGB channels are kept: the tone mapper passes alpha through.
#pragma once

#include <vector>

#include "core/image.h"

namespace fluoray {

// One RGB float level: 3 floats per pixel, row-major, row 0 at the top.
struct PyramidLevel {
    int width = 0, height = 0;
    std::vector<float> rgb;
    const float *Row(int y) const { return &rgb[size_t(y) * size_t(width) * 3]; }
};

// Levels 0..levels of the RGB of src. Level 0 holds only the size (its pixels are src's;
// copying them would cost a full-resolution buffer). Rows are built in parallel;
// the result does not depend on the thread count.
std::vector<PyramidLevel> BuildPyramid(const Image &src, int levels);
// The same into `pyramid`, reusing its levels' buffers (no allocation when the sizes are
// those of the previous call).
void BuildPyramid(std::vector<PyramidLevel> &pyramid, const Image &src, int levels);

// Where a full-resolution index i (of fullSize) lands on an axis of levelSize samples:
// the two clamped neighbours and the weight of the second.
struct LinearTap {
    int i0 = 0, i1 = 0;
    float f = 0.0f;
};
LinearTap LevelTap(int i, int fullSize, int levelSize);

// Bilinear RGB sample of `level` at full-resolution pixel (x, y) of a fullW × fullH image.
glm::vec3 SampleLevel(const PyramidLevel &level, int x, int y, int fullW, int fullH);

}  // namespace fluoray
