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
