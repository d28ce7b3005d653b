// Tests of the tone mapper's pyramid: box-filtered halvings and GL-style bilinear lookup.
#include <gtest/gtest.h>

#include "imagespace/pyramid.h"

namespace fluoray {
namespace {

Image Gray(int w, int h, float (*f)(int, int)) {
    Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.SetPixel(x, y, glm::vec4(glm::vec3(f(x, y)), 1.0f));
    return img;
}

TEST(Pyramid, EvenLevelIsTwoByTwoMean) {
    // Row 0: 0 1 2 3, row 1: 4 5 6 7 → level 1 (2×1): (0+1+4+5)/4 = 2.5, (2+3+6+7)/4 = 4.5.
    Image img = Gray(4, 2, [](int x, int y) { return float(x + 4 * y); });
    auto p = BuildPyramid(img, 2);
    ASSERT_EQ(p.size(), 3u);
    ASSERT_EQ(p[1].width, 2);
    ASSERT_EQ(p[1].height, 1);
    EXPECT_FLOAT_EQ(p[1].rgb[0], 2.5f);
    EXPECT_FLOAT_EQ(p[1].rgb[3], 4.5f);
    // Level 2: width 1, height stays 1: mean of level 1 = 3.5 (= mean of all 8 values).
    ASSERT_EQ(p[2].width, 1);
    ASSERT_EQ(p[2].height, 1);
    EXPECT_FLOAT_EQ(p[2].rgb[1], 3.5f);
}

TEST(Pyramid, OddSizeFoldsLastColumnIntoThreeWideBlock) {
    // 5×1: 1 2 3 4 10 → floor(5/2) = 2 pixels: (1+2)/2 = 1.5 and (3+4+10)/3 = 17/3.
    Image img = Gray(5, 1, [](int x, int) { return x == 4 ? 10.0f : float(x + 1); });
    auto p = BuildPyramid(img, 1);
    ASSERT_EQ(p[1].width, 2);
    EXPECT_FLOAT_EQ(p[1].rgb[0], 1.5f);
    EXPECT_NEAR(p[1].rgb[3], 17.0f / 3.0f, 1e-6f);
}

TEST(Pyramid, ConstantStaysConstantAtOddSizes) {
    Image img = Gray(37, 23, [](int, int) { return 0.3f; });
    auto p = BuildPyramid(img, 5);
    // 37 → 18 → 9 → 4 → 2 → 1 and 23 → 11 → 5 → 2 → 1 → 1.
    EXPECT_EQ(p[5].width, 1);
    EXPECT_EQ(p[5].height, 1);
    EXPECT_EQ(p[3].width, 4);
    EXPECT_EQ(p[3].height, 2);
    for (int k = 1; k <= 5; ++k)
        for (float v : p[k].rgb) EXPECT_NEAR(v, 0.3f, 1e-6f);
}

TEST(Pyramid, TapsFollowGlTextureCoordinates) {
    // W = 8 onto a level of 4: x = 0 → u = 1/16, p = 0.25 − 0.5 = −0.25: both taps clamp
    // to 0, weight 0.75 (irrelevant, same texel).
    LinearTap t = LevelTap(0, 8, 4);
    EXPECT_EQ(t.i0, 0);
    EXPECT_EQ(t.i1, 0);
    EXPECT_FLOAT_EQ(t.f, 0.75f);
    // x = 3 → u = 3.5/8, p = 1.75 − 0.5 = 1.25: texels 1 and 2, weight 0.25.
    t = LevelTap(3, 8, 4);
    EXPECT_EQ(t.i0, 1);
    EXPECT_EQ(t.i1, 2);
    EXPECT_FLOAT_EQ(t.f, 0.25f);
    // x = 7 → p = 3.75 − 0.5 = 3.25: texels 3 and 4 → clamped to 3.
    t = LevelTap(7, 8, 4);
    EXPECT_EQ(t.i0, 3);
    EXPECT_EQ(t.i1, 3);
}

TEST(Pyramid, BilinearSampleByHand) {
    // A 2×2 level 10 20 / 30 40 sampled from a 4×4 image at (1, 2):
    // x: p = (1.5/4)·2 − 0.5 = 0.25; y: p = (2.5/4)·2 − 0.5 = 0.75.
    // left column 10→30 at 0.75 = 25, right 20→40 = 35; 25→35 at 0.25 = 27.5.
    PyramidLevel level;
    level.width = 2;
    level.height = 2;
    level.rgb = {10, 10, 10, 20, 20, 20, 30, 30, 30, 40, 40, 40};
    glm::vec3 c = SampleLevel(level, 1, 2, 4, 4);
    EXPECT_FLOAT_EQ(c.r, 27.5f);
    EXPECT_FLOAT_EQ(c.b, 27.5f);
}

}  // namespace
}  // namespace fluoray
