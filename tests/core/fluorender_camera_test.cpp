// FluoRender's view set-up (core/fluorender_camera.h) on hand-worked cases.
#include <cmath>

#include <gtest/gtest.h>

#include "core/fluorender_camera.h"

using namespace fluoray;

namespace {
// Pixel position (continuous) of a world point under an orthographic camera.
glm::dvec2 Project(const Camera &c, glm::dvec3 p) {
    glm::dvec3 d = p - c.position;
    double sx = glm::dot(d, c.right) / c.HalfWidth(), sy = glm::dot(d, c.down) / c.halfHeight;
    return {(sx + 1.0) * 0.5 * c.width, (sy + 1.0) * 0.5 * c.height};
}
}  // namespace

TEST(FluoRenderCamera, DefaultViewFramesTheObjectCentre) {
    FluoRenderView v;
    v.radius = 35.0;
    v.scale = 1.4;
    v.objCenter = {25, 24, 5};
    Camera c = FluoRenderCamera(v, 900, 600);
    EXPECT_EQ(c.projection, Projection::Orthographic);
    // Half height radius/scale; half width radius·aspect/scale.
    EXPECT_DOUBLE_EQ(c.halfHeight, 25.0);
    EXPECT_DOUBLE_EQ(c.HalfWidth(), 37.5);
    // Front view: right +x, down +y, forward +z.
    EXPECT_NEAR(glm::distance(c.right, glm::dvec3(1, 0, 0)), 0.0, 1e-12);
    EXPECT_NEAR(glm::distance(c.down, glm::dvec3(0, 1, 0)), 0.0, 1e-12);
    EXPECT_NEAR(glm::distance(c.forward, glm::dvec3(0, 0, 1)), 0.0, 1e-12);
    glm::dvec2 px = Project(c, v.objCenter);
    EXPECT_NEAR(px.x, 450.0, 1e-9);
    EXPECT_NEAR(px.y, 300.0, 1e-9);
    // A point 25 (= half height) below the centre in y lands on the bottom edge.
    EXPECT_NEAR(Project(c, v.objCenter + glm::dvec3(0, 25, 0)).y, 600.0, 1e-9);
    // The eye plane is one radius behind the eye, which sits radius/tan(aov/2)/scale
    // in front of the centre.
    double d = 35.0 / std::tan(7.5 * M_PI / 180.0) / 1.4;
    EXPECT_NEAR(c.position.z, 5.0 - d - 35.0, 1e-9);
}

TEST(FluoRenderCamera, ObjectTranslationShiftsThePicture) {
    FluoRenderView v;
    v.radius = 10.0;
    v.objCenter = {5, 5, 5};
    v.objTrans = {2, 3, 0};  // in the object frame: +x right, +y up
    Camera c = FluoRenderCamera(v, 100, 100);
    // The centre moves 2 right and 3 up: with a half height of 10 over 50 pixels, 10 px
    // right and 15 px up.
    glm::dvec2 px = Project(c, v.objCenter);
    EXPECT_NEAR(px.x, 50.0 + 2.0 / 10.0 * 50.0, 1e-9);
    EXPECT_NEAR(px.y, 50.0 - 3.0 / 10.0 * 50.0, 1e-9);
}

TEST(FluoRenderCamera, NinetyDegreesAboutYIsASideView) {
    FluoRenderView v;
    v.radius = 10.0;
    v.rotationDeg = {0, 90, 0};
    Camera c = FluoRenderCamera(v, 64, 64);
    // Object frame: eye at R_y(−90°)(0,0,d) = (−d, 0, 0), looking along +x; obj_rot keeps x.
    EXPECT_NEAR(glm::distance(c.forward, glm::dvec3(1, 0, 0)), 0.0, 1e-12);
    EXPECT_NEAR(glm::distance(c.down, glm::dvec3(0, 1, 0)), 0.0, 1e-12);
    // Right: f × up = (1,0,0) × (0,1,0) = (0,0,1) in the object frame; z flips: −z.
    EXPECT_NEAR(glm::distance(c.right, glm::dvec3(0, 0, -1)), 0.0, 1e-12);
}

TEST(FluoRenderCamera, PerspectiveEyeDistanceAndFieldOfView) {
    FluoRenderView v;
    v.perspective = true;
    v.aovDeg = 30.0;
    v.radius = 20.0;
    v.scale = 2.0;
    v.objCenter = {1, 2, 3};
    Camera c = FluoRenderCamera(v, 10, 10);
    EXPECT_EQ(c.projection, Projection::Perspective);
    EXPECT_NEAR(c.halfHeight, std::tan(15.0 * M_PI / 180.0), 1e-12);
    double d = 20.0 / std::tan(15.0 * M_PI / 180.0) / 2.0;
    EXPECT_NEAR(glm::distance(c.position, glm::dvec3(1, 2, 3 - d)), 0.0, 1e-9);
}

TEST(FluoRenderCamera, LookAtFormReproducesTheRays) {
    FluoRenderView v;
    v.radius = 12.0;
    v.scale = 1.7;
    v.rotationDeg = {20, 35, 10};
    v.objCenter = {4, 5, 6};
    v.objTrans = {0.5, -1, 2};
    Camera c = FluoRenderCamera(v, 80, 60);
    SceneCamera sc = FluoRenderSceneCamera(v);
    ASSERT_TRUE(sc.lookAt);
    Camera l =
        LookAtCamera(sc.eye, sc.target, sc.up, sc.settings.projection, sc.orthoHeight, 80, 60);
    for (auto [x, y] : {std::pair{0.5, 0.5}, {40.0, 30.0}, {79.5, 12.25}}) {
        Ray a = c.GenerateRay(x, y), b = l.GenerateRay(x, y);
        EXPECT_NEAR(glm::distance(a.o, b.o), 0.0f, 1e-4f);
        EXPECT_NEAR(glm::distance(a.d, b.d), 0.0f, 1e-6f);
    }
}

TEST(FluoRenderCamera, PinnedCentreSnapsToTheVoxelUnderTheCanvasCentre) {
    // 31 × 30 × 16 voxels of 1 × 1 × 3: the centre (15.5, 15, 24) lies on a voxel boundary
    // in y, so pinning moves voxel (15, 15)'s centre, y = 15.5, onto the axis.
    FluoRenderView v;
    v.radius = 21.57;
    v.scale = 2.5;
    v.objCenter = {15.5, 15.0, 24.0};
    FluoRenderView pinned = PinRotationCentre(v, {1.0, 1.0, 3.0});
    // p = (15.5, 15.5, ·); obj_trans = −M(p − c) with M = diag(1, −1, −1). The depth
    // component (FluoRender's is the picked voxel's) moves nothing in an orthographic view.
    EXPECT_NEAR(pinned.objTrans.x, 0.0, 1e-12);
    EXPECT_NEAR(pinned.objTrans.y, 0.5, 1e-12);
    Camera c = FluoRenderCamera(pinned, 934, 870);
    glm::dvec2 px = Project(c, {15.5, 15.5, 3.0});
    EXPECT_NEAR(px.x, 467.0, 1e-9);
    EXPECT_NEAR(px.y, 435.0, 1e-9);
    // Half a voxel is 0.5/(21.57/2.5) of the half height: unpinned, that voxel centre sits
    // 0.5·435/8.628 ≈ 25.2 px lower (rows grow downwards).
    EXPECT_NEAR(Project(FluoRenderCamera(v, 934, 870), {15.5, 15.5, 3.0}).y - 435.0,
                0.5 * 435.0 / (21.57 / 2.5), 1e-9);
}

TEST(FluoRenderCamera, EyeAndRotationCentre) {
    FluoRenderView v;
    v.radius = 10.0;
    v.scale = 2.0;
    v.aovDeg = 90.0;  // tan 45° = 1: the eye is radius/scale = 5 from the centre
    v.objCenter = {5, 6, 7};
    // Front view: FluoRender's eye is on the −z side (obj_rot flips z), the orthographic
    // camera's plane one radius further back.
    glm::dvec3 eye = FluoRenderEye(v);
    EXPECT_NEAR(glm::distance(eye, glm::dvec3(5, 6, 2)), 0.0, 1e-12);
    EXPECT_NEAR(glm::distance(FluoRenderCamera(v, 4, 4).position, glm::dvec3(5, 6, -8)), 0.0,
                1e-12);
    v.perspective = true;
    EXPECT_NEAR(glm::distance(FluoRenderEye(v), glm::dvec3(5, 6, 2)), 0.0, 1e-12);
    // obj_trans (1, 2, 3) in the object frame, whose y and z are flipped: the world point
    // at the rotation centre is obj_center − (1, −2, −3).
    v.objTrans = {1, 2, 3};
    EXPECT_NEAR(glm::distance(FluoRenderOrigin(v), glm::dvec3(4, 8, 10)), 0.0, 1e-12);
}

namespace {
// A 4³ u8 volume of unit voxels, zero but for the given voxels, and a camera looking
// along +z down the line x = 1.5, y = 2.5 (through the centres of column (1, 2)).
Volume Column(std::initializer_list<std::pair<int, float>> zValues) {
    Volume v({4, 4, 4}, VoxelType::U8);
    for (auto [z, value] : zValues) v.SetValue(1, 2, z, value);
    return v;
}
Camera DownColumn() {
    Camera c;
    c.projection = Projection::Orthographic;
    c.position = {1.5, 2.5, -10.0};
    c.right = {1, 0, 0}, c.down = {0, 1, 0}, c.forward = {0, 0, 1};
    return c;
}
const Box kNoClip{glm::vec3(0.0f), glm::vec3(1.0f)};
}  // namespace

TEST(FluoRenderCamera, PickTakesTheFirstVoxelPastTheThreshold) {
    // Voxel z = 1 at 100/255, z = 3 at 255. Defaults: A = 0.7, e = 1/0.7, r = 2; the
    // transferred value of 255 is A·1 = 0.7, its opacity over one step 1 − 0.3² = 0.91;
    // of 100: u = 0.7·(100/255)^(1/0.7) = 0.1845…, opacity 1 − (1 − u)² = 0.335.
    Volume vol = Column({{1, 100.0f}, {3, 255.0f}});
    TransferFunction tf;
    glm::dvec3 p;
    // Threshold 0: the first voxel with any opacity.
    ASSERT_TRUE(FluoRenderPick(vol, tf, false, kNoClip, DownColumn(), 0.0, &p));
    EXPECT_NEAR(glm::distance(p, glm::dvec3(1.5, 2.5, 1.5)), 0.0, 1e-12);
    // Steps of |spacing|/r = 0.866 from z = 0 visit z = 0, 0.87 (voxel 0), 1.73 (voxel 1:
    // 0.334 so far), 2.60, 3.46 (voxel 3): 0.3 picks z = 1, 0.5 picks z = 3.
    ASSERT_TRUE(FluoRenderPick(vol, tf, false, kNoClip, DownColumn(), 0.3, &p));
    EXPECT_NEAR(p.z, 1.5, 1e-12);
    ASSERT_TRUE(FluoRenderPick(vol, tf, false, kNoClip, DownColumn(), 0.5, &p));
    EXPECT_NEAR(p.z, 3.5, 1e-12);
    // MIP takes the brightest voxel whatever the threshold.
    ASSERT_TRUE(FluoRenderPick(vol, tf, true, kNoClip, DownColumn(), 0.0, &p));
    EXPECT_NEAR(p.z, 3.5, 1e-12);
}

TEST(FluoRenderCamera, PickFallsBackToTheClipBoxEntry) {
    Volume vol = Column({{3, 255.0f}});
    TransferFunction tf;
    glm::dvec3 p;
    // Never reached (z = 3.46 and 4.33, clamped to the last voxel, give 0.91 + 0.09·0.91
    // < 0.995): the centre ray's entry into the box.
    ASSERT_TRUE(FluoRenderPick(vol, tf, false, kNoClip, DownColumn(), 0.995, &p));
    EXPECT_NEAR(glm::distance(p, glm::dvec3(1.5, 2.5, 0.0)), 0.0, 1e-12);
    // Clipped to z in [1, 2] the bright voxel is outside: the clip box's entry, z = 1.
    Box clip{glm::vec3(0.0f, 0.0f, 0.25f), glm::vec3(1.0f, 1.0f, 0.5f)};
    ASSERT_TRUE(FluoRenderPick(vol, tf, false, clip, DownColumn(), 0.0, &p));
    EXPECT_NEAR(glm::distance(p, glm::dvec3(1.5, 2.5, 1.0)), 0.0, 1e-6);
    // A ray beside the volume picks nothing.
    Camera beside = DownColumn();
    beside.position.x = 9.0;
    EXPECT_FALSE(FluoRenderPick(vol, tf, false, kNoClip, beside, 0.0, &p));
}

// FluoRender's slice spacing against fluoray's r samples per voxel, worked by hand from
// draw_volume's dt = |(1/nx, 1/ny, 1/nz)| / R / r along the texture-space normal v.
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
