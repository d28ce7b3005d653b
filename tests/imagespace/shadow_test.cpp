// Tests of the shadow overlay (spec section 5, [C]): the formula at a hand-computed pixel,
// flat and stepped depth, and the fast filter against the literal one.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/parallel.h"
#include "imagespace/shadow.h"

namespace fluoray {
namespace {

// An opaque channel of constant eye depth z over [near, far] = [0, 100], orthographic.
ChannelImage Flat(int w, int h, float z) {
    ChannelImage c(w, h, false);
    for (size_t p = 0; p < c.image.PixelCount(); ++p) {
        c.image.rgba[p * 4 + 3] = 1.0f;
        c.image.rgba[p * 4 + 0] = 0.5f;
        c.image.depth[p] = z;
    }
    c.depthNear = 0.0f;
    c.depthFar = 100.0f;
    c.orthographic = true;
    return c;
}

float At(const std::vector<float> &shade, int w, int x, int y) {
    return shade[size_t(x) + size_t(w) * y];
}

TEST(WindowDepth, OrthographicAndPerspective) {
    EXPECT_EQ(WindowDepth(10.0f, 10.0f, 30.0f, true), 0.0f);
    EXPECT_EQ(WindowDepth(20.0f, 10.0f, 30.0f, true), 0.5f);
    EXPECT_EQ(WindowDepth(30.0f, 10.0f, 30.0f, true), 1.0f);
    EXPECT_EQ(WindowDepth(kInfinity, 10.0f, 30.0f, true), 1.0f);
    // Perspective, n = 1, f = 3: d = 3(z − 1)/(2z); z = 1.5 → 1.5/3 = 0.5; z = 3 → 1.
    EXPECT_FLOAT_EQ(WindowDepth(1.5f, 1.0f, 3.0f, false), 0.5f);
    EXPECT_FLOAT_EQ(WindowDepth(3.0f, 1.0f, 3.0f, false), 1.0f);
    EXPECT_EQ(WindowDepth(1.0f, 1.0f, 3.0f, false), 0.0f);
    EXPECT_EQ(WindowDepth(kInfinity, 1.0f, 3.0f, false), 1.0f);
}

TEST(Shadow, FlatDepthIsUnshaded) {
    ChannelImage c = Flat(40, 30, 42.0f);
    std::vector<float> literal, fast;
    ASSERT_TRUE(ShadowLiteral(literal, c, ShadowParams()));
    ASSERT_TRUE(Shadow(fast, c, ShadowParams()));
    for (float s : literal) EXPECT_EQ(s, 1.0f);
    for (float s : fast) EXPECT_EQ(s, 1.0f);
}

TEST(Shadow, SpikeByHand) {
    // 32×32 at d = 0.5, one pixel (10, 10) at d = 0.6. Central differences give q = 1 at its
    // four neighbours (|∇d|² = 0.01, ×1e6), with ∇̂d = (1,0) at (9,10), (−1,0) at (11,10),
    // (0,1) at (10,9), (0,−1) at (10,11); the spike itself has ∇d = 0. At p = (13, 10),
    // square image so δ̂ = normalize(i, j); zoom 1: density 0.05, w_dist = (i² + j²)^−0.54.
    //  (11,10): i = −2, j = 0: a = (−1,0)·(−1,0) = 1 → w_a = max(0.7 − 1, 0) = 0.
    //  ( 9,10): i = −4, j = 0: a = −1 → w_a = 1; w_dist = 16^−0.54 = 0.223756.
    //  (10, 9): i = −3, j = −1: a = (−3,−1)/√10·(0,1) = −0.316 < −0.3 → 1; 10^−0.54 = 0.288403.
    //  (10,11): i = −3, j = 1: a = (−3,1)/√10·(0,−1) = −0.316 → 1; 0.288403.
    // Σ = 0.05·(0.223756 + 2·0.288403) = 0.0400281; shade = 1 − 0.67·Σ = 0.973181.
    ChannelImage c = Flat(32, 32, 50.0f);
    c.image.depth[10 + 32 * 10] = 60.0f;
    std::vector<float> literal, fast;
    ASSERT_TRUE(ShadowLiteral(literal, c, ShadowParams()));
    ASSERT_TRUE(Shadow(fast, c, ShadowParams()));
    EXPECT_NEAR(At(literal, 32, 13, 10), 0.973181f, 2e-6f);
    EXPECT_NEAR(At(fast, 32, 13, 10), 0.973181f, 2e-6f);
    // By symmetry the mirror pixel (7, 10) gets the same.
    EXPECT_NEAR(At(literal, 32, 7, 10), 0.973181f, 2e-6f);
    // Transparent pixels are never shaded.
    c.image.rgba[13 * 4 + 32 * 10 * 4 + 3] = 0.0f;
    ASSERT_TRUE(Shadow(fast, c, ShadowParams()));
    EXPECT_EQ(At(fast, 32, 13, 10), 1.0f);
}

// Left columns x < 48 near (z = 10), right columns far (z = 20), or the same along y.
ChannelImage Step(bool alongY) {
    ChannelImage c = Flat(96, 80, 10.0f);
    for (int y = 0; y < 80; ++y)
        for (int x = 0; x < 96; ++x)
            if ((alongY ? y : x) >= 48 - (alongY ? 8 : 0))
                c.image.depth[size_t(x) + 96 * y] = 20.0f;
    return c;
}

TEST(Shadow, StepDarkensTheFarSide) {
    // ∇d points from near to far. A far pixel sees the edge along −∇d (a = −1, w_a = 1);
    // a near pixel looking at it has a = +1 (w_a = 0) and gets only the oblique taps with
    // a < 0.7: far darkens strongly, near faintly. The sources are the two columns at the
    // step (47 and 48); the window [−25, 24] reaches x ≤ 48 + 25 on the far side and
    // x ≥ 47 − 24 on the near side.
    for (bool alongY : {false, true}) {
        ChannelImage c = Step(alongY);
        const int edge = alongY ? 40 : 48;  // first far row/column
        std::vector<float> s;
        ASSERT_TRUE(Shadow(s, c, ShadowParams()));
        auto shade = [&](int k) {  // k along the step's normal, the other coordinate mid-image
            return alongY ? At(s, 96, 48, k) : At(s, 96, k, 40);
        };
        for (int k = 1; k <= 20; ++k) {
            const float far = shade(edge + k), near = shade(edge - 1 - k);
            EXPECT_LT(far, 0.95f) << "far side, " << k << " from the edge";
            EXPECT_LT(1.0f - near, 0.5f * (1.0f - far)) << "near side, " << k;
        }
        EXPECT_EQ(shade(edge + 26), 1.0f);      // beyond the window's reach
        EXPECT_EQ(shade(edge - 1 - 25), 1.0f);  // 47 − 25 = 22: no source within 24
    }
}

// Depth images with edges of every kind: background (alpha 0, depth ∞), discs and boxes at
// several depths, a smooth ramp (q > 0 over a whole region, the dense case), noise terraces.
ChannelImage Scene(uint32_t seed, bool orthographic) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    const int w = 96, h = 80;
    ChannelImage c(w, h, false);
    c.depthNear = 5.0f;
    c.depthFar = 60.0f;
    c.orthographic = orthographic;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            size_t p = size_t(x) + size_t(w) * y;
            float z = kInfinity;
            if (x > 50 && y > 10 && y < 70) z = 20.0f + 0.02f * float(x) + 0.01f * float(y);
            for (int k = 0; k < 6; ++k) {
                std::mt19937 r(seed * 100 + k);
                std::uniform_real_distribution<float> v(0.0f, 1.0f);
                float cx = 96 * v(r), cy = 80 * v(r), rad = 4 + 14 * v(r), zk = 8 + 40 * v(r);
                if ((x - cx) * (x - cx) + (y - cy) * (y - cy) < rad * rad) z = std::min(z, zk);
            }
            if (x > 10 && x < 30 && y > 40 && y < 75) z = std::min(z, 30.0f + float((x / 4) % 3));
            c.image.depth[p] = z;
            c.image.rgba[p * 4 + 3] = z < kInfinity ? 0.5f + 0.5f * uni(rng) : 0.0f;
        }
    return c;
}

TEST(Shadow, FastEqualsLiteral) {
    // Six (scene, projection, zoom) cases: every seed, both projections, the three zoom
    // regimes of the density and distance weights (clamped low, middle, clamped high).
    struct Case {
        uint32_t seed;
        bool ortho;
        float zoom;
    };
    const Case cases[] = {{1, true, 1.0f},  {2, false, 0.3f}, {3, true, 2.5f},
                          {1, false, 3.5f}, {2, true, 0.5f},  {3, false, 1.0f}};
    for (const Case &k : cases) {
        ChannelImage c = Scene(k.seed, k.ortho);
        ShadowParams params;
        params.zoom = k.zoom;
        params.darkness = 0.8f;
        std::vector<float> literal, fast;
        ASSERT_TRUE(ShadowLiteral(literal, c, params));
        ASSERT_TRUE(Shadow(fast, c, params));
        ASSERT_EQ(literal.size(), fast.size());
        int shaded = 0;
        for (size_t p = 0; p < fast.size(); ++p) {
            ASSERT_NEAR(fast[p], literal[p], 1e-5f) << "pixel " << p << ", seed " << k.seed;
            shaded += literal[p] < 1.0f;
        }
        EXPECT_GT(shaded, 500);  // the scene really has shadows
    }
}

TEST(Shadow, FastEqualsLiteralOnNoisySurfaces) {
    // What a real DVR render hands over: a rough surface (eye depth noise of a few world
    // units, as the first sample over a threshold jumps between voxels) over part of the
    // frame, background elsewhere. Over the clip range q saturates almost everywhere on
    // the surface (Σ ≥ 1 within the nearest taps) but not at the rim; over a wide range
    // q is small and nearly every covered pixel is a dense source with 0 < Σ < 1 (the
    // full walk). Both must match the literal filter.
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    const int w = 100, h = 70;
    ChannelImage c(w, h, false);
    c.depthNear = 0.0f;
    c.depthFar = 100.0f;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t p = size_t(x) + size_t(w) * y;
            const bool inside = (x - 45) * (x - 45) + (y - 35) * (y - 35) < 30 * 30 || x > 85;
            c.image.depth[p] = inside ? 40.0f + 0.1f * float(x) + 3.0f * uni(rng) : kInfinity;
            c.image.rgba[p * 4 + 3] = inside || uni(rng) < 0.5f ? 0.8f : 0.0f;
        }
    for (float range : {0.0f, 3000.0f}) {
        ShadowParams params;
        params.depthRange = range;
        params.darkness = 1.0f;
        std::vector<float> literal, fast;
        ASSERT_TRUE(ShadowLiteral(literal, c, params));
        ASSERT_TRUE(Shadow(fast, c, params));
        int partial = 0, full = 0;
        for (size_t p = 0; p < fast.size(); ++p) {
            ASSERT_NEAR(fast[p], literal[p], 1e-5f) << "pixel " << p << ", range " << range;
            partial += literal[p] > 0.01f && literal[p] < 0.999f;
            full += literal[p] == 0.01f;
        }
        // Many pixels with 0 < Σ < 1 (the rim; over the wide range nearly all covered
        // ones), and over the clip range many with Σ ≥ 1.
        EXPECT_GT(partial, range == 0.0f ? 300 : 3000) << range;
        if (range == 0.0f) {
            EXPECT_GT(full, 1000);
        }
    }
}

TEST(Shadow, DepthRangeRescalesWindowDepth) {
    // A ramp z = x/4 (eye depth, world units) at near 0: with the image's range [0, 100],
    // central differences give |∇d| = 0.5/100 = 0.005, q = 25e-6·1e6 = 25 → 1 (saturated);
    // with depthRange 1000, |∇d| = 0.0005 and q = 0.25. The second must equal the first
    // with z scaled by 1/10 (d is the same), and be lighter (smaller q, same directions).
    const int w = 40, h = 30;
    ChannelImage ramp = Flat(w, h, 0.0f), scaled = Flat(w, h, 0.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            ramp.image.depth[size_t(x) + size_t(w) * y] = float(x) / 4.0f;
            scaled.image.depth[size_t(x) + size_t(w) * y] = float(x) / 40.0f;
        }
    ShadowParams wide;
    wide.depthRange = 1000.0f;
    std::vector<float> tight, rescaled, reference, literal;
    ASSERT_TRUE(Shadow(tight, ramp, ShadowParams()));
    ASSERT_TRUE(Shadow(rescaled, ramp, wide));
    ASSERT_TRUE(Shadow(reference, scaled, ShadowParams()));
    ASSERT_TRUE(ShadowLiteral(literal, ramp, wide));
    const int x = 20, y = 15;
    for (size_t p = 0; p < rescaled.size(); ++p) {
        EXPECT_NEAR(rescaled[p], reference[p], 1e-5f);
        EXPECT_NEAR(rescaled[p], literal[p], 1e-5f);
    }
    EXPECT_GT(At(rescaled, w, x, y), At(tight, w, x, y) + 0.01f);
}

TEST(Shadow, SurfaceDepthTakesPrecedence) {
    ChannelImage c = Scene(4, true);
    std::vector<float> a, b;
    ASSERT_TRUE(Shadow(a, c, ShadowParams()));
    c.surfaceDepth = c.image.depth;
    for (float &z : c.image.depth) z = 1.0f;  // flat: would give no shadow
    ASSERT_TRUE(Shadow(b, c, ShadowParams()));
    EXPECT_EQ(a, b);
    c.surfaceDepth.resize(3);
    EXPECT_FALSE(Shadow(b, c, ShadowParams()));
}

TEST(Shadow, ThreadCountIndependent) {
    ChannelImage c = Scene(5, false);
    std::vector<float> one, two;
    SetThreadCount(1);
    ASSERT_TRUE(Shadow(one, c, ShadowParams()));
    Image o1 = ShadowOverlay(c, ShadowParams());
    SetThreadCount(2);
    ASSERT_TRUE(Shadow(two, c, ShadowParams()));
    Image o2 = ShadowOverlay(c, ShadowParams());
    SetThreadCount(0);
    EXPECT_EQ(one, two);
    EXPECT_EQ(o1.rgba, o2.rgba);
}

TEST(Shadow, OverlayMultipliesColourOnly) {
    ChannelImage c = Scene(6, true);
    std::vector<float> s;
    ASSERT_TRUE(Shadow(s, c, ShadowParams()));
    Image out = ShadowOverlay(c, ShadowParams());
    for (size_t p = 0; p < s.size(); ++p) {
        EXPECT_EQ(out.rgba[p * 4 + 0], c.image.rgba[p * 4 + 0] * s[p]);
        EXPECT_EQ(out.rgba[p * 4 + 3], c.image.rgba[p * 4 + 3]);
    }
}

}  // namespace
}  // namespace fluoray
