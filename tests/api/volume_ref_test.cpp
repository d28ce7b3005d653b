#include "api/volume_ref.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace fluoray {
namespace {

Volume Ramp() {
    Volume v({3, 2, 2}, VoxelType::U16, {0.5, 0.5, 2.0});
    for (int i = 0; i < 12; ++i) v.SetValue(i % 3, (i / 3) % 2, i / 6, float(100 * i));
    v.ComputeRange();
    v.headerMax = 4095.0f;
    return v;
}

TEST(RespacedVolumes, ShareTheVoxelsUnderTheNewSpacing) {
    const Volume original = Ramp();
    RespacedVolumes views;
    VolumeRef ref{"a.tif", 0, -1, {1.0, 1.0, 1.0}};
    const Volume &v = views.Get(original, ref, 0);
    EXPECT_EQ(v.bytes.data(), original.bytes.data());  // no copy
    EXPECT_EQ(v.spacing, glm::dvec3(1.0));
    EXPECT_EQ(original.spacing, glm::dvec3(0.5, 0.5, 2.0));
    EXPECT_EQ(v.size, original.size);
    EXPECT_EQ(v.type, original.type);
    EXPECT_EQ(v.dataMax, original.dataMax);
    EXPECT_EQ(v.headerMax, 4095.0f);
    EXPECT_EQ(v.Value(2, 1, 1), original.Value(2, 1, 1));
    // The same request again is the same view; a new spacing replaces it.
    EXPECT_EQ(&views.Get(original, ref, 0), &v);
    ref.spacing = {2.0, 2.0, 2.0};
    EXPECT_EQ(views.Get(original, ref, 0).spacing, glm::dvec3(2.0));
}

TEST(RespacedVolumes, NoOverrideIsTheVolumeItself) {
    const Volume original = Ramp();
    RespacedVolumes views;
    EXPECT_EQ(&views.Get(original, VolumeRef{"a.tif", 0, -1}, 0), &original);
    EXPECT_EQ(&views.Get(original, VolumeRef{"a.tif", 0, -1, {0.5, 0.5, 2.0}}, 0), &original);
}

TEST(RespacedVolumes, TheOwnerKeepsTheVoxelsAlive) {
    auto owner = std::make_shared<Volume>(Ramp());
    const float expected = owner->Value(1, 1, 1);
    RespacedVolumes views;
    const Volume &v = views.Get(*owner, VolumeRef{"a", 0, -1, {1, 1, 1}}, 0, owner);
    std::weak_ptr<Volume> weak = owner;
    owner.reset();
    EXPECT_FALSE(weak.expired());
    EXPECT_EQ(v.Value(1, 1, 1), expected);
    views.Clear();
    EXPECT_TRUE(weak.expired());
}

TEST(CheckVolumeRef, NamesTheFileAndWhatIsMissing) {
    EXPECT_NO_THROW(CheckVolumeRef(VolumeRef{"f.tif", 1, -1}, 2, 2, 3));
    try {
        CheckVolumeRef(VolumeRef{"f.tif", 2, -1}, 0, 2, 3);
        FAIL();
    } catch (const Error &e) {
        EXPECT_EQ(std::string(e.what()), "f.tif: channel 2 does not exist (2 channels)");
    }
    try {
        CheckVolumeRef(VolumeRef{"f.tif", 0, -1}, 3, 2, 3);
        FAIL();
    } catch (const Error &e) {
        EXPECT_EQ(std::string(e.what()), "f.tif: time point 3 does not exist (3 time points)");
    }
}

}  // namespace
}  // namespace fluoray
