// FluoRender compatibility in the march (MarchSettings' fog range and gradient step, set
// for .vrp projects by render/scene_renderer.cpp): hand-worked single-sample cases, and
// the spec path unchanged when the settings are left at their defaults.
#include <cmath>

#include <gtest/gtest.h>

#include "raymarch/integrator.h"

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
