// Tests of the 2D tone map (spec section 4) and the view-level pass.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "core/error.h"
#include "core/parallel.h"
#include "imagespace/tone_map.h"

namespace fluoray {
namespace {

Image RandomImage(int w, int h, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Image img(w, h);
    for (float &v : img.rgba) v = u(rng);
    for (float &z : img.depth) z = 10.0f * u(rng);
    return img;
}

bool BitwiseEqual(const Image &a, const Image &b) {
    return a.width == b.width && a.height == b.height && a.rgba.size() == b.rgba.size() &&
           std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)) == 0 &&
           std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * sizeof(float)) == 0;
}

TEST(BrightnessRemap, PiecewiseValues) {
    EXPECT_EQ(BrightnessRemap(0.5f), 0.5f);  // B ≤ 1: B
    EXPECT_EQ(BrightnessRemap(1.0f), 1.0f);
    EXPECT_EQ(BrightnessRemap(1.5f), 2.0f);   // 1/(2 − 1.5)
    EXPECT_EQ(BrightnessRemap(1.75f), 4.0f);  // 1/(2 − 1.75)
    EXPECT_EQ(BrightnessRemap(2.0f), 256.0f);
    EXPECT_EQ(BrightnessRemap(3.0f), 256.0f);
}

TEST(BrightnessRemap, MonotonicAndSmoothAtOne) {
    float prev = BrightnessRemap(0.0f);
    for (int i = 1; i < 1990; ++i) {
        float v = BrightnessRemap(i * 0.001f);
        EXPECT_GT(v, prev) << "B = " << i * 0.001f;
        prev = v;
    }
    // Continuous at 1 and the one-sided slopes agree (both 1): left (f(1) − f(1 − h))/h = 1,
    // right (1/(1 − h) − 1)/h = 1/(1 − h) → 1.
    const float h = 1e-3f;
    EXPECT_NEAR(BrightnessRemap(1.0f + 1e-6f), 1.0f, 1e-5f);
    const float left = (BrightnessRemap(1.0f) - BrightnessRemap(1.0f - h)) / h;
    const float right = (BrightnessRemap(1.0f + h) - BrightnessRemap(1.0f)) / h;
    EXPECT_NEAR(left, 1.0f, 1e-3f);
    EXPECT_NEAR(right, 1.0f, 2e-3f);
    EXPECT_NEAR(left, right, 2e-3f);
}

TEST(ToneMapPixel, FormulaByHand) {
    // c = 0.25, Γ = 2, B = 1.5, H = 0.5, every c_k = 0.5.
    // Step 2: b' = 1/(2 − 1.5) = 2. Step 3: c^Γ = 0.0625; ρ_k = 0.0625/0.5² = 0.25.
    // Step 4: c = 2·0.0625 = 0.125. Step 5: ρ̄ = 0.25 (the weights sum to 1).
    // Step 6: 0.5·0.125 + 0.5·0.25 = 0.1875.
    // Step 7: 0.5·0.1875 + 0.5·0.1875/1.1875 = 0.09375 + 0.078947368 = 0.172697368.
    glm::vec3 levels[5];
    for (auto &l : levels) l = glm::vec3(0.5f);
    glm::vec3 out = ToneMapPixel(glm::vec3(0.25f), levels, ToneParams(2.0f, 1.5f, 0.5f));
    EXPECT_NEAR(out.r, 0.172697368f, 1e-6f);
    EXPECT_NEAR(out.g, 0.172697368f, 1e-6f);
}

TEST(ToneMapPixel, WeightsAreThePapers) {
    // Γ = 1, B = 1, H = 1 and c = 1 with c_k = 1, 2, 4, 8, 16: ρ = 1, 1/2, 1/4, 1/8, 1/16;
    // ρ̄ = 0.43 + 0.13 + 0.0425 + 0.0125 + 0.0025 = 0.6175; step 6 (H = 1): c = 0.6175;
    // step 7: 0.6175/1.6175 = 0.381761978.
    glm::vec3 levels[5] = {glm::vec3(1), glm::vec3(2), glm::vec3(4), glm::vec3(8), glm::vec3(16)};
    glm::vec3 out = ToneMapPixel(glm::vec3(1.0f), levels, ToneParams(1.0f, 1.0f, 1.0f));
    EXPECT_NEAR(out.r, 0.381761978f, 1e-6f);
}

TEST(ToneMapPixel, NoEqualizationLeavesGammaAndBrightnessAlone) {
    // H = 0: output = b'·c^Γ whatever the levels: 0.5·0.25² = 0.03125.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.001f, 5.0f);
    for (int n = 0; n < 20; ++n) {
        glm::vec3 levels[5];
        for (auto &l : levels) l = glm::vec3(u(rng), u(rng), u(rng));
        glm::vec3 out = ToneMapPixel(glm::vec3(0.25f), levels, ToneParams(2.0f, 0.5f, 0.0f));
        EXPECT_EQ(out.r, 0.03125f);
        EXPECT_EQ(out.b, 0.03125f);
    }
}

TEST(ToneMap, ConstantImageClosedForm) {
    // A constant c: every pyramid level is c (odd sizes included), so c_k = c, ρ_k = 1,
    // ρ̄ = 1. With c = 0.5, Γ = 0.5, B = 1, H = 0.5:
    // c^Γ = 0.707106781; step 6: 0.5·0.707106781 + 0.5·1 = 0.853553391;
    // step 7: 0.5·0.853553391 + 0.5·0.853553391/1.853553391 = 0.426776695 + 0.230247857
    //       = 0.657024552.
    Image img(37, 23);
    for (size_t p = 0; p < img.PixelCount(); ++p)
        for (int ch = 0; ch < 4; ++ch) img.rgba[p * 4 + ch] = ch == 3 ? 0.75f : 0.5f;
    for (bool reference : {false, true}) {
        Image out;
        ToneParams params(0.5f, 1.0f, 0.5f);
        ASSERT_TRUE(reference ? ToneMapReference(out, img, params) : ToneMap(out, img, params));
        for (size_t p = 0; p < out.PixelCount(); ++p) {
            EXPECT_NEAR(out.rgba[p * 4 + 0], 0.657024552f, 2e-6f);
            EXPECT_NEAR(out.rgba[p * 4 + 2], 0.657024552f, 2e-6f);
            EXPECT_EQ(out.rgba[p * 4 + 3], 0.75f);  // alpha passes through
        }
    }
}

TEST(ToneMap, FusedEqualsReferenceBitwise) {
    Image img = RandomImage(61, 47, 7);
    ToneParams params(glm::vec3(0.8f, 1.0f, 1.3f), glm::vec3(0.9f, 1.2f, 1.0f),
                      glm::vec3(0.3f, 0.7f, 1.0f));
    Image fused, reference;
    ASSERT_TRUE(ToneMap(fused, img, params));
    ASSERT_TRUE(ToneMapReference(reference, img, params));
    EXPECT_TRUE(BitwiseEqual(fused, reference));
    // Some pixel actually changed.
    EXPECT_NE(fused.rgba[0], img.rgba[0]);
}

TEST(ToneMap, FusedEqualsReferenceAtEdgeSizesAndRois) {
    // Widths where the level taps clamp on both sides (1, 2, 3), odd widths whose levels
    // take 3-wide blocks, a width past one 8-column chunk, and a region starting off the
    // chunk grid: the chunked level lookup must give the reference's bits everywhere.
    ToneParams params(glm::vec3(0.7f, 1.0f, 1.4f), glm::vec3(1.1f), glm::vec3(0.6f, 0.2f, 1.0f));
    const int sizes[][2] = {{1, 5}, {2, 3}, {3, 1}, {7, 9}, {130, 9}, {257, 33}};
    for (const auto &sz : sizes) {
        Image img = RandomImage(sz[0], sz[1], uint32_t(sz[0] * 31 + sz[1]));
        Image fused, reference;
        ASSERT_TRUE(ToneMap(fused, img, params));
        ASSERT_TRUE(ToneMapReference(reference, img, params));
        EXPECT_TRUE(BitwiseEqual(fused, reference)) << sz[0] << "x" << sz[1];
    }
    Image img = RandomImage(131, 20, 3);
    const ROI roi{13, 122, 3, 17};
    Image fused = img, reference = img;
    ASSERT_TRUE(ToneMap(fused, img, params, roi));
    ASSERT_TRUE(ToneMapReference(reference, img, params, roi));
    EXPECT_TRUE(BitwiseEqual(fused, reference));
}

TEST(ViewPass, ImageEqualsPixelFormulaBitwise) {
    // The row kernel against ViewPassPixel, pixel by pixel, with Γ ≠ 1, a per-component
    // H and alphas outside [0, 1] (2a − a² clamps both ways); in place too.
    Image img = RandomImage(37, 11, 21);
    for (size_t i = 0; i < img.PixelCount(); i += 3)
        img.rgba[i * 4 + 3] = 2.5f * img.rgba[i * 4 + 3] - 0.5f;
    ToneParams params(glm::vec3(0.6f, 1.0f, 1.7f), glm::vec3(0.8f, 1.2f, 1.6f),
                      glm::vec3(0.0f, 0.5f, 1.0f));
    const glm::vec3 bg(0.2f, 0.4f, 0.9f);
    Image out;
    ASSERT_TRUE(ViewPass(out, img, params, bg));
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const glm::vec4 want = ViewPassPixel(img.Pixel(x, y), params, bg),
                            got = out.Pixel(x, y);
            for (int ch = 0; ch < 4; ++ch)
                ASSERT_EQ(std::memcmp(&want[ch], &got[ch], sizeof(float)), 0) << x << "," << y;
            EXPECT_EQ(out.Depth(x, y), img.Depth(x, y));
        }
    Image inPlace = img;
    ASSERT_TRUE(ViewPass(inPlace, inPlace, params, bg));
    EXPECT_TRUE(BitwiseEqual(inPlace, out));
}

TEST(GammaPow, WithinOneMillionthOfStdPow) {
    // Log-spaced x over the normal float range (and the tone map's [0.001, 1] densely),
    // gamma exponents 1/G for G in the UI's 0.1..4. Compared against the double-precision
    // pow so that the bound is the header's (≤ 6.1e-8 + rounding), far inside 1e-6.
    const float exponents[] = {0.25f, 1.0f / 3.0f, 0.5f, 1.0f / 1.4f, 0.9f,
                               1.1f,  2.0f,        2.2f, 10.0f};
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> logx(-20.0f, 20.0f), unit(0.001f, 1.0f);
    double worst = 0.0;
    for (float e : exponents)
        for (int i = 0; i < 20000; ++i) {
            const float x = i % 2 ? std::exp2(logx(rng)) : unit(rng);
            const double exact = std::pow(double(x), double(e));
            if (exact < 1e-37 || exact > 1e37) continue;  // outside the normal float range
            const double rel = std::abs(double(GammaPow(x, e)) - exact) / exact;
            worst = std::max(worst, rel);
            ASSERT_LE(rel, 1e-6) << "x = " << x << ", e = " << e;
            ASSERT_LE(std::abs(double(GammaPow(x, e)) - double(std::pow(x, e))) / exact, 1e-6);
        }
    EXPECT_LE(worst, 1.3e-7);  // about one float ulp
}

TEST(GammaPow, ExactAndSpecialValues) {
    EXPECT_EQ(GammaPow(0.37f, 1.0f), 0.37f);  // e = 1 is the identity
    EXPECT_EQ(GammaPow(1.0f, 0.7f), 1.0f);
    EXPECT_EQ(GammaPow(4.0f, 0.5f), 2.0f);  // exact powers of two come out exact
    EXPECT_EQ(GammaPow(0.25f, 2.0f), 0.0625f);
    EXPECT_EQ(GammaPow(0.0f, 0.5f), 0.0f);
    EXPECT_EQ(GammaPow(INFINITY, 0.5f), INFINITY);
    EXPECT_TRUE(std::isnan(GammaPow(-1.0f, 0.5f)));
    EXPECT_TRUE(std::isnan(GammaPow(NAN, 0.5f)));
    EXPECT_EQ(GammaPow(1e30f, 10.0f), INFINITY);  // past the float range
    EXPECT_EQ(GammaPow(1e-30f, 10.0f), 0.0f);
    // A denormal input: (2^-140)^0.25 = 2^-35.
    EXPECT_FLOAT_EQ(GammaPow(std::ldexp(1.0f, -140), 0.25f), std::ldexp(1.0f, -35));
    // The row form is the scalar one.
    float row[3] = {0.5f, 0.001f, 3.0f}, out[3];
    GammaPowRow(out, row, 3, 0.45f);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(out[i], GammaPow(row[i], 0.45f));
}

TEST(ToneMap, WorkspaceReuseDoesNotChangeResults) {
    // A workspace filled by a bigger, different image gives the same bits as none.
    ToneMapWorkspace ws;
    ToneParams params(0.6f, 1.2f, 0.5f);
    Image big = RandomImage(90, 70, 12), small = RandomImage(41, 23, 13), a, b;
    ASSERT_TRUE(ToneMap(a, big, params, {}, &ws));
    ASSERT_TRUE(ToneMap(a, small, params, {}, &ws));
    ASSERT_TRUE(ToneMap(b, small, params));
    EXPECT_TRUE(BitwiseEqual(a, b));
}

TEST(ToneMap, RoiWritesOnlyInside) {
    Image img = RandomImage(20, 10, 9);
    Image out = img;
    ToneParams params(0.5f, 1.3f, 0.4f);
    ASSERT_TRUE(ToneMap(out, img, params, ROI{5, 9, 2, 4}));
    Image full;
    ASSERT_TRUE(ToneMap(full, img, params));
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 20; ++x) {
            bool inside = x >= 5 && x < 9 && y >= 2 && y < 4;
            EXPECT_EQ(out.Pixel(x, y), inside ? full.Pixel(x, y) : img.Pixel(x, y));
        }
}

TEST(ToneMap, InPlaceEqualsOutOfPlace) {
    Image img = RandomImage(33, 17, 11);
    ToneParams params(0.7f, 1.1f, 0.6f);
    Image out;
    ASSERT_TRUE(ToneMap(out, img, params));
    ASSERT_TRUE(ToneMap(img, img, params));
    EXPECT_TRUE(BitwiseEqual(out, img));
}

TEST(ToneMap, ThreadCountIndependent) {
    Image img = RandomImage(300, 190, 5);
    ToneParams params(glm::vec3(0.8f, 1.0f, 1.3f), glm::vec3(1.2f), glm::vec3(0.5f));
    SetThreadCount(1);
    Image one = ToneMap(img, params), view1 = ViewPass(img, params, glm::vec3(0.1f));
    SetThreadCount(2);
    Image two = ToneMap(img, params), view2 = ViewPass(img, params, glm::vec3(0.1f));
    SetThreadCount(0);
    EXPECT_TRUE(BitwiseEqual(one, two));
    EXPECT_TRUE(BitwiseEqual(view1, view2));
}

TEST(ToneMap, RejectsMalformedImage) {
    Image bad(4, 4);
    bad.rgba.resize(3);
    Image out;
    EXPECT_FALSE(ToneMap(out, bad, ToneParams()));
    EXPECT_THROW(ToneMap(bad, ToneParams()), Error);
}

TEST(ViewPass, FormulaByHand) {
    // rgb 0.25, a = 0.5: a' = 2·0.5 − 0.25 = 0.75; Γ = 1, B = 1, H = 0: c = 0.25;
    // over background (1, 0, 0.5): 0.25 + 0.25·bg = (0.5, 0.25, 0.375).
    glm::vec4 out = ViewPassPixel(glm::vec4(0.25f, 0.25f, 0.25f, 0.5f), ToneParams(),
                                  glm::vec3(1.0f, 0.0f, 0.5f));
    EXPECT_FLOAT_EQ(out.r, 0.5f);
    EXPECT_FLOAT_EQ(out.g, 0.25f);
    EXPECT_FLOAT_EQ(out.b, 0.375f);
    EXPECT_FLOAT_EQ(out.a, 0.75f);
    // H = 1, B = 1.5 (b' = 2), Γ = 2: c = 2·0.25² = 0.125 → 0.125/1.125 = 0.111111;
    // a = 0.5 → a' = 0.75; background 0.
    out = ViewPassPixel(glm::vec4(0.25f, 0.25f, 0.25f, 0.5f), ToneParams(2.0f, 1.5f, 1.0f),
                        glm::vec3(0.0f));
    EXPECT_NEAR(out.r, 0.1111111f, 1e-6f);
    // An opaque pixel hides the background; alpha clamps at 1.
    out = ViewPassPixel(glm::vec4(0.4f, 0.4f, 0.4f, 1.0f), ToneParams(), glm::vec3(1.0f));
    EXPECT_FLOAT_EQ(out.r, 0.4f);
    EXPECT_FLOAT_EQ(out.a, 1.0f);
}

}  // namespace
}  // namespace fluoray
