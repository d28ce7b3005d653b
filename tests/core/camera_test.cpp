// Framing conventions of the camera (core/camera.h).
#include <gtest/gtest.h>

#include "core/camera.h"
#include "core/volume.h"

using namespace fluoray;

TEST(Camera, FrontOrthoPixelCentresLieOnVoxelCentres) {
    // 133 × 130 voxels at 0.512 um: at --size 133x130 pixel (i, j) looks through the
    // centre of voxel column (i, j): world ((i + ½)·0.512, (j + ½)·0.512), along +z.
    Volume v;
    v.size = {133, 130, 45};
    v.spacing = {0.512, 0.512, 0.499};
    Camera cam = OrbitCamera(v.WorldBounds(), CameraSettings{}, 133, 130);
    for (int j : {0, 64, 129})
        for (int i : {0, 70, 132}) {
            Ray r = cam.GenerateRay(i + 0.5, j + 0.5);
            EXPECT_NEAR(r.o.x, (i + 0.5) * 0.512, 1e-4);
            EXPECT_NEAR(r.o.y, (j + 0.5) * 0.512, 1e-4);
            EXPECT_LT(r.o.z, 0.0f);  // the eye plane is in front of z = 0
            EXPECT_EQ(r.d, glm::vec3(0, 0, 1));
        }
}

TEST(Camera, NamedViewsLookAlongAxes) {
    Box b{glm::vec3(0), glm::vec3(10, 10, 10)};
    struct Case {
        const char *name;
        glm::dvec3 forward;
    };
    for (Case c : {Case{"front", {0, 0, 1}}, Case{"back", {0, 0, -1}}, Case{"right", {-1, 0, 0}},
                   Case{"left", {1, 0, 0}}, Case{"top", {0, 1, 0}}, Case{"bottom", {0, -1, 0}}}) {
        CameraSettings cs;
        ASSERT_TRUE(NamedView(c.name, &cs.angles));
        Camera cam = OrbitCamera(b, cs, 10, 10);
        EXPECT_NEAR(glm::length(cam.forward - c.forward), 0.0, 1e-9) << c.name;
        // The basis stays right-handed: right × down = forward.
        EXPECT_NEAR(glm::length(glm::cross(cam.right, cam.down) - cam.forward), 0.0, 1e-9);
    }
    ViewAngles a;
    EXPECT_FALSE(NamedView("sideways", &a));
}

TEST(Camera, PerspectiveFramesCentrePlaneLikeOrtho) {
    // At zoom 1 the plane through the volume centre spans the same window as the
    // orthographic view: the ray through the right edge's centre hits x = 10 there.
    Box b{glm::vec3(0), glm::vec3(10, 10, 4)};
    CameraSettings cs;
    cs.projection = Projection::Perspective;
    cs.fovYDeg = 40.0;
    Camera cam = OrbitCamera(b, cs, 100, 100);
    Ray r = cam.GenerateRay(100.0, 50.0);
    float t = (2.0f - r.o.z) / r.d.z;
    EXPECT_NEAR(r.At(t).x, 10.0f, 1e-4);
    EXPECT_NEAR(r.At(t).y, 5.0f, 1e-4);
}

TEST(Camera, LookAtBasis) {
    Camera cam =
        LookAtCamera({0, 0, -10}, {0, 0, 0}, {0, -1, 0}, Projection::Orthographic, 4.0, 8, 8);
    EXPECT_NEAR(glm::length(cam.right - glm::dvec3(1, 0, 0)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(cam.down - glm::dvec3(0, 1, 0)), 0.0, 1e-12);
    EXPECT_NEAR(cam.Depth({0, 0, 0}), 10.0f, 1e-5);
}
