// FluoRender compatibility in the march (MarchSettings' fog range and gradient step, set
// for .vrp projects by render/scene_renderer.cpp): hand-worked single-sample cases, and
// the spec path unchanged when the settings are left at their defaults.
#include <cmath>

#include <gtest/gtest.h>

#include "fluorender/blend_buffer.h"
#include "imagespace/shadow.h"
#include "raymarch/integrator.h"
#include "raymarch/ray_setup.h"

using namespace fluoray;

namespace {

// One bright voxel of unit size; an orthographic camera 10 in front of it looking along +z.
Camera AlongZ() {
    Camera c;
    c.projection = Projection::Orthographic;
    c.position = {0.5, 0.5, -10.0};
    c.right = {1, 0, 0}, c.down = {0, 1, 0}, c.forward = {0, 0, 1};
    return c;
}

Ray CentreRay() {
    Ray r;
    r.o = glm::vec3(0.5f, 0.5f, -10.0f);
    r.d = glm::vec3(0.0f, 0.0f, 1.0f);
    return r;
}

}  // namespace

TEST(FluoRenderCompat, FogFoldsAboutFluoRendersEye) {
    Volume vol({1, 1, 1}, VoxelType::U8);
    vol.SetValue(0, 0, 0, 255.0f);
    TransferFunction tf;
    tf.sampleRate = 1.0f;  // one sample, at the voxel centre, eye depth 10.5
    MarchSettings plain;
    PixelResult clear = IntegrateRay(CentreRay(), CommitMarch(vol, tf, plain, AlongZ()));
    ASSERT_GT(clear.rgba.r, 0.0f);

    // FluoRender's eye 2 behind the sample (depth 12.5): |10.5 − 12.5| = 2 is halfway
    // from 1 to 3, f = 1 − exp(−1.25²) = 0.7904, and intensity 0.5 keeps 1 − 0.3952.
    MarchSettings fr = plain;
    fr.fog = 0.5f;
    fr.fogEye = 12.5f, fr.fogStart = 1.0f, fr.fogEnd = 3.0f;
    MarchContext ctx = CommitMarch(vol, tf, fr, AlongZ());
    EXPECT_TRUE(ctx.fogFold);
    PixelResult fogged = IntegrateRay(CentreRay(), ctx);
    double keep = 1.0 - 0.5 * (1.0 - std::exp(-1.5625));
    EXPECT_NEAR(fogged.rgba.r / clear.rgba.r, keep, 1e-5);
    EXPECT_NEAR(keep, 0.6048, 1e-4);
    EXPECT_EQ(fogged.rgba.a, clear.rgba.a);  // fog dims colour only

    // The same distance in front of the eye fogs the same.
    fr.fogEye = 8.5f;
    EXPECT_NEAR(IntegrateRay(CentreRay(), CommitMarch(vol, tf, fr, AlongZ())).rgba.r, fogged.rgba.r,
                1e-6);

    // Left at their defaults the spec's range holds: the clip box's depths, 10 to 11.
    MarchSettings spec = plain;
    spec.fog = 0.5f;
    MarchContext sc = CommitMarch(vol, tf, spec, AlongZ());
    EXPECT_FALSE(sc.fogFold);
    EXPECT_FLOAT_EQ(sc.fogStart, 10.0f);
    EXPECT_FLOAT_EQ(sc.fogEnd, 11.0f);
    // Halfway: f = 1 − exp(−1.25²) as above.
    EXPECT_NEAR(IntegrateRay(CentreRay(), sc).rgba.r / clear.rgba.r, keep, 1e-5);
}

TEST(FluoRenderCompat, GradientStepsMinOfOneAndNzOverNxInZ) {
    // Values 10·z: the central difference over ±h in z is −20h.
    Volume vol({20, 3, 4}, VoxelType::U8);
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 20; ++x) vol.SetValue(x, y, z, 10.0f * float(z));
    TransferFunction tf;
    tf.shading = true;
    MarchSettings ms;
    MarchContext spec = CommitMarch(vol, tf, ms, AlongZ());
    EXPECT_EQ(spec.gradientStepZ, 1.0f);
    ms.fluorenderGradient = true;
    MarchContext fr = CommitMarch(vol, tf, ms, AlongZ());
    EXPECT_FLOAT_EQ(fr.gradientStepZ, 0.2f);  // min(1/20, 1/4) texture units = 4/20 voxels
    VoxelGrid<uint8_t> grid(vol);
    glm::vec3 p(5.0f, 1.0f, 1.5f);
    EXPECT_NEAR(CentralDifference(grid, p, Interpolation::Linear, spec.gradientStepZ).z, -20.0f,
                1e-4);
    EXPECT_NEAR(CentralDifference(grid, p, Interpolation::Linear, fr.gradientStepZ).z, -4.0f, 1e-4);
    // A volume deeper than wide keeps the one-voxel step.
    Volume deep({4, 3, 20}, VoxelType::U8);
    EXPECT_EQ(CommitMarch(deep, tf, ms, AlongZ()).gradientStepZ, 1.0f);
}

TEST(FluoRenderCompat, StepScaleSamplesDenserWithTheSameOpacityExponent) {
    // Eight uniform voxels along the ray, r = 1: eight samples of opacity a each, so the
    // transmittance is (1 − a)^8. FluoRender's denser slices (stepScale 2) keep the
    // exponent 1/r, so sixteen samples of the same a: the transmittance squares.
    Volume vol({1, 1, 8}, VoxelType::U8);
    for (int z = 0; z < 8; ++z) vol.SetValue(0, 0, z, 100.0f);
    TransferFunction tf;
    tf.sampleRate = 1.0f;
    tf.alpha = 0.05f;
    MarchSettings ms;
    MarchContext one = CommitMarch(vol, tf, ms, AlongZ());
    ms.stepScale = 2.0f;
    MarchContext two = CommitMarch(vol, tf, ms, AlongZ());
    EXPECT_FLOAT_EQ(one.stepIndex, 1.0f);
    EXPECT_FLOAT_EQ(two.stepIndex, 0.5f);
    EXPECT_EQ(two.tf.k, one.tf.k);  // the opacity correction is r's, not the step's
    const double t1 = 1.0 - IntegrateRay(CentreRay(), one).rgba.a;
    const double t2 = 1.0 - IntegrateRay(CentreRay(), two).rgba.a;
    ASSERT_GT(t1, 0.1);
    ASSERT_LT(t1, 0.99);
    EXPECT_NEAR(t2, t1 * t1, 1e-5);
}

TEST(FluoRenderCompat, SlicePlanesPlaceTheSamples) {
    // A 1×1×8 column of unit voxels, planes z = 7.9 − k·0.3/r (far corner 7.9, spacing 0.3
    // at r = 1) and r = 1.5: the planes are 0.2 apart. The ray along +z from z = −10 enters
    // the box at z = 0 and leaves at 8, so its samples are the planes 0.1, 0.3, ..., 7.9.
    Volume vol({1, 1, 8}, VoxelType::U8);
    TransferFunction tf;
    tf.sampleRate = 1.5f;
    MarchSettings ms;
    ms.sliceNormal = {0.0f, 0.0f, 1.0f};
    ms.sliceFar = 7.9f;
    ms.sliceSpacing = 0.3f;
    MarchContext ctx = CommitMarch(vol, tf, ms, AlongZ());
    EXPECT_FLOAT_EQ(ctx.sliceStep, 0.2f);
    RaySetup r = SetupRay(CentreRay(), ctx);
    ASSERT_TRUE(r.hit);
    EXPECT_NEAR(r.dt, 0.2f, 1e-6f);
    EXPECT_EQ(r.samples, 40);
    for (int j = 0; j < r.samples; ++j)
        EXPECT_NEAR(-10.0 + double(SampleT(r, j)), 0.1 + 0.2 * j, 1e-4) << j;
    // Another phase moves every sample: far corner 8.05 (outside the box) gives 0.05,
    // 0.25, ..., 7.85.
    ms.sliceFar = 8.05f;
    r = SetupRay(CentreRay(), CommitMarch(vol, tf, ms, AlongZ()));
    EXPECT_EQ(r.samples, 40);
    EXPECT_NEAR(-10.0 + double(SampleT(r, 0)), 0.05, 1e-4);
    EXPECT_NEAR(-10.0 + double(SampleT(r, 39)), 7.85, 1e-4);
    // An oblique ray crosses the same planes farther apart, dt = 0.2/cos θ, and its first
    // sample is the first plane past its entry (y = 0 at z = 10/3 for this ray).
    Ray oblique;
    oblique.d = glm::vec3(0.0f, 0.6f, 0.8f);
    oblique.o = glm::vec3(0.5f, -2.5f, 0.0f);
    Volume wide({1, 100, 8}, VoxelType::U8);
    r = SetupRay(oblique, CommitMarch(wide, tf, ms, AlongZ()));
    ASSERT_TRUE(r.hit);
    EXPECT_NEAR(r.dt, 0.2f / 0.8f, 1e-5f);
    const double z0 = 0.8 * double(SampleT(r, 0));
    EXPECT_NEAR(z0, 3.45, 1e-4);  // the planes 3.25 < 10/3 ≤ 3.45
    // Without planes the samples are at the middles of 1/r-voxel steps from the entry.
    ms.sliceSpacing = 0.0f;
    r = SetupRay(CentreRay(), CommitMarch(vol, tf, ms, AlongZ()));
    EXPECT_NEAR(-10.0 + double(SampleT(r, 0)), 0.5 / 1.5, 1e-5);
}

TEST(FluoRenderCompat, BlendBufferScaleFollowsTheOneToOneZoom) {
    // The shadow_noswap view: radius 35.3092, y spacing 0.351435, 870 rows, scale 1.35.
    // One voxel per pixel at 2·35.3092/(0.351435·870) = 0.23097; 1/zoomData = 0.1711,
    // clamped to 0.5: FluoRender drew the golgi views at half size.
    EXPECT_NEAR(2.0 * 35.3092 / (0.351435 * 870.0), 0.23097, 1e-5);
    EXPECT_EQ(FluoRenderBlendScale(1.35, 35.3092, 0.351435, 870), 0.5);
    // radius 50, spacing 1, height 100: one voxel per pixel at zoom 1.
    EXPECT_EQ(FluoRenderBlendScale(1.0, 50.0, 1.0, 100), 1.0);
    EXPECT_NEAR(FluoRenderBlendScale(1.0 / 0.9, 50.0, 1.0, 100), 0.9, 1e-12);
    EXPECT_NEAR(FluoRenderBlendScale(1.0 / 1.5, 50.0, 1.0, 100), 1.5, 1e-12);
    EXPECT_EQ(FluoRenderBlendScale(0.1, 50.0, 1.0, 100), 2.0);  // 10, clamped
    // Within 0.05 of 1 the renderer keeps its starting s = 1.
    EXPECT_EQ(FluoRenderBlendScale(1.0 / 1.04, 50.0, 1.0, 100), 1.0);
    EXPECT_EQ(FluoRenderBlendScale(1.0 / 0.96, 50.0, 1.0, 100), 1.0);
    EXPECT_EQ(FluoRenderBlendScale(1.0, 0.0, 1.0, 100), 1.0);  // degenerate
    // The interactive draw's blend_int: clamp(1/zoomData, 0.1, 1). The same view is drawn
    // at 0.17108: 160 × 149 for the 934 × 870 canvas, 5.84 pixels (one voxel) per texel.
    const double s121 = 2.0 * 35.3092 / (0.351435 * 870.0);
    EXPECT_NEAR(FluoRenderBlendScale(1.35, 35.3092, 0.351435, 870, true), s121 / 1.35, 1e-12);
    EXPECT_EQ(BlendBufferExtent(934, s121 / 1.35), 160);
    EXPECT_EQ(BlendBufferExtent(870, s121 / 1.35), 149);
    EXPECT_EQ(FluoRenderBlendScale(20.0, 50.0, 1.0, 100, true), 0.1);  // 0.05, clamped
    EXPECT_EQ(FluoRenderBlendScale(0.5, 50.0, 1.0, 100, true), 1.0);   // 2, clamped to 1
    EXPECT_NEAR(FluoRenderBlendScale(2.0, 50.0, 1.0, 100, true), 0.5, 1e-12);
    // int(n·s + 0.5)
    EXPECT_EQ(BlendBufferExtent(934, 0.5), 467);
    EXPECT_EQ(BlendBufferExtent(935, 0.5), 468);
    EXPECT_EQ(BlendBufferExtent(5, 2.0), 10);
    EXPECT_EQ(BlendBufferExtent(1, 0.4), 1);
}

namespace {

ChannelImage Row(std::initializer_list<float> values) {
    ChannelImage c(int(values.size()), 1, true);
    int i = 0;
    for (float v : values) {
        c.image.SetPixel(i, 0, glm::vec4(v, 2.0f * v, 0.0f, v));
        c.maxValue[size_t(i)] = v, c.attribute[size_t(i)] = 1.0f - v;
        ++i;
    }
    return c;
}

}  // namespace

TEST(FluoRenderCompat, MagnifiedBlendBufferRampsAnEdgeAQuarterAndThreeQuarters) {
    // Texel centres 0.5 and 1.5 of a 2-texel buffer drawn on 4 pixels: pixel i samples at
    // (i + ½)/2 − ½ = −¼, ¼, ¾, 5/4, clamped to [0, 1]: weights 0, ¼, ¾, 1 of the second.
    ChannelImage up = ResampleChannel(Row({0.0f, 1.0f}), 4, 1);
    ASSERT_EQ(up.image.width, 4);
    const float want[4] = {0.0f, 0.25f, 0.75f, 1.0f};
    for (int i = 0; i < 4; ++i) {
        glm::vec4 p = up.image.Pixel(i, 0);
        EXPECT_FLOAT_EQ(p.r, want[i]) << i;
        EXPECT_FLOAT_EQ(p.g, 2.0f * want[i]) << i;
        EXPECT_FLOAT_EQ(p.a, want[i]) << i;
        EXPECT_FLOAT_EQ(up.maxValue[size_t(i)], want[i]) << i;
        EXPECT_FLOAT_EQ(up.attribute[size_t(i)], 1.0f - want[i]) << i;
    }
    // Reduced 2×, each pixel samples midway between two texels: a 2-texel box.
    ChannelImage down = ResampleChannel(Row({0.0f, 1.0f, 0.5f, 0.25f}), 2, 1);
    EXPECT_FLOAT_EQ(down.image.Pixel(0, 0).r, 0.5f);
    EXPECT_FLOAT_EQ(down.image.Pixel(1, 0).r, 0.375f);
    // The same size is the identity.
    ChannelImage same = ResampleChannel(Row({0.3f, 0.7f}), 2, 1);
    EXPECT_EQ(same.image.rgba, Row({0.3f, 0.7f}).image.rgba);
}

TEST(FluoRenderCompat, BlendBufferResamplesTheShadowDepthAsWindowDepth) {
    // FluoRender's depth pass writes window depth into the cleared (1) buffer, so a
    // surface at window depth 0.2 beside an empty texel ramps 0.2, 0.4, 0.8, 1 when
    // magnified 2×: d = 0.2 + w·(1 − 0.2) for the weights above.
    for (bool ortho : {true, false}) {
        ChannelImage c(2, 1, false);
        c.depthNear = 2.0f, c.depthFar = 12.0f, c.orthographic = ortho;
        // Eye depth of window depth 0.2: ortho n + 0.2(f − n) = 4; perspective
        // f·n/(f − 0.2(f − n)) = 24/10 = 2.4.
        float z = ortho ? 4.0f : 2.4f;
        ASSERT_NEAR(WindowDepth(z, 2.0f, 12.0f, ortho), 0.2f, 1e-6);
        c.surfaceDepth = {z, kInfinity};
        c.image.depth = {z, kInfinity};
        ChannelImage up = ResampleChannel(c, 4, 1);
        const float want[4] = {0.2f, 0.4f, 0.8f, 1.0f};
        for (int i = 0; i < 3; ++i)
            EXPECT_NEAR(WindowDepth(up.surfaceDepth[size_t(i)], 2.0f, 12.0f, ortho), want[i], 1e-5)
                << ortho << " " << i;
        EXPECT_EQ(up.surfaceDepth[3], kInfinity);  // window depth 1: no surface
        // The nearest-sample depth keeps its finite taps: z where any tap has it.
        for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(up.image.depth[size_t(i)], z) << i;
        EXPECT_EQ(up.image.depth[3], kInfinity);
        EXPECT_EQ(up.depthNear, 2.0f);
        EXPECT_EQ(up.depthFar, 12.0f);
        EXPECT_EQ(up.orthographic, ortho);
        EXPECT_FALSE(up.HasMipData());
    }
}
