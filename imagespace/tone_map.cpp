#include "imagespace/tone_map.h"

#include <cmath>
#include <vector>

#include "core/error.h"
#include "imagespace/image_op.h"
#include "imagespace/pyramid.h"

namespace fluoray {

using imagespace::ClipRoi;
using imagespace::ParallelRows;
using imagespace::PrepareDst;
using imagespace::WellFormed;

namespace {

constexpr int kLevels = 5;
constexpr float kLevelFloor = 0.001f;  // step 1: c_k = max(sample, 0.001)

// x^e, exact (and cheap) for the default e = 1.
inline float Pow(float x, float e) {
    return e == 1.0f ? x : std::pow(x, e);
}

bool AnyEqualization(const ToneParams &p) {
    return p.equalize.r != 0.0f || p.equalize.g != 0.0f || p.equalize.b != 0.0f;
}

}  // namespace

glm::vec3 ToneMapPixel(glm::vec3 c, const glm::vec3 levels[5], const ToneParams &params) {
    glm::vec3 out;
    for (int ch = 0; ch < 3; ++ch) {
        const float gamma = params.gamma[ch], h = params.equalize[ch];
        // Step 2: brightness remap.
        const float b = BrightnessRemap(params.brightness[ch]);
        // Step 3: gamma, and the ratios to the gamma'd scale-space averages.
        float v = Pow(c[ch], gamma);
        float rho[kLevels];
        for (int k = 0; k < kLevels; ++k) rho[k] = v / Pow(levels[k][ch], gamma);
        // Step 4: brightness.
        v = b * v;
        // Step 5: the paper's weights v_i.
        float rhoBar =
            0.43f * rho[0] + 0.26f * rho[1] + 0.17f * rho[2] + 0.10f * rho[3] + 0.04f * rho[4];
        // Step 6: blend towards the equalized value.
        v = (1.0f - h) * v + h * rhoBar;
        // Step 7: blend towards the compressed value.
        out[ch] = (1.0f - h) * v + h * (v / (v + 1.0f));
    }
    return out;
}

bool ToneMapReference(Image &dst, const Image &src, const ToneParams &params, ROI roi) {
    if (!WellFormed(src)) return false;
    PrepareDst(dst, src);
    const ROI r = ClipRoi(roi, src.width, src.height);
    const int w = src.width, h = src.height;

    // Step 1 as whole buffers: the pyramid, then each level 1…5 upsampled to full size.
    std::vector<PyramidLevel> pyramid = BuildPyramid(src, kLevels);
    std::vector<std::vector<glm::vec3>> sampled(kLevels);
    for (int k = 0; k < kLevels; ++k) {
        sampled[k].resize(src.PixelCount());
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                glm::vec3 c = SampleLevel(pyramid[size_t(k) + 1], x, y, w, h);
                for (int ch = 0; ch < 3; ++ch) c[ch] = std::max(c[ch], kLevelFloor);
                sampled[k][src.Index(x, y)] = c;
            }
    }

    // Steps 2–7 per pixel; alpha and depth pass through.
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
            size_t i = src.Index(x, y);
            glm::vec3 levels[kLevels];
            for (int k = 0; k < kLevels; ++k) levels[k] = sampled[k][i];
            glm::vec4 c = src.Pixel(x, y);
            glm::vec3 t = ToneMapPixel(glm::vec3(c), levels, params);
            dst.SetPixel(x, y, glm::vec4(t, c.a));
            dst.depth[i] = src.depth[i];
        }
    return true;
}

bool ToneMap(Image &dst, const Image &src, const ToneParams &params, ROI roi) {
    if (!WellFormed(src)) return false;
    const ROI r = ClipRoi(roi, src.width, src.height);
    const int w = src.width, h = src.height;

    // Without equalization the levels only enter as 0·ρ̄, so any finite c_k gives the same
    // result: skip the pyramid and use c_k = 1.
    const bool equalize = AnyEqualization(params);
    std::vector<PyramidLevel> pyramid;
    std::vector<std::vector<LinearTap>> columnTaps(kLevels);
    if (equalize) {
        pyramid = BuildPyramid(src, kLevels);
        for (int k = 0; k < kLevels; ++k) {
            const PyramidLevel &level = pyramid[size_t(k) + 1];
            columnTaps[k].resize(size_t(w));
            for (int x = 0; x < w; ++x) columnTaps[k][x] = LevelTap(x, w, level.width);
        }
    }

    // After the pyramid is built src is no longer read except at the pixel being written,
    // so dst may alias src.
    PrepareDst(dst, src);
    ParallelRows(r, [&](int y) {
        // Per row, interpolate each level vertically once (the first half of SampleLevel's
        // arithmetic); per pixel only the horizontal mix remains.
        std::vector<float> rows[kLevels];
        if (equalize)
            for (int k = 0; k < kLevels; ++k) {
                const PyramidLevel &level = pyramid[size_t(k) + 1];
                LinearTap ty = LevelTap(y, h, level.height);
                const float *r0 = level.Row(ty.i0), *r1 = level.Row(ty.i1);
                rows[k].resize(size_t(level.width) * 3);
                for (size_t j = 0; j < rows[k].size(); ++j) rows[k][j] = Mix(r0[j], r1[j], ty.f);
            }
        glm::vec3 levels[kLevels];
        for (int k = 0; k < kLevels; ++k) levels[k] = glm::vec3(1.0f);
        for (int x = r.x0; x < r.x1; ++x) {
            if (equalize)
                for (int k = 0; k < kLevels; ++k) {
                    const LinearTap &tx = columnTaps[k][x];
                    const float *v = rows[k].data();
                    for (int ch = 0; ch < 3; ++ch)
                        levels[k][ch] =
                            std::max(Mix(v[tx.i0 * 3 + ch], v[tx.i1 * 3 + ch], tx.f), kLevelFloor);
                }
            size_t i = src.Index(x, y);
            const float *s = &src.rgba[i * 4];
            const float alpha = s[3];
            glm::vec3 t = ToneMapPixel(glm::vec3(s[0], s[1], s[2]), levels, params);
            float *d = &dst.rgba[i * 4];
            d[0] = t.r, d[1] = t.g, d[2] = t.b, d[3] = alpha;
            dst.depth[i] = src.depth[i];
        }
    });
    return true;
}

Image ToneMap(const Image &src, const ToneParams &params) {
    Image dst;
    if (!ToneMap(dst, src, params)) throw Error("ToneMap: malformed image");
    return dst;
}

glm::vec4 ViewPassPixel(glm::vec4 c, const ToneParams &params, glm::vec3 background) {
    const float a = Saturate(2.0f * c.a - c.a * c.a);
    glm::vec4 out;
    for (int ch = 0; ch < 3; ++ch) {
        const float hh = params.equalize[ch];
        float v = BrightnessRemap(params.brightness[ch]) * Pow(c[ch], params.gamma[ch]);
        v = (1.0f - hh) * v + hh * (v / (v + 1.0f));
        out[ch] = v + (1.0f - a) * background[ch];
    }
    out.a = a;
    return out;
}

bool ViewPass(Image &dst, const Image &src, const ToneParams &params, glm::vec3 background,
              ROI roi) {
    if (!WellFormed(src)) return false;
    PrepareDst(dst, src);
    const ROI r = ClipRoi(roi, src.width, src.height);
    ParallelRows(r, [&](int y) {
        for (int x = r.x0; x < r.x1; ++x) {
            dst.SetPixel(x, y, ViewPassPixel(src.Pixel(x, y), params, background));
            dst.depth[src.Index(x, y)] = src.depth[src.Index(x, y)];
        }
    });
    return true;
}

Image ViewPass(const Image &src, const ToneParams &params, glm::vec3 background) {
    Image dst;
    if (!ViewPass(dst, src, params, background)) throw Error("ViewPass: malformed image");
    return dst;
}

}  // namespace fluoray
