// FluoRender's centre pick (fluorender/pick.h) on hand-worked cases.
#include "fluorender/pick.h"

#include <cmath>

#include <gtest/gtest.h>

using namespace fluoray;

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

TEST(FluoRenderPick, TakesTheFirstVoxelPastTheThreshold) {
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

TEST(FluoRenderPick, FallsBackToTheClipBoxEntry) {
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
