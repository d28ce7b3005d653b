// Tests of core/colormap.h against the formulas of spec section 3, at hand-picked u.
#include <gtest/gtest.h>

#include "core/colormap.h"

namespace fluoray {
namespace {

void ExpectColor(glm::vec3 c, float r, float g, float b) {
    EXPECT_NEAR(c.r, r, 1e-6f);
    EXPECT_NEAR(c.g, g, 1e-6f);
    EXPECT_NEAR(c.b, b, 1e-6f);
}

TEST(Colormap, RainbowAtQuarters) {
    // u = 0.25: R = 4u − 2 = −1 → 0, G = 4u = 1, B = 2 − 4u = 1: cyan.
    ExpectColor(Colormap(ColormapName::Rainbow, 0.25f, 1.0f), 0, 1, 1);
    // u = 0.5: R = 0, G = 4 − 4u = 2 → 1, B = 0: green.
    ExpectColor(Colormap(ColormapName::Rainbow, 0.5f, 1.0f), 0, 1, 0);
    // u = 0.75: R = 1, G = 4 − 3 = 1, B = −1 → 0: yellow.
    ExpectColor(Colormap(ColormapName::Rainbow, 0.75f, 1.0f), 1, 1, 0);
    // u = 0.125: R = −1.5 → 0, G = 0.5, B = 1.5 → 1.
    ExpectColor(Colormap(ColormapName::Rainbow, 0.125f, 1.0f), 0, 0.5f, 1);
    // Inverse, u = 0.25: R = (−1)(−1) = 1, G = 1, B = (1)(−1) → 0.
    ExpectColor(Colormap(ColormapName::Rainbow, 0.25f, -1.0f), 1, 1, 0);
}

TEST(Colormap, Hot) {
    // u = 0.5: R = 2·0.5 + 0 = 1, G = 4·0.5 − 2 = 0, B = 2 − 3 → 0.
    ExpectColor(Colormap(ColormapName::Hot, 0.5f, 1.0f), 1, 0, 0);
    // u = 0.875: R = 1.75 → 1, G = 1.5 → 1, B = 3.5 − 3 = 0.5.
    ExpectColor(Colormap(ColormapName::Hot, 0.875f, 1.0f), 1, 1, 0.5f);
    // Inverse, u = 0.25: R = −0.5 + 2 = 1.5 → 1, G = −(1 − 2) = 1, B = −1 + 1 = 0.
    ExpectColor(Colormap(ColormapName::Hot, 0.25f, -1.0f), 1, 1, 0);
    // Inverse, u = 0.875: R = −1.75 + 2 = 0.25, G = −1.5 → 0, B = −3.5 + 1 → 0.
    ExpectColor(Colormap(ColormapName::Hot, 0.875f, -1.0f), 0.25f, 0, 0);
}

TEST(Colormap, CoolSwapsRedGreenWhenInverse) {
    ExpectColor(Colormap(ColormapName::Cool, 0.3f, 1.0f), 0.3f, 0.7f, 1);
    ExpectColor(Colormap(ColormapName::Cool, 0.3f, -1.0f), 0.7f, 0.3f, 1);
}

TEST(Colormap, DivergingBothHalvesAndMirror) {
    // u = 0.2: (0.18 + 0.25, 0.16 + 0.3, 0.75 − 0.02) = (0.43, 0.46, 0.73).
    ExpectColor(Colormap(ColormapName::Diverging, 0.2f, 1.0f), 0.43f, 0.46f, 0.73f);
    // u = 0.8: (0.7, 1.4 − 1.12, 1.25 − 0.88) = (0.7, 0.28, 0.37).
    ExpectColor(Colormap(ColormapName::Diverging, 0.8f, 1.0f), 0.7f, 0.28f, 0.37f);
    // Both halves meet at u = 0.5 in grey 0.7.
    ExpectColor(Colormap(ColormapName::Diverging, 0.5f, 1.0f), 0.7f, 0.7f, 0.7f);
    // Inverse mirrors u: 0.8 → 0.2.
    ExpectColor(Colormap(ColormapName::Diverging, 0.8f, -1.0f), 0.43f, 0.46f, 0.73f);
}

TEST(Colormap, Monochrome) {
    ExpectColor(Colormap(ColormapName::Monochrome, 0.3f, 1.0f), 0.3f, 0.3f, 0.3f);
    ExpectColor(Colormap(ColormapName::Monochrome, 0.3f, -1.0f), 0.7f, 0.7f, 0.7f);
}

TEST(Colormap, HeadMapsMixTheChannelColours) {
    const glm::vec3 red(1, 0, 0), blue(0, 0, 1);
    // mix(C2, C1, 0.25) = 0.75·blue + 0.25·red.
    ExpectColor(Colormap(ColormapName::PrimarySecondary, 0.25f, 1.0f, red, blue), 0.25f, 0, 0.75f);
    // mix(white, C, 0.5) with C = (0.2, 0.4, 0.6): (0.6, 0.7, 0.8).
    ExpectColor(Colormap(ColormapName::HighKey, 0.5f, 1.0f, glm::vec3(0.2f, 0.4f, 0.6f)), 0.6f,
                0.7f, 0.8f);
    // mix(C, 0.1C, 0.5) = 0.55C with C = (1, 0.5, 0).
    ExpectColor(Colormap(ColormapName::LowKey, 0.5f, 1.0f, glm::vec3(1, 0.5f, 0)), 0.55f, 0.275f,
                0);
    // mix(black, C, 0.5) = 0.5C.
    ExpectColor(Colormap(ColormapName::IncreasedTransparency, 0.5f, 1.0f, glm::vec3(1, 0.5f, 0)),
                0.5f, 0.25f, 0);
}

TEST(Colormap, ResultsClampedToUnitRange) {
    for (int m = 0; m <= int(ColormapName::IncreasedTransparency); ++m)
        for (float inv : {1.0f, -1.0f})
            for (float u = -0.5f; u <= 1.5f; u += 0.0625f) {
                glm::vec3 c = Colormap(ColormapName(m), u, inv, glm::vec3(2.0f), glm::vec3(-1));
                for (int ch = 0; ch < 3; ++ch) {
                    EXPECT_GE(c[ch], 0.0f);
                    EXPECT_LE(c[ch], 1.0f);
                }
            }
}

TEST(Colormap, ParsesNames) {
    ColormapName n = ColormapName::Rainbow;
    EXPECT_TRUE(ParseColormapName("hot", &n));
    EXPECT_EQ(n, ColormapName::Hot);
    EXPECT_TRUE(ParseColormapName("High_Key", &n));
    EXPECT_EQ(n, ColormapName::HighKey);
    EXPECT_TRUE(ParseColormapName("increased-transparency", &n));
    EXPECT_EQ(n, ColormapName::IncreasedTransparency);
    EXPECT_FALSE(ParseColormapName("jet", &n));
    EXPECT_EQ(n, ColormapName::IncreasedTransparency);  // untouched on failure
    for (int m = 0; m <= int(ColormapName::IncreasedTransparency); ++m) {
        ColormapName back = ColormapName::Rainbow;
        EXPECT_TRUE(ParseColormapName(ColormapNameString(ColormapName(m)), &back));
        EXPECT_EQ(int(back), m);
    }
}

TEST(Colormap, RangeIsClampedLinear) {
    EXPECT_FLOAT_EQ(ColormapRange(5.0f, 0.0f, 10.0f), 0.5f);
    EXPECT_FLOAT_EQ(ColormapRange(3.0f, 2.0f, 6.0f), 0.25f);
    EXPECT_EQ(ColormapRange(-1.0f, 0.0f, 10.0f), 0.0f);
    EXPECT_EQ(ColormapRange(20.0f, 0.0f, 10.0f), 1.0f);
    EXPECT_EQ(ColormapRange(1.0f, 2.0f, 2.0f), 0.0f);  // empty range
}

}  // namespace
}  // namespace fluoray
