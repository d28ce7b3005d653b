#include "api/volume_ref.h"

#include <algorithm>
#include <fstream>

#include <gtest/gtest.h>

#include "api/dataset_provider.h"
#include "api/lazy_provider.h"
#include "api/open_scene.h"
#include "core/error.h"
#include "io/format.h"
#include "shared_data.h"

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

// Channels of one file showing different series (VolumeRef::series): the shared CZI's two
// scenes side by side in one scene, through both providers, equal to reading each scene
// alone with --series; a bad selection names the file.
bool SameVoxels(const Volume &a, const Volume &b) {
    return a.size == b.size && a.type == b.type && a.bytes.size() == b.bytes.size() &&
           std::equal(a.bytes.data(), a.bytes.data() + a.bytes.size(), b.bytes.data());
}

TEST(VolumeRef, ChannelsOfOneFileShowTheirOwnSeries) {
    // MANIFEST.tsv: 2 scenes of 251x251x2.
    const std::string czi = std::string(FLUORAY_DATA_DIR) + "/neubias_xyz__multiple_images.czi";
    if (!std::ifstream(czi)) FLUORAY_SKIP_WITHOUT_SHARED("shared data absent: " << czi);
    ReadOptions second;
    second.seriesIndex = 1;
    const Dataset scene0 = ReadDataset(czi), scene1 = ReadDataset(czi, second);
    ASSERT_FALSE(SameVoxels(scene0.At(0, 0), scene1.At(0, 0)));
    Scene scene;
    Group g;
    for (const char *series : {"", "1"}) {
        Channel c;
        c.source = VolumeRef{czi, 0, -1};
        c.source.series = series;
        g.channels.push_back(c);
    }
    scene.layers.push_back(g);
    const VolumeRef first = g.channels[0].source, other = g.channels[1].source;
    EXPECT_EQ(SceneFiles(scene), (std::vector<std::string>{czi, DatasetAddress(czi, "1")}));
    DatasetProvider eager;
    EXPECT_TRUE(SameVoxels(eager.Get(first, 0), scene0.At(0, 0)));
    EXPECT_TRUE(SameVoxels(eager.Get(other, 0), scene1.At(0, 0)));
    LazyProvider lazy(64 << 20, false);
    lazy.Open(SceneFiles(scene));
    EXPECT_TRUE(SameVoxels(lazy.Get(first, 0), scene0.At(0, 0)));
    EXPECT_TRUE(SameVoxels(lazy.Get(other, 0), scene1.At(0, 0)));
    VolumeRef missing = other;
    missing.series = "7";
    try {
        eager.Get(missing, 0);
        ADD_FAILURE() << "series 7 read";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find(czi), std::string::npos) << e.what();
    }
}

TEST(VolumeRef, CheckVolumeRefRefusesABlankSeries) {
    VolumeRef ref{"a.lif", 0, -1};
    EXPECT_NO_THROW(CheckVolumeRef(ref, 0, 1, 1));
    ref.series = "Folder/Stack";
    EXPECT_NO_THROW(CheckVolumeRef(ref, 0, 1, 1));
    ref.series = "  ";
    try {
        CheckVolumeRef(ref, 0, 1, 1);
        ADD_FAILURE() << "a blank series passed";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("a.lif: series"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace fluoray
