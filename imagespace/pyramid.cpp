#include "imagespace/pyramid.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace fluoray {

namespace {

// The source indices of output index o on an axis shrinking from n to m = Half(n): two,
// or three for the last output of an odd axis, or one for an axis of size 1.
struct Block {
    int first = 0, count = 1;
};
int Half(int n) {
    return n > 1 ? n / 2 : 1;
}
Block AxisBlock(int o, int n, int m) {
    if (n == 1) return {0, 1};
    Block b{2 * o, 2};
    if (o == m - 1 && (n & 1)) b.count = 3;
    return b;
}

// One halving of a w × h RGB(A) buffer with `stride` floats per pixel (RGB first).
// Every pixel of dst is written, so its buffer is only resized (reused when the size holds).
void Downsample(PyramidLevel &dst, const float *data, int width, int height, int stride) {
    struct {
        int width, height;
    } src{width, height};
    dst.width = Half(src.width);
    dst.height = Half(src.height);
    dst.rgb.resize(size_t(dst.width) * dst.height * 3);
    ParallelFor(dst.height, [&](int64_t yo) {
        // Step 1: average the block's rows into one row of src.width pixels.
        Block by = AxisBlock(int(yo), src.height, dst.height);
        thread_local std::vector<float> row;
        row.assign(size_t(src.width) * 3, 0.0f);
        for (int r = 0; r < by.count; ++r) {
            const float *s = data + size_t(by.first + r) * size_t(src.width) * size_t(stride);
            for (int x = 0; x < src.width; ++x)
                for (int ch = 0; ch < 3; ++ch)
                    row[size_t(x) * 3 + ch] += s[size_t(x) * stride + ch];
        }
        const float invRows = 1.0f / float(by.count);
        // Step 2: average the block's columns of that row.
        float *d = &dst.rgb[size_t(yo) * dst.width * 3];
        for (int xo = 0; xo < dst.width; ++xo) {
            Block bx = AxisBlock(xo, src.width, dst.width);
            const float invCols = 1.0f / float(bx.count);
            for (int ch = 0; ch < 3; ++ch) {
                float sum = 0.0f;
                for (int c = 0; c < bx.count; ++c) sum += row[size_t(bx.first + c) * 3 + ch];
                d[xo * 3 + ch] = (sum * invCols) * invRows;
            }
        }
    });
}

}  // namespace

void BuildPyramid(std::vector<PyramidLevel> &pyramid, const Image &src, int levels) {
    const bool ok = src.width > 0 && src.height > 0 && src.rgba.size() == src.PixelCount() * 4;
    pyramid.resize(ok ? size_t(std::max(levels, 0)) + 1 : 1);  // kept levels keep their buffers
    pyramid[0].width = src.width;                              // level 0 is src itself: not copied
    pyramid[0].height = src.height;
    pyramid[0].rgb.clear();
    if (!ok) return;
    for (int k = 1; k <= levels; ++k) {
        if (k == 1)
            Downsample(pyramid[1], src.rgba.data(), src.width, src.height, 4);
        else {
            const PyramidLevel &prev = pyramid[size_t(k) - 1];
            Downsample(pyramid[size_t(k)], prev.rgb.data(), prev.width, prev.height, 3);
        }
    }
}

std::vector<PyramidLevel> BuildPyramid(const Image &src, int levels) {
    std::vector<PyramidLevel> pyramid;
    BuildPyramid(pyramid, src, levels);
    return pyramid;
}

LinearTap LevelTap(int i, int fullSize, int levelSize) {
    float u = (float(i) + 0.5f) / float(fullSize);
    float p = u * float(levelSize) - 0.5f;
    float p0 = std::floor(p);
    LinearTap t;
    t.f = p - p0;
    t.i0 = Clamp(int(p0), 0, levelSize - 1);
    t.i1 = Clamp(int(p0) + 1, 0, levelSize - 1);
    return t;
}

glm::vec3 SampleLevel(const PyramidLevel &level, int x, int y, int fullW, int fullH) {
    LinearTap tx = LevelTap(x, fullW, level.width), ty = LevelTap(y, fullH, level.height);
    const float *r0 = level.Row(ty.i0), *r1 = level.Row(ty.i1);
    glm::vec3 c;
    for (int ch = 0; ch < 3; ++ch) {
        float left = Mix(r0[tx.i0 * 3 + ch], r1[tx.i0 * 3 + ch], ty.f);
        float right = Mix(r0[tx.i1 * 3 + ch], r1[tx.i1 * 3 + ch], ty.f);
        c[ch] = Mix(left, right, tx.f);
    }
    return c;
}

}  // namespace fluoray
