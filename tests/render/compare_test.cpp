// Image comparison metrics (render/compare.h) on images whose figures are known by hand.
#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"
#include "render/compare.h"

using namespace fluoray;

namespace {

Image Constant(int w, int h, float v8) {
    Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.SetPixel(x, y, glm::vec4(glm::vec3(v8 / 255.0f), 1.0f));
    return img;
}

// A deterministic pattern with structure at several scales, 8-bit exact.
Image Pattern(int w, int h, int shift = 0) {
    Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int xs = x + shift;
            float v = float((xs * 7 + y * 13 + (xs / 5) * (y / 3) * 11) % 256);
            img.SetPixel(x, y, glm::vec4(v / 255.0f, (255.0f - v) / 255.0f, 0.5f * v / 255.0f, 1));
        }
    return img;
}

}  // namespace

TEST(Compare, IdenticalImagesArePerfect) {
    Image a = Pattern(40, 30);
    Comparison c = CompareImages(a, a);
    EXPECT_DOUBLE_EQ(c.whole.ssim, 1.0);
    EXPECT_DOUBLE_EQ(c.whole.ssimRgb, 1.0);
    EXPECT_TRUE(std::isinf(c.whole.psnr));
    EXPECT_EQ(c.whole.nrmse, 0.0);
    EXPECT_EQ(c.whole.p99, 0.0);
}

TEST(Compare, ConstantOffsetHasKnownFigures) {
    // Reference 100, render 110 on every component: MSE 100, PSNR 10·log10(255²/100),
    // NRMSE 10/100, every difference 10. SSIM of flat images is the luminance term alone:
    // (2·100·110 + C1)/(100² + 110² + C1) with C1 = 2.55².
    Image ref = Constant(32, 24, 100.0f), img = Constant(32, 24, 110.0f);
    ImageMetrics m = CompareRegion(img, ref);
    EXPECT_NEAR(m.psnr, 28.1308, 1e-4);
    EXPECT_NEAR(m.nrmse, 0.1, 1e-12);
    EXPECT_EQ(m.p99, 10.0);
    const double c1 = 2.55 * 2.55;
    double expected = (2.0 * 100 * 110 + c1) / (100.0 * 100 + 110.0 * 110 + c1);
    EXPECT_NEAR(m.ssim, expected, 1e-6);
    EXPECT_NEAR(m.ssimRgb, expected, 1e-6);
}

TEST(Compare, SsimFallsWithDistortionAndIsSymmetric) {
    Image a = Pattern(48, 48), b = Pattern(48, 48, 1);
    double ab = CompareRegion(a, b).ssim, ba = CompareRegion(b, a).ssim;
    EXPECT_NEAR(ab, ba, 1e-12);
    EXPECT_LT(ab, 1.0);
    EXPECT_GT(ab, -1.0);
    // Quantisation: values are compared as an 8-bit PNG stores them.
    Image q = a;
    for (float &v : q.rgba) v += 0.4f / 255.0f;
    EXPECT_DOUBLE_EQ(CompareRegion(q, a).ssim, 1.0);
}

TEST(Compare, P99IsTheNearestRankPercentile) {
    // 100 pixels × 3 components = 300 differences; 3 pixels (9 values, 3%) differ by 50,
    // so the 297th smallest (99%) is 50 and the percentile is 50; with 1 pixel (1%) it is 0.
    Image ref = Constant(10, 10, 0.0f), img = ref;
    img.SetPixel(0, 0, glm::vec4(glm::vec3(50.0f / 255.0f), 1));
    EXPECT_EQ(CompareRegion(img, ref).p99, 0.0);
    img.SetPixel(1, 0, glm::vec4(glm::vec3(50.0f / 255.0f), 1));
    img.SetPixel(2, 0, glm::vec4(glm::vec3(50.0f / 255.0f), 1));
    EXPECT_EQ(CompareRegion(img, ref).p99, 50.0);
}

TEST(Compare, LitRegionIsThePaddedBoundingBoxOfEitherImage) {
    Image a = Constant(100, 80, 0.0f), b = a;
    a.SetPixel(50, 40, glm::vec4(5.0f / 255.0f, 5.0f / 255.0f, 5.0f / 255.0f, 1));
    b.SetPixel(60, 45, glm::vec4(1.0f, 0.0f, 0.0f, 1));  // luma 0.299·255 = 76
    b.SetPixel(10, 10, glm::vec4(3.0f / 255.0f, 3.0f / 255.0f, 3.0f / 255.0f, 1));  // below 4
    ROI r = LitRegion(a, b);
    EXPECT_EQ(r.x0, 42);
    EXPECT_EQ(r.x1, 69);
    EXPECT_EQ(r.y0, 32);
    EXPECT_EQ(r.y1, 54);
    // Clipped at the edges.
    a.SetPixel(2, 79, glm::vec4(1.0f));
    r = LitRegion(a, b);
    EXPECT_EQ(r.x0, 0);
    EXPECT_EQ(r.y1, 80);
    // Nothing lit: the empty ROI, and the lit figures are the whole-image ones.
    Image black = Constant(20, 20, 0.0f);
    EXPECT_TRUE(LitRegion(black, black).All());
    Comparison c = CompareImages(black, black);
    EXPECT_TRUE(c.litRegion.All());
    EXPECT_EQ(c.lit.nrmse, 0.0);
}

TEST(Compare, SmallRegionsUseOneCroppedWindow) {
    // 5 × 5 flat regions: the single-window formula, same as the flat case above.
    Image ref = Constant(5, 5, 100.0f), img = Constant(5, 5, 110.0f);
    const double c1 = 2.55 * 2.55;
    EXPECT_NEAR(CompareRegion(img, ref).ssim, (22000 + c1) / (22100 + c1), 1e-6);
}

TEST(Compare, DifferenceImageShowsWhichIsBrighter) {
    Image ref = Constant(4, 4, 100.0f), img = ref;
    img.SetPixel(1, 1, glm::vec4(glm::vec3(110.0f / 255.0f), 1));
    img.SetPixel(2, 2, glm::vec4(glm::vec3(95.0f / 255.0f), 1));
    Image d = DifferenceImage(img, ref, 4.0f);
    EXPECT_NEAR(d.Pixel(1, 1).r, 40.0f / 255.0f, 1e-5f);
    EXPECT_EQ(d.Pixel(1, 1).g, 0.0f);
    EXPECT_NEAR(d.Pixel(2, 2).g, 20.0f / 255.0f, 1e-5f);
    EXPECT_EQ(d.Pixel(2, 2).r, 0.0f);
    EXPECT_NEAR(d.Pixel(0, 0).b, 0.25f * 100.0f / 255.0f, 1e-5f);
}

TEST(Compare, DifferentSizesAreAnError) {
    EXPECT_THROW(CompareImages(Constant(4, 4, 0), Constant(4, 5, 0)), Error);
}
