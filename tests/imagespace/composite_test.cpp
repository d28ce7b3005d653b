// Tests of the compositing operators: invariants that hold for any input.
#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "core/parallel.h"
#include "imagespace/composite.h"

namespace fluoray {
namespace {

Image RandomPremultiplied(int w, int h, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    Image img(w, h);
    for (size_t p = 0; p < img.PixelCount(); ++p) {
        float a = uni(rng);
        for (int ch = 0; ch < 3; ++ch) img.rgba[p * 4 + ch] = a * uni(rng);
        img.rgba[p * 4 + 3] = a;
        img.depth[p] = uni(rng) < 0.2f ? kInfinity : 100.0f * uni(rng);
    }
    return img;
}

TEST(Composite, AddIsTheSumAndNearestDepth) {
    Image a = RandomPremultiplied(31, 17, 1), b = RandomPremultiplied(31, 17, 2);
    Image s = Add(a, b);
    for (size_t i = 0; i < a.rgba.size(); ++i) EXPECT_EQ(s.rgba[i], a.rgba[i] + b.rgba[i]);
    for (size_t p = 0; p < a.depth.size(); ++p)
        EXPECT_EQ(s.depth[p], std::min(a.depth[p], b.depth[p]));
    // Unclamped: two bright images add beyond 1.
    Image one(2, 2);
    for (float &v : one.rgba) v = 0.8f;
    EXPECT_FLOAT_EQ(Add(one, one).rgba[0], 1.6f);
}

TEST(Composite, OverTransparentFrontIsIdentity) {
    Image back = RandomPremultiplied(23, 19, 3);
    Image front(23, 19);  // all zero, depth +inf
    Image out = Over(front, back);
    EXPECT_EQ(out.rgba, back.rgba);
    EXPECT_EQ(out.depth, back.depth);
}

TEST(Composite, OverOpaqueFrontIsFront) {
    Image back = RandomPremultiplied(23, 19, 4), front = RandomPremultiplied(23, 19, 5);
    for (size_t p = 0; p < front.PixelCount(); ++p) front.rgba[p * 4 + 3] = 1.0f;
    Image out = Over(front, back);
    EXPECT_EQ(out.rgba, front.rgba);
}

TEST(Composite, OverByHand) {
    // front (0.2, 0, 0, 0.5) over back (0, 0.6, 0, 0.8): (0.2, 0.3, 0, 0.9).
    glm::vec4 c = OverPixel(glm::vec4(0.2f, 0, 0, 0.5f), glm::vec4(0, 0.6f, 0, 0.8f));
    EXPECT_FLOAT_EQ(c.r, 0.2f);
    EXPECT_FLOAT_EQ(c.g, 0.3f);
    EXPECT_FLOAT_EQ(c.a, 0.9f);
}

TEST(Composite, InPlaceAndMismatch) {
    Image a = RandomPremultiplied(9, 7, 8), b = RandomPremultiplied(9, 7, 9);
    Image expected = Over(a, b);
    Image back = b;
    ASSERT_TRUE(Over(back, a, back));  // dst is the back operand
    EXPECT_EQ(back.rgba, expected.rgba);
    Image small(3, 3), out;
    EXPECT_FALSE(Add(out, a, small));
    EXPECT_THROW(Add(a, small), Error);
}

TEST(Composite, ThreadCountIndependent) {
    Image a = RandomPremultiplied(257, 130, 10), b = RandomPremultiplied(257, 130, 11);
    SetThreadCount(1);
    Image o1 = Over(a, b), s1 = Add(a, b);
    SetThreadCount(2);
    Image o2 = Over(a, b), s2 = Add(a, b);
    SetThreadCount(0);
    EXPECT_EQ(o1.rgba, o2.rgba);
    EXPECT_EQ(s1.rgba, s2.rgba);
}

}  // namespace
}  // namespace fluoray
