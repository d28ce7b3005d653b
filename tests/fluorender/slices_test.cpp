// FluoRender's view-aligned slice density (fluorender/slices.h) on hand-worked cases.
#include "fluorender/slices.h"

#include <cmath>

#include <gtest/gtest.h>

using namespace fluoray;

TEST(FluoRenderSliceDensity, AxisViewsFollowTheRateScale) {
    const glm::ivec3 golgi(147, 137, 25);
    const glm::dvec3 spacing(0.351435, 0.351435, 0.3876);
    const double cellDiagonal =
        std::sqrt(1.0 / (147.0 * 147.0) + 1.0 / (137.0 * 137.0) + 1.0 / (25.0 * 25.0));
    // Along z: R = √(sz/sx) (between 1 and 100), one z voxel is 1/nz texture units, so
    // FluoRender takes (1/nz)/dt = r·R/(nz·|cell|) slices per voxel: 1.019·r.
    const double alongZ = std::sqrt(0.3876 / 0.351435) / (25.0 * cellDiagonal);
    EXPECT_NEAR(alongZ, 1.019, 5e-4);
    EXPECT_NEAR(FluoRenderSliceDensity(golgi, spacing, {0.0, 0.0, 1.0}), alongZ, 1e-12);
    EXPECT_NEAR(FluoRenderSliceDensity(golgi, spacing, {0.0, 0.0, -2.0}), alongZ, 1e-12);
    // Along x: R = nx/nz, (1/nx)/dt = r/(nz·|cell|): 0.970·r.
    EXPECT_NEAR(FluoRenderSliceDensity(golgi, spacing, {-1.0, 0.0, 0.0}),
                1.0 / (25.0 * cellDiagonal), 1e-12);
    // A cube of isotropic voxels seen along an axis: R = 1, dt = √3/(m·r), so r/√3 per voxel.
    EXPECT_NEAR(FluoRenderSliceDensity({64, 64, 64}, glm::dvec3(1.0), {0.0, 1.0, 0.0}),
                1.0 / std::sqrt(3.0), 1e-12);
}

TEST(FluoRenderSlices, PlanesStartAtTheFarCornerAndStepByTheRateScale) {
    const glm::ivec3 golgi(147, 137, 25);
    const glm::dvec3 spacing(0.351435, 0.351435, 0.3876);
    const double cellDiagonal =
        std::sqrt(1.0 / (147.0 * 147.0) + 1.0 / (137.0 * 137.0) + 1.0 / (25.0 * 25.0));
    // Along +z: the normal is z, the far corner is the box's back face z = 25·0.3876, and
    // the planes are E_z·|cell|/R apart (dt = |cell|/R texture units, R = √(sz/sx)).
    FluoRenderSlicePlanes p = FluoRenderSlices(golgi, spacing, {0.0, 0.0, 1.0});
    EXPECT_EQ(p.normal, glm::dvec3(0.0, 0.0, 1.0));
    EXPECT_NEAR(p.far, 25.0 * 0.3876, 1e-12);
    EXPECT_NEAR(p.spacing, 25.0 * 0.3876 * cellDiagonal / std::sqrt(0.3876 / 0.351435), 1e-12);
    // The planes' density along the ray is FluoRenderSliceDensity's (in fluoray's steps).
    EXPECT_NEAR(1.0 / p.spacing / (1.0 / 0.3876),
                FluoRenderSliceDensity(golgi, spacing, {0.0, 0.0, 1.0}), 1e-12);
    // Looking along −x and −z: the far corner is the origin, at dot 0; the snapped normal
    // keeps both components (above 0.4).
    glm::dvec3 d = glm::normalize(glm::dvec3(-0.6, 0.0, -0.8));
    p = FluoRenderSlices(golgi, spacing, d);
    EXPECT_NEAR(glm::length(p.normal - d), 0.0, 1e-12);
    EXPECT_NEAR(p.far, 0.0, 1e-12);
    const double e = glm::length(d * (glm::dvec3(golgi) * spacing));
    const double perWorld = std::fabs(glm::dot(p.normal, d)) / p.spacing;
    EXPECT_NEAR(perWorld / glm::length(d / spacing), FluoRenderSliceDensity(golgi, spacing, d),
                1e-12);
    EXPECT_GT(e, 0.0);
    // Degenerate input: no planes.
    EXPECT_EQ(FluoRenderSlices({0, 4, 4}, spacing, {0.0, 0.0, 1.0}).spacing, 0.0);
}

TEST(FluoRenderSliceDensity, SnapDropsSmallComponentsFromTheSliceNormalOnly) {
    // d = (0.2, 0, 0.98)/|.|: the x component (< 0.3) is dropped from the slice normal, which
    // stays z, but the ray still crosses the z slices obliquely: its world step between
    // slices is dt·E_z/|d_z| and fluoray's step per world unit is |d/spacing|.
    const glm::ivec3 n(100, 80, 20);
    const glm::dvec3 sp(0.5, 0.5, 2.0);
    glm::dvec3 d = glm::normalize(glm::dvec3(0.2, 0.0, 0.98));
    const double cell = std::sqrt(1e-4 + 1.0 / 6400.0 + 1.0 / 400.0);
    const double rz = std::sqrt(2.0 / 0.5);  // z_factor 4
    double slicesPerWorld = std::fabs(d.z) / (20.0 * 2.0) * rz / cell;
    double stepsPerWorld = glm::length(d / sp);
    EXPECT_NEAR(FluoRenderSliceDensity(n, sp, d), slicesPerWorld / stepsPerWorld, 1e-12);
    // Between 0.3 and 0.4 a component is scaled by 4·(|c| − 0.3)/|c|, not dropped: the normal
    // tilts, so the density differs from the dropped case.
    glm::dvec3 tilted = glm::normalize(glm::dvec3(0.35, 0.0, 0.93));
    const double a = tilted.x;  // 0.352
    ASSERT_GT(a, 0.3);
    ASSERT_LT(a, 0.4);
    glm::dvec3 w = glm::normalize(glm::dvec3(a * 4.0 * (a - 0.3) / a, 0.0, tilted.z));
    glm::dvec3 v = glm::normalize(w * (glm::dvec3(n) * sp));
    // Two components: R = k_x·k_z·√(a_x² + a_z²)/√(k_x²a_x² + k_z²a_z²), a = 1/v.
    const double kx = 100.0 / 20.0, ax = 1.0 / v.x, az = 1.0 / v.z;
    const double r2 =
        kx * rz * std::sqrt(ax * ax + az * az) / std::sqrt(kx * kx * ax * ax + rz * rz * az * az);
    double expected = std::fabs(glm::dot(v, tilted / (glm::dvec3(n) * sp))) * r2 / cell /
                      glm::length(tilted / sp);
    EXPECT_NEAR(FluoRenderSliceDensity(n, sp, tilted), expected, 1e-12);
    // Degenerate input: no direction, or an empty grid.
    EXPECT_EQ(FluoRenderSliceDensity(n, sp, glm::dvec3(0.0)), 1.0);
    EXPECT_EQ(FluoRenderSliceDensity({0, 4, 4}, sp, {0.0, 0.0, 1.0}), 1.0);
}
