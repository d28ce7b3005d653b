// -fno-trapping-math for this file lets GCC if-convert GammaPow's selects and vectorise
// its row loop. It only permits evaluating operations speculatively (no code here reads
// the floating-point exception flags); every result is the same IEEE float.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math")
#endif

#include "imagespace/tone_map.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "core/error.h"
#include "core/pow.h"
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

// GammaPow for x, e > 0 (the header states the method and its error bound).
// (Selects between computed values only, never a conditional operation: GCC then
// if-converts the loop and vectorises it.)
inline float PowPositiveDouble(float x, float e) {
    int32_t k;
    const float m = SplitMantissa(x, &k);  // core/pow.h: x = 2^k·m, m in [√½, √2]
    constexpr double kC = 2.0 / 0.69314718055994530942;  // 2/ln 2
    const double md = double(m), s = (md - 1.0) / (md + 1.0), s2 = s * s;
    constexpr double kC3 = kC / 3, kC5 = kC / 5, kC7 = kC / 7, kC9 = kC / 9, kC11 = kC / 11;
    const double log2m = s * (kC + s2 * (kC3 + s2 * (kC5 + s2 * (kC7 + s2 * (kC9 + s2 * kC11)))));
    double y = double(e) * (double(k) + log2m);
    y = std::min(std::max(y, -300.0), 300.0);  // far past float's range either way
    // 2^y = 2^n·e^(f ln 2), n = round(y) by the 1.5·2^52 trick (its low bits are n).
    constexpr double kMagic = 6755399441055744.0;
    const double t = y + kMagic;
    const double n = t - kMagic;
    const double z = (y - n) * 0.69314718055994530942;
    // Horner with the coefficients 1/k! (k = 10 … 0), multiplications only.
    double p = 1.0 / 3628800.0;
    p = p * z + 1.0 / 362880.0;
    p = p * z + 1.0 / 40320.0;
    p = p * z + 1.0 / 5040.0;
    p = p * z + 1.0 / 720.0;
    p = p * z + 1.0 / 120.0;
    p = p * z + 1.0 / 24.0;
    p = p * z + 1.0 / 6.0;
    p = p * z + 0.5;
    p = p * z + 1.0;
    p = p * z + 1.0;
    const int64_t ni = std::bit_cast<int64_t>(t) - std::bit_cast<int64_t>(kMagic);
    // 2^n in two factors so that n ∈ [−300, 300] stays a normal double.
    const int64_t n1 = ni >> 1, n2 = ni - n1;
    const double scale1 = std::bit_cast<double>(uint64_t(n1 + 1023) << 52);
    const double scale2 = std::bit_cast<double>(uint64_t(n2 + 1023) << 52);
    float r = float((p * scale1) * scale2);
    const float special = x == 0.0f ? 0.0f : std::numeric_limits<float>::quiet_NaN();
    r = x == std::numeric_limits<float>::infinity() ? x : r;
    return x > 0.0f ? r : special;
}

// x^e, exact (and cheap) for the default e = 1.
inline float Pow(float x, float e) {
    if (e == 1.0f) return x;
    if (!(e > 0.0f)) return std::pow(x, e);
    return PowPositiveDouble(x, e);
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define FLUORAY_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define FLUORAY_CLONES
#endif

// Steps 4–7 over a row of one channel, c already raised to Γ and l_k the Γ'd levels:
// ToneMapPixel's operations in its order, one lane per pixel. Cloned per vector width
// (the divisions dominate: 16 lanes on AVX-512); every clone does the same IEEE float
// operations (no contraction: -ffp-contract=off), so results do not depend on the machine.
FLUORAY_CLONES void ToneRow(float *o, const float *c, const float *l0, const float *l1,
                            const float *l2, const float *l3, const float *l4, int n, float b,
                            float hh) {
    for (int x = 0; x < n; ++x) {
        float v = c[x];
        float rho0 = v / l0[x], rho1 = v / l1[x], rho2 = v / l2[x], rho3 = v / l3[x],
              rho4 = v / l4[x];
        v = b * v;
        float rhoBar = 0.43f * rho0 + 0.26f * rho1 + 0.17f * rho2 + 0.10f * rho3 + 0.04f * rho4;
        v = (1.0f - hh) * v + hh * rhoBar;
        o[x] = (1.0f - hh) * v + hh * (v / (v + 1.0f));
    }
}

// The second half of SampleLevel's arithmetic for one channel of a row, then step 1's
// floor: l[x] = max(Mix(v[i0[x]], v[i1[x]], f[x]), 0.001), v the vertically interpolated
// level row of the channel (planar). The general form, one index pair per pixel.
void LevelRow(float *l, const float *v, const int *i0, const int *i1, const float *f, int n) {
    for (int x = 0; x < n; ++x) l[x] = std::max(Mix(v[i0[x]], v[i1[x]], f[x]), kLevelFloor);
}

// The same without gathers: a level has at most half the row's width, so the 8 outputs
// of a chunk read at most 7 consecutive level samples from base[c]; the chunk loads
// v[base .. base + 7] into one register and picks its operands by two in-register
// permutes (vpermps) with the indices rel0, rel1 (relative to base, all in [0, 7]).
// Mix and the floor are the same float operations in the same order (std::max(m, floor)
// is m < floor ? floor : m), so the result equals LevelRow's bit for bit.
constexpr int kChunk = 8;
FLUORAY_CLONES void LevelRowChunks(float *l, const float *v, const int *base, const int *rel0,
                                   const int *rel1, const float *f, int chunks) {
    typedef float V8 __attribute__((vector_size(kChunk * sizeof(float))));
    typedef int I8 __attribute__((vector_size(kChunk * sizeof(int))));
    const V8 zero = {}, one = zero + 1.0f, floor = zero + kLevelFloor;
    for (int c = 0; c < chunks; ++c) {
        V8 t, vf;
        I8 r0, r1;
        std::memcpy(&t, v + base[c], sizeof t);
        std::memcpy(&r0, rel0 + size_t(c) * kChunk, sizeof r0);
        std::memcpy(&r1, rel1 + size_t(c) * kChunk, sizeof r1);
        std::memcpy(&vf, f + size_t(c) * kChunk, sizeof vf);
#if defined(__clang__)  // clang (the fuzzing build) has no variable-mask __builtin_shuffle
        V8 a, b;
        for (int i = 0; i < kChunk; ++i)
            a[i] = t[r0[i] & (kChunk - 1)], b[i] = t[r1[i] & (kChunk - 1)];
#else
        const V8 a = __builtin_shuffle(t, r0), b = __builtin_shuffle(t, r1);
#endif
        V8 m = a * (one - vf) + b * vf;
        m = m < floor ? floor : m;
        std::memcpy(l + size_t(c) * kChunk, &m, sizeof m);
    }
}

// The row loop's data movement, cloned so AVX2/AVX-512 do the (de-)interleaving with
// wide permutes (the SSE2 code was a third of the tone map's time).
// Level rows: v_ch[j] = Mix(r0[3j + ch], r1[3j + ch], f), SampleLevel's vertical half.
FLUORAY_CLONES void VerticalMix(float *v0, float *v1, float *v2, const float *r0, const float *r1,
                                int n, float f) {
    for (int j = 0; j < n; ++j) {
        v0[j] = Mix(r0[size_t(j) * 3 + 0], r1[size_t(j) * 3 + 0], f);
        v1[j] = Mix(r0[size_t(j) * 3 + 1], r1[size_t(j) * 3 + 1], f);
        v2[j] = Mix(r0[size_t(j) * 3 + 2], r1[size_t(j) * 3 + 2], f);
    }
}
FLUORAY_CLONES void Deinterleave4(float *c0, float *c1, float *c2, float *c3, const float *s,
                                  int n) {
    for (int x = 0; x < n; ++x) {
        c0[x] = s[size_t(x) * 4 + 0];
        c1[x] = s[size_t(x) * 4 + 1];
        c2[x] = s[size_t(x) * 4 + 2];
        c3[x] = s[size_t(x) * 4 + 3];
    }
}
FLUORAY_CLONES void Interleave4(float *d, const float *c0, const float *c1, const float *c2,
                                const float *c3, int n) {
    for (int x = 0; x < n; ++x) {
        d[size_t(x) * 4 + 0] = c0[x];
        d[size_t(x) * 4 + 1] = c1[x];
        d[size_t(x) * 4 + 2] = c2[x];
        d[size_t(x) * 4 + 3] = c3[x];
    }
}

bool AnyEqualization(const ToneParams &p) {
    return p.equalize.r != 0.0f || p.equalize.g != 0.0f || p.equalize.b != 0.0f;
}

}  // namespace

float GammaPow(float x, float e) {
    return Pow(x, e);
}

// One clone per vector width, picked at load time (ifunc): the double arithmetic of
// PowPositiveDouble runs 8 lanes wide on AVX-512. Every clone does the same IEEE operations
// (no contraction: -ffp-contract=off), so results do not depend on the machine.
FLUORAY_CLONES void GammaPowRow(float *out, const float *in, int n, float e) {
    if (e == 1.0f) {
        for (int i = 0; i < n; ++i) out[i] = in[i];
    } else if (!(e > 0.0f)) {
        for (int i = 0; i < n; ++i) out[i] = std::pow(in[i], e);
    } else {
        for (int i = 0; i < n; ++i) out[i] = PowPositiveDouble(in[i], e);
    }
}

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

bool ToneMap(Image &dst, const Image &src, const ToneParams &params, ROI roi,
             ToneMapWorkspace *workspace) {
    if (!WellFormed(src)) return false;
    const ROI r = ClipRoi(roi, src.width, src.height);
    const int w = src.width, h = src.height;
    ToneMapWorkspace local;
    ToneMapWorkspace &ws = workspace ? *workspace : local;

    // Without equalization the levels only enter as 0·ρ̄, so any finite c_k gives the same
    // result: skip the pyramid and use c_k = 1.
    const bool equalize = AnyEqualization(params);
    std::vector<PyramidLevel> &pyramid = ws.pyramid;
    const int n = r.Width();
    const int chunks = (n + kChunk - 1) / kChunk, padded = chunks * kChunk;
    ws.taps.resize(kLevels);
    if (equalize) {
        BuildPyramid(pyramid, src, kLevels);
        for (int k = 0; k < kLevels; ++k) {
            const PyramidLevel &level = pyramid[size_t(k) + 1];
            ToneMapWorkspace::Taps &t = ws.taps[size_t(k)];
            t.i0.resize(size_t(padded));
            t.i1.resize(size_t(padded));
            t.f.resize(size_t(padded));
            t.rel0.resize(size_t(padded));
            t.rel1.resize(size_t(padded));
            t.base.resize(size_t(chunks));
            for (int x = 0; x < padded; ++x) {
                // Past the region's end (padding of the last chunk): repeat its last column.
                const LinearTap lt = LevelTap(r.x0 + std::min(x, n - 1), w, level.width);
                t.i0[size_t(x)] = lt.i0;
                t.i1[size_t(x)] = lt.i1;
                t.f[size_t(x)] = lt.f;
            }
            t.chunked = true;
            for (int c = 0; c < chunks; ++c) {
                const int base = t.i0[size_t(c) * kChunk];
                t.base[size_t(c)] = base;
                for (int j = 0; j < kChunk; ++j) {
                    const size_t x = size_t(c) * kChunk + j;
                    t.rel0[x] = t.i0[x] - base;
                    t.rel1[x] = t.i1[x] - base;
                    // Taps are non-decreasing, i1 ≤ i0 + 1 and a level is at most half as
                    // wide, so this always holds; the gather form stays as the fallback.
                    if (t.rel0[x] < 0 || t.rel1[x] < 0 || t.rel0[x] >= kChunk ||
                        t.rel1[x] >= kChunk)
                        t.chunked = false;
                }
            }
        }
    }

    // After the pyramid is built src is no longer read except at the pixel being written,
    // so dst may alias src.
    PrepareDst(dst, src);
    ParallelRows(r, [&](int y) {
        // THE SCHEDULE, per row: (1) each level is interpolated vertically once (the first
        // half of SampleLevel's arithmetic) into a small planar row per channel; (2) per
        // channel, the levels' horizontal mixes are picked by in-register permutes
        // (LevelRowChunks) into plain arrays, and raised to Γ (GammaPowRow) unless Γ = 1;
        // (3) the formula runs over the row in a loop the compiler vectorises (the 15
        // divisions per pixel dominate the cost; ToneRow runs 16 lanes on AVX-512).
        // Every lane does ToneMapPixel's operations in ToneMapPixel's order (Pow is
        // GammaPow in both), so the result is bit-identical to ToneMapReference.
        // The row buffers are per thread and reused (no allocation per row).
        thread_local std::vector<float> rows[kLevels][3], lv[kLevels], in[4], out[3];
        for (int k = 0; k < kLevels; ++k) {
            if (!equalize) {
                lv[k].assign(size_t(padded), 1.0f);
                continue;
            }
            lv[k].resize(size_t(padded));
            const PyramidLevel &level = pyramid[size_t(k) + 1];
            LinearTap ty = LevelTap(y, h, level.height);
            const float *r0 = level.Row(ty.i0), *r1 = level.Row(ty.i1);
            const int lw = level.width;
            // kChunk zeros past the end: a chunk's load may reach past the last sample.
            for (int ch = 0; ch < 3; ++ch) rows[k][ch].resize(size_t(lw) + kChunk);
            float *v0 = rows[k][0].data(), *v1 = rows[k][1].data(), *v2 = rows[k][2].data();
            VerticalMix(v0, v1, v2, r0, r1, lw, ty.f);
            for (float *v : {v0, v1, v2}) std::fill(v + lw, v + lw + kChunk, 0.0f);
        }
        const float *s = &src.rgba[src.Index(r.x0, y) * 4];
        float *d = &dst.rgba[dst.Index(r.x0, y) * 4];
        // The row's colour as planes (one pass over the interleaved pixels; all of it is
        // read before anything is written, so dst may be src).
        for (int ch = 0; ch < 4; ++ch) in[ch].resize(size_t(padded));
        for (int ch = 0; ch < 3; ++ch) out[ch].resize(size_t(padded));
        Deinterleave4(in[0].data(), in[1].data(), in[2].data(), in[3].data(), s, n);
        for (int ch = 0; ch < 3; ++ch) {
            const float gamma = params.gamma[ch], hh = params.equalize[ch];
            if (equalize)
                for (int k = 0; k < kLevels; ++k) {
                    const ToneMapWorkspace::Taps &t = ws.taps[size_t(k)];
                    float *l = lv[k].data();
                    if (t.chunked)
                        LevelRowChunks(l, rows[k][ch].data(), t.base.data(), t.rel0.data(),
                                       t.rel1.data(), t.f.data(), chunks);
                    else
                        LevelRow(l, rows[k][ch].data(), t.i0.data(), t.i1.data(), t.f.data(), n);
                    if (gamma != 1.0f) GammaPowRow(l, l, n, gamma);  // x^1 = x
                }
            float *c = in[ch].data();
            if (gamma != 1.0f) GammaPowRow(c, c, n, gamma);
            const float b = BrightnessRemap(params.brightness[ch]);
            const float *l0 = lv[0].data(), *l1 = lv[1].data(), *l2 = lv[2].data(),
                        *l3 = lv[3].data(), *l4 = lv[4].data();
            ToneRow(out[ch].data(), c, l0, l1, l2, l3, l4, n, b, hh);
        }
        Interleave4(d, out[0].data(), out[1].data(), out[2].data(), in[3].data(), n);
        if (&dst != &src)
            std::memcpy(&dst.depth[dst.Index(r.x0, y)], &src.depth[src.Index(r.x0, y)],
                        sizeof(float) * size_t(n));
    });
    return true;
}

Image ToneMap(const Image &src, const ToneParams &params) {
    Image dst;
    if (!ToneMap(dst, src, params)) throw Error("ToneMap: malformed image");
    return dst;
}

namespace {

// ViewPassPixel, internal so ViewPass's loop inlines it (with -fPIC GCC does not inline
// an exported function into its own TU: it could be interposed).
inline glm::vec4 ViewPixel(glm::vec4 c, const ToneParams &params, glm::vec3 background) {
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

}  // namespace

glm::vec4 ViewPassPixel(glm::vec4 c, const ToneParams &params, glm::vec3 background) {
    return ViewPixel(c, params, background);
}

namespace {

// ViewPixel over a row, with c^Γ already in p0, p1, p2 (GammaPowRow): the same float
// operations in the same order (BrightnessRemap hoisted, Saturate as Clamp's selects), so
// the result equals ViewPixel's bit for bit. Cloned per vector width like ToneRow.
FLUORAY_CLONES void ViewRow(float *d, const float *s, const float *p0, const float *p1,
                            const float *p2, int n, const float b[3], const float hh[3],
                            const float bg[3]) {
    const float b0 = b[0], b1 = b[1], b2 = b[2], h0 = hh[0], h1 = hh[1], h2 = hh[2];
    const float g0 = bg[0], g1 = bg[1], g2 = bg[2];
    for (int x = 0; x < n; ++x) {
        const float ca = s[size_t(x) * 4 + 3];
        float a = 2.0f * ca - ca * ca;
        a = a < 0.0f ? 0.0f : (a > 1.0f ? 1.0f : a);
        float v0 = b0 * p0[x], v1 = b1 * p1[x], v2 = b2 * p2[x];
        v0 = (1.0f - h0) * v0 + h0 * (v0 / (v0 + 1.0f));
        v1 = (1.0f - h1) * v1 + h1 * (v1 / (v1 + 1.0f));
        v2 = (1.0f - h2) * v2 + h2 * (v2 / (v2 + 1.0f));
        d[size_t(x) * 4 + 0] = v0 + (1.0f - a) * g0;
        d[size_t(x) * 4 + 1] = v1 + (1.0f - a) * g1;
        d[size_t(x) * 4 + 2] = v2 + (1.0f - a) * g2;
        d[size_t(x) * 4 + 3] = a;
    }
}

}  // namespace

bool ViewPass(Image &dst, const Image &src, const ToneParams &params, glm::vec3 background,
              ROI roi) {
    if (!WellFormed(src)) return false;
    PrepareDst(dst, src);
    const ROI r = ClipRoi(roi, src.width, src.height);
    const int n = r.Width();
    const float b[3] = {BrightnessRemap(params.brightness[0]),
                        BrightnessRemap(params.brightness[1]),
                        BrightnessRemap(params.brightness[2])};
    const float hh[3] = {params.equalize[0], params.equalize[1], params.equalize[2]};
    const float bg[3] = {background[0], background[1], background[2]};
    ParallelRows(r, [&](int y) {
        // Per row: the colour planes raised to Γ, then the pixel formula (src is read
        // before dst is written, row by row, so dst may be src).
        thread_local std::vector<float> p[3];
        const float *s = &src.rgba[src.Index(r.x0, y) * 4];
        for (int ch = 0; ch < 3; ++ch) {
            p[ch].resize(size_t(n));
            for (int x = 0; x < n; ++x) p[ch][size_t(x)] = s[size_t(x) * 4 + ch];
            if (params.gamma[ch] != 1.0f)
                GammaPowRow(p[ch].data(), p[ch].data(), n, params.gamma[ch]);
        }
        ViewRow(&dst.rgba[dst.Index(r.x0, y) * 4], s, p[0].data(), p[1].data(), p[2].data(), n, b,
                hh, bg);
        if (&dst != &src)
            std::memcpy(&dst.depth[dst.Index(r.x0, y)], &src.depth[src.Index(r.x0, y)],
                        sizeof(float) * size_t(n));
    });
    return true;
}

Image ViewPass(const Image &src, const ToneParams &params, glm::vec3 background) {
    Image dst;
    if (!ViewPass(dst, src, params, background)) throw Error("ViewPass: malformed image");
    return dst;
}

}  // namespace fluoray
