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
    const int n = r.Width();
    ParallelRows(r, [&](int y) {
        // THE SCHEDULE, per row: (1) each level is interpolated vertically once (the first
        // half of SampleLevel's arithmetic) into a small row; (2) per channel, the levels'
        // horizontal mixes are gathered into plain arrays; (3) the formula runs over the
        // row in a loop the compiler vectorises (the 15 divisions per pixel dominate the
        // cost; 4-wide divps instead of divss). Every lane does ToneMapPixel's operations in
        // ToneMapPixel's order, so the result is bit-identical to ToneMapReference.
        // Measured (2 cores, 1024², H > 0, Γ = 1): per-pixel ToneMapPixel 30 ms CPU, this
        // row form about 3× less.
        std::vector<float> rows[kLevels], lv[kLevels];
        std::vector<float> in(static_cast<size_t>(n)), out(static_cast<size_t>(n));
        for (int k = 0; k < kLevels; ++k) {
            lv[k].assign(size_t(n), 1.0f);
            if (!equalize) continue;
            const PyramidLevel &level = pyramid[size_t(k) + 1];
            LinearTap ty = LevelTap(y, h, level.height);
            const float *r0 = level.Row(ty.i0), *r1 = level.Row(ty.i1);
            rows[k].resize(size_t(level.width) * 3);
            for (size_t j = 0; j < rows[k].size(); ++j) rows[k][j] = Mix(r0[j], r1[j], ty.f);
        }
        const float *s = &src.rgba[src.Index(r.x0, y) * 4];
        for (int ch = 0; ch < 3; ++ch) {
            if (equalize)
                for (int k = 0; k < kLevels; ++k) {
                    const LinearTap *tx = &columnTaps[k][size_t(r.x0)];
                    const float *v = rows[k].data();
                    float *l = lv[k].data();
                    for (int x = 0; x < n; ++x)
                        l[x] = std::max(Mix(v[tx[x].i0 * 3 + ch], v[tx[x].i1 * 3 + ch], tx[x].f),
                                        kLevelFloor);
                }
            for (int x = 0; x < n; ++x) in[size_t(x)] = s[size_t(x) * 4 + ch];
            const float gamma = params.gamma[ch], hh = params.equalize[ch];
            const float b = BrightnessRemap(params.brightness[ch]);
            const float *l0 = lv[0].data(), *l1 = lv[1].data(), *l2 = lv[2].data(),
                        *l3 = lv[3].data(), *l4 = lv[4].data();
            float *o = out.data();
            const float *c = in.data();
            if (gamma == 1.0f) {
                for (int x = 0; x < n; ++x) {
                    float v = c[x];
                    float rho0 = v / l0[x], rho1 = v / l1[x], rho2 = v / l2[x], rho3 = v / l3[x],
                          rho4 = v / l4[x];
                    v = b * v;
                    float rhoBar =
                        0.43f * rho0 + 0.26f * rho1 + 0.17f * rho2 + 0.10f * rho3 + 0.04f * rho4;
                    v = (1.0f - hh) * v + hh * rhoBar;
                    o[x] = (1.0f - hh) * v + hh * (v / (v + 1.0f));
                }
            } else {
                for (int x = 0; x < n; ++x) {
                    float v = std::pow(c[x], gamma);
                    float rho0 = v / std::pow(l0[x], gamma), rho1 = v / std::pow(l1[x], gamma),
                          rho2 = v / std::pow(l2[x], gamma), rho3 = v / std::pow(l3[x], gamma),
                          rho4 = v / std::pow(l4[x], gamma);
                    v = b * v;
                    float rhoBar =
                        0.43f * rho0 + 0.26f * rho1 + 0.17f * rho2 + 0.10f * rho3 + 0.04f * rho4;
                    v = (1.0f - hh) * v + hh * rhoBar;
                    o[x] = (1.0f - hh) * v + hh * (v / (v + 1.0f));
                }
            }
            float *d = &dst.rgba[dst.Index(r.x0, y) * 4];
            for (int x = 0; x < n; ++x) d[size_t(x) * 4 + ch] = o[x];
        }
        for (int x = 0; x < n; ++x) {
            const size_t i = src.Index(r.x0 + x, y);
            dst.rgba[i * 4 + 3] = src.rgba[i * 4 + 3];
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
