// The transfer function (spec section 1) at chosen points, against values computed by
// hand from the spec's formulas (the arithmetic is in the comments).
#include <cmath>

#include <gtest/gtest.h>

#include "raymarch/transfer_function_eval.h"

using namespace fluoray;

namespace {
Volume U8Volume() {
    Volume v({2, 2, 2}, VoxelType::U8);
    v.ComputeRange();
    return v;
}
}  // namespace

TEST(TransferFunction, ShippedDefaultsAtMidGrey) {
    // u8 value 128: x = 128/255 = 0.501961, s = 1, so v = 0.501961.
    // γ3 = 0.7 → e = 1/0.7 = 1.428571; e > 1 → u = 0.9999, ε = 0.
    // t = 0.501961^1.428571 = exp(1.428571·ln 0.501961) = exp(−0.984616) = 0.373582.
    // Sample rate 2 → k = 1/2: α_s = 1 − (1 − 0.373582)^0.5 = 1 − 0.791466 = 0.208534.
    // p = 1 ≤ 1.1: rgb = C·α_s·t = 0.077905; times A = 0.7: 0.054533; alpha 0.7·α_s = 0.145974.
    Volume vol = U8Volume();
    TransferFunction tf;  // shipped defaults
    TransferFunctionConstants c = CommitTransferFunction(tf, vol, 1.0f / tf.sampleRate);
    float v, t;
    ASSERT_TRUE(EvaluateIntensity(c, 128.0f / 255.0f, 0.0f, &v, &t));
    EXPECT_NEAR(v, 0.501961f, 1e-6);
    EXPECT_NEAR(t, 0.373582f, 1e-5);
    glm::vec4 col = SampleColor(c, t);
    EXPECT_NEAR(col.r, 0.054533f, 1e-5);
    EXPECT_NEAR(col.g, 0.054533f, 1e-5);
    EXPECT_NEAR(col.a, 0.145974f, 1e-5);
}

TEST(TransferFunction, ThresholdsReject) {
    Volume vol = U8Volume();
    TransferFunction tf;
    tf.low = 0.6f;
    TransferFunctionConstants c = CommitTransferFunction(tf, vol, 1.0f);
    float v, t;
    EXPECT_FALSE(EvaluateIntensity(c, 0.5f, 0.0f, &v, &t));  // 0.5 < lo
    EXPECT_TRUE(EvaluateIntensity(c, 0.7f, 0.0f, &v, &t));
    tf.low = 0.0f;
    tf.high = 0.4f;
    c = CommitTransferFunction(tf, vol, 1.0f);
    EXPECT_FALSE(EvaluateIntensity(c, 0.5f, 0.0f, &v, &t));  // hi < 1 and v > hi
    EXPECT_TRUE(EvaluateIntensity(c, 0.3f, 0.0f, &v, &t));
}

TEST(TransferFunction, OffsetGammaAndSixteenBitScale) {
    // u16 with max 4095: s = 65535/4095 = 16.003663. Raw 1000: x = 1000/65535, so
    // v = s·x = 1000/4095 = 0.244200. Offset m = 0.5 → v/m = 0.488400. γ3 = 2 → e = 0.5
    // (< 1: ε = 0.5e-5, u = 1): t = sqrt(0.488400) = 0.698856.
    Volume vol({2, 2, 2}, VoxelType::U16);
    vol.headerMax = 4095.0f;
    TransferFunction tf;
    tf.gamma3d = 2.0f;
    tf.offset = 0.5f;
    TransferFunctionConstants c = CommitTransferFunction(tf, vol, 1.0f);
    float v, t;
    ASSERT_TRUE(EvaluateIntensity(c, 1000.0f / 65535.0f, 0.0f, &v, &t));
    EXPECT_NEAR(v, 0.244200f, 1e-6);
    EXPECT_NEAR(t, 0.698856f, 1e-5);
    // With k = 1 and A = 1: α_s = t, colour = t² (p = 1: colour carries t).
    tf.alpha = 1.0f;
    c = CommitTransferFunction(tf, vol, 1.0f);
    glm::vec4 col = SampleColor(c, t);
    EXPECT_NEAR(col.a, 0.698856f, 1e-5);
    EXPECT_NEAR(col.r, 0.698856f * 0.698856f, 1e-5);
}

TEST(TransferFunction, TransparentUsesAlphaPowerTwo) {
    // p = 2 ("transparent"): α_s = t², colour C·α_s (not times t since p > 1.1).
    Volume vol = U8Volume();
    TransferFunction tf;
    tf.gamma3d = 1.0f;
    tf.alpha = 1.0f;
    tf.transparent = true;
    TransferFunctionConstants c = CommitTransferFunction(tf, vol, 1.0f);
    float v, t;
    ASSERT_TRUE(EvaluateIntensity(c, 0.5f, 0.0f, &v, &t));
    EXPECT_NEAR(t, 0.5f, 1e-6);
    glm::vec4 col = SampleColor(c, t);
    EXPECT_NEAR(col.a, 0.25f, 1e-6);
    EXPECT_NEAR(col.r, 0.25f, 1e-6);
}

TEST(TransferFunction, BoundaryModulatesByGradient) {
    // b = 0.2: v ← v·clamp(g/b, 0, 1 + 10b) = v·clamp(g/0.2, 0, 3).
    Volume vol = U8Volume();
    TransferFunction tf;
    tf.gamma3d = 1.0f;
    tf.boundary = 0.2f;
    tf.offset = 4.0f;  // keep t below the clamp at 1
    TransferFunctionConstants c = CommitTransferFunction(tf, vol, 1.0f);
    float v, t;
    ASSERT_TRUE(EvaluateIntensity(c, 0.5f, 0.1f, &v, &t));
    EXPECT_NEAR(t, 0.5f * 0.5f / 4.0f, 1e-6);  // g/b = 0.5
    ASSERT_TRUE(EvaluateIntensity(c, 0.5f, 5.0f, &v, &t));
    EXPECT_NEAR(t, 0.5f * 3.0f / 4.0f, 1e-6);  // clamped at 1 + 10b = 3
}

TEST(TransferFunction, InvertAndLuminance) {
    // Inverted: v = 1 − |s|·x. Luminance 0.5 on colour (1, 0.5, 0): V = 1 → (0.5, 0.25, 0).
    Volume vol = U8Volume();
    TransferFunction tf;
    tf.invert = true;
    tf.gamma3d = 1.0f;
    tf.alpha = 1.0f;
    tf.color = {1.0f, 0.5f, 0.0f};
    tf.luminance = 0.5f;
    TransferFunctionConstants c = CommitTransferFunction(tf, vol, 1.0f);
    float v, t;
    ASSERT_TRUE(EvaluateIntensity(c, 0.25f, 0.0f, &v, &t));
    EXPECT_NEAR(v, 0.75f, 1e-6);
    glm::vec4 col = SampleColor(c, t);  // α_s = 0.75, rgb = C'·0.75·0.75
    EXPECT_NEAR(col.r, 0.5f * 0.5625f, 1e-6);
    EXPECT_NEAR(col.g, 0.25f * 0.5625f, 1e-6);
    EXPECT_NEAR(col.b, 0.0f, 1e-7);
}
