// Tests of the colour-mapped MIP pass (spec section 3) and the MIP shading overlay
// (spec section 5, last paragraph).
#include <gtest/gtest.h>

#include <cmath>

#include <cstring>

#include <random>

#include "core/error.h"
#include "core/parallel.h"
#include "imagespace/colormap_mip.h"
#include "imagespace/shading_overlay.h"

namespace fluoray {
namespace {

TEST(ColormapMip, PixelsByHand) {
    // maxValue t and attribute u of four pixels; rainbow, inv = +1, p = 1.
    ChannelImage src(4, 1, true);
    src.maxValue = {0.0f, 0.5f, 1.0f, 0.25f};
    src.attribute = {0.3f, 0.25f, 0.75f, 0.5f};
    Image out;
    ASSERT_TRUE(ColormapMip(out, src, ColormapMipParams()));
    // No sample: transparent black.
    EXPECT_EQ(out.Pixel(0, 0), glm::vec4(0.0f));
    // u = 0.25 → cyan (0, 1, 1), alpha = t = 0.5 → premultiplied (0, 0.5, 0.5, 0.5).
    EXPECT_EQ(out.Pixel(1, 0), glm::vec4(0.0f, 0.5f, 0.5f, 0.5f));
    // u = 0.75 → yellow, opaque.
    EXPECT_EQ(out.Pixel(2, 0), glm::vec4(1.0f, 1.0f, 0.0f, 1.0f));
    // u = 0.5 → green, alpha 0.25.
    EXPECT_EQ(out.Pixel(3, 0), glm::vec4(0.0f, 0.25f, 0.0f, 0.25f));
}

TEST(ColormapMip, HueIsExactlyTheMapColourOfTheBrightestSample) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    ChannelImage src(64, 32, true);
    for (size_t i = 0; i < src.maxValue.size(); ++i) {
        src.maxValue[i] = 0.05f + 0.95f * uni(rng);
        src.attribute[i] = uni(rng);
    }
    for (ColormapName map : {ColormapName::Rainbow, ColormapName::Hot, ColormapName::Diverging}) {
        ColormapMipParams params;
        params.colormap = map;
        params.alphaPower = 2.0f;
        Image out;
        ASSERT_TRUE(ColormapMip(out, src, params));
        for (size_t i = 0; i < src.maxValue.size(); ++i) {
            glm::vec4 c = out.Pixel(int(i % 64), int(i / 64));
            const float t = src.maxValue[i];
            EXPECT_FLOAT_EQ(c.a, t * t);  // alpha = t^p
            glm::vec3 expected = Colormap(map, src.attribute[i], 1.0f);
            for (int ch = 0; ch < 3; ++ch)
                EXPECT_NEAR(c[ch] / c.a, expected[ch], 1e-6f);  // un-premultiplied colour
        }
    }
}

TEST(ColormapMip, RangeAppliesToAttribute) {
    // u = 3 in range [2, 6] → 0.25 → cyan.
    ChannelImage src(1, 1, true);
    src.maxValue = {1.0f};
    src.attribute = {3.0f};
    ColormapMipParams params;
    params.low = 2.0f;
    params.high = 6.0f;
    EXPECT_EQ(ColormapMip(src, params).Pixel(0, 0), glm::vec4(0, 1, 1, 1));
}

TEST(ColormapMip, ImageEqualsPixelFunctionBitwise) {
    // The row loops (one per map, branch-free) against ColormapMipPixel, for every map,
    // both directions, a range, alpha power 1 and 2, and maxValue ≤ 0, NaN and > 1.
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> uni(-0.3f, 1.3f);
    ChannelImage c(29, 7, true);
    for (size_t p = 0; p < c.image.PixelCount(); ++p) {
        c.maxValue[p] = p % 17 == 3 ? NAN : uni(rng);
        c.attribute[p] = uni(rng);
        c.image.depth[p] = float(p);
    }
    for (int m = 0; m <= int(ColormapName::IncreasedTransparency); ++m)
        for (float inverse : {1.0f, -1.0f})
            for (float power : {1.0f, 2.0f}) {
                ColormapMipParams params;
                params.colormap = ColormapName(m);
                params.inverse = inverse;
                params.color1 = glm::vec3(0.9f, 0.4f, 0.2f);
                params.color2 = glm::vec3(0.1f, 0.3f, 0.8f);
                params.low = 0.1f;
                params.high = 0.9f;
                params.alphaPower = power;
                Image out;
                ASSERT_TRUE(ColormapMip(out, c, params));
                for (int y = 0; y < c.image.height; ++y)
                    for (int x = 0; x < c.image.width; ++x) {
                        const size_t i = c.image.Index(x, y);
                        const glm::vec4 want =
                            ColormapMipPixel(c.maxValue[i], c.attribute[i], params);
                        const glm::vec4 got = out.Pixel(x, y);
                        for (int ch = 0; ch < 4; ++ch)
                            ASSERT_EQ(std::memcmp(&want[ch], &got[ch], sizeof(float)), 0)
                                << "map " << m << " inv " << inverse << " p " << power << " at "
                                << x << "," << y;
                        ASSERT_EQ(out.depth[i], c.image.depth[i]);
                    }
            }
}

TEST(ColormapMip, RequiresMipData) {
    ChannelImage src(4, 4, false);
    Image out;
    EXPECT_FALSE(ColormapMip(out, src, ColormapMipParams()));
    EXPECT_THROW(ColormapMip(src, ColormapMipParams()), Error);
}

TEST(ShadingOverlay, FormulaByHand) {
    // overlay = 0.3 + (1 − 0.6) = 0.7: (0.4, 0.2, 0.1)·0.7 = (0.28, 0.14, 0.07); alpha stays.
    glm::vec4 c =
        ShadingOverlayPixel(glm::vec4(0.4f, 0.2f, 0.1f, 0.5f), glm::vec4(0.3f, 0.3f, 0.3f, 0.6f));
    EXPECT_FLOAT_EQ(c.r, 0.28f);
    EXPECT_FLOAT_EQ(c.g, 0.14f);
    EXPECT_FLOAT_EQ(c.b, 0.07f);
    EXPECT_EQ(c.a, 0.5f);
    // Hue unchanged: the ratios of the components are the MIP's.
    EXPECT_FLOAT_EQ(c.r / c.g, 2.0f);
}

TEST(ShadingOverlay, TransparentShadedRenderChangesNothing) {
    Image mip(8, 8), shaded(8, 8);
    for (size_t i = 0; i < mip.rgba.size(); ++i) mip.rgba[i] = 0.1f + 0.01f * float(i % 50);
    Image out;
    ASSERT_TRUE(ShadingOverlay(out, mip, shaded));  // shaded is all zero: overlay 1
    EXPECT_EQ(out.rgba, mip.rgba);
    Image small(4, 8);
    EXPECT_FALSE(ShadingOverlay(out, mip, small));
}

TEST(ShadingOverlay, ThreadCountIndependent) {
    Image mip(200, 150), shaded(200, 150);
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    for (float &v : mip.rgba) v = uni(rng);
    for (float &v : shaded.rgba) v = uni(rng);
    SetThreadCount(1);
    Image a = ShadingOverlay(mip, shaded);
    SetThreadCount(2);
    Image b = ShadingOverlay(mip, shaded);
    SetThreadCount(0);
    EXPECT_EQ(a.rgba, b.rgba);
}

}  // namespace
}  // namespace fluoray
