#include "api/default_scene.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace fluoray {
namespace {

DatasetInfo Info(int channels, glm::ivec3 size, glm::dvec3 spacing = glm::dvec3(1.0)) {
    DatasetInfo info;
    info.size = size;
    info.channels = channels;
    info.frames = 1;
    info.spacing = spacing;
    return info;
}

TEST(DefaultScene, OneChannelIsWhiteWithTheShippedTransferFunction) {
    Scene s = DefaultScene({"a.tif"}, {Info(1, {64, 32, 8})});
    ASSERT_EQ(s.layers.size(), 1u);
    const Group &g = s.layers[0];
    EXPECT_EQ(g.mode, GroupMode::Composite);
    EXPECT_EQ(g.name, "default");
    ASSERT_EQ(g.channels.size(), 1u);
    TransferFunction shipped;
    shipped.color = glm::vec3(1.0f);
    EXPECT_EQ(g.channels[0].tf, shipped);
    EXPECT_EQ(g.channels[0].mode, RenderMode::Dvr);
    EXPECT_EQ(g.channels[0].source, (VolumeRef{"a.tif", 0, -1}));
    EXPECT_EQ(g.channels[0].name, "channel 0");
}

TEST(DefaultScene, ThreeChannelsAreRedGreenBlueInFileOrder) {
    DatasetInfo info = Info(3, {10, 10, 10});
    info.channelInfo = {{"DAPI"}, {""}, {"GFP"}};
    Scene s = DefaultScene({"x.czi"}, {info});
    const auto &ch = s.layers[0].channels;
    ASSERT_EQ(ch.size(), 3u);
    EXPECT_EQ(ch[0].tf.color, glm::vec3(1, 0, 0));
    EXPECT_EQ(ch[1].tf.color, glm::vec3(0, 1, 0));
    EXPECT_EQ(ch[2].tf.color, glm::vec3(0, 0, 1));
    EXPECT_EQ(ch[0].name, "DAPI");
    EXPECT_EQ(ch[1].name, "channel 1");  // an empty stored name is not a name
    for (int c = 0; c < 3; ++c) EXPECT_EQ(ch[size_t(c)].source.channel, c);
}

TEST(DefaultScene, ChannelsOfSeveralFilesShareOneGroupAndTheColourSequence) {
    Scene s = DefaultScene({"a.tif", "b.tif"}, {Info(1, {8, 8, 8}), Info(2, {8, 8, 8})});
    const auto &ch = s.layers[0].channels;
    ASSERT_EQ(ch.size(), 3u);
    EXPECT_EQ(ch[0].source.file, "a.tif");
    EXPECT_EQ(ch[1].source, (VolumeRef{"b.tif", 0, -1}));
    EXPECT_EQ(ch[2].source, (VolumeRef{"b.tif", 1, -1}));
    EXPECT_EQ(ch[2].tf.color, glm::vec3(0, 0, 1));
}

TEST(DefaultScene, OneChosenChannelAloneIsWhite) {
    Scene s = DefaultScene({"a.tif"}, {Info(3, {8, 8, 8})}, 2);
    ASSERT_EQ(s.layers[0].channels.size(), 1u);
    EXPECT_EQ(s.layers[0].channels[0].source.channel, 2);
    EXPECT_EQ(s.layers[0].channels[0].tf.color, glm::vec3(1.0f));
}

TEST(DefaultScene, ImageIs512OnTheLongSideWithThePhysicalAspect) {
    // 100 x 50 voxels of 1 x 1: 2:1 wide.
    Scene wide = DefaultScene({"a"}, {Info(1, {100, 50, 4})});
    EXPECT_EQ(wide.width, 512);
    EXPECT_EQ(wide.height, 256);
    // 100 x 100 voxels of 0.5 x 2 um: 50 x 200 um, 1:4 tall.
    Scene tall = DefaultScene({"a"}, {Info(1, {100, 100, 4}, {0.5, 2.0, 1.0})});
    EXPECT_EQ(tall.width, 128);
    EXPECT_EQ(tall.height, 512);
}

TEST(DefaultScene, AChannelAFileDoesNotHaveNamesTheFile) {
    try {
        DefaultScene({"two.tif"}, {Info(2, {8, 8, 8})}, 2);
        FAIL() << "expected an error";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("two.tif"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("channel 2"), std::string::npos) << e.what();
    }
    EXPECT_THROW(DefaultScene({"a", "b"}, {Info(1, {8, 8, 8})}), Error);
    EXPECT_THROW(DefaultScene({"none"}, {Info(0, {8, 8, 8})}), Error);
}

// Colours the file states are the defaults (ChannelColors::File); a channel without one,
// or with a stated black, takes FluoRender's colour for its place; Spec ignores them.
TEST(DefaultScene, FileStatedColoursUnlessSpecIsAsked) {
    DatasetInfo info = Info(3, {8, 8, 8});
    info.channelInfo.resize(3);
    info.channelInfo[0].color = {0, 1, 1}, info.channelInfo[0].hasColor = true;  // cyan
    info.channelInfo[2].color = {0, 0, 0}, info.channelInfo[2].hasColor = true;  // black
    const Scene fileScene = DefaultScene({"c.czi"}, {info});
    const auto &file = fileScene.layers[0].channels;
    ASSERT_EQ(file.size(), 3u);
    EXPECT_EQ(file[0].tf.color, glm::vec3(0, 1, 1));
    EXPECT_EQ(file[1].tf.color, glm::vec3(0, 1, 0));  // none stated: the spec's second
    EXPECT_EQ(file[2].tf.color, glm::vec3(0, 0, 1));  // black is not used
    const Scene spec = DefaultScene({"c.czi"}, {info}, -1, ChannelColors::Spec);
    for (int c = 0; c < 3; ++c)
        EXPECT_EQ(spec.layers[0].channels[size_t(c)].tf.color, DefaultChannelColor(c, 3));
    // One chosen channel: its stated colour (file) or white (spec).
    EXPECT_EQ(DefaultScene({"c.czi"}, {info}, 0).layers[0].channels[0].tf.color,
              glm::vec3(0, 1, 1));
    EXPECT_EQ(
        DefaultScene({"c.czi"}, {info}, 0, ChannelColors::Spec).layers[0].channels[0].tf.color,
        glm::vec3(1, 1, 1));
    ChannelColors parsed = ChannelColors::File;
    EXPECT_TRUE(ParseChannelColors("spec", &parsed));
    EXPECT_EQ(parsed, ChannelColors::Spec);
    EXPECT_STREQ(ChannelColorsName(parsed), "spec");
    EXPECT_FALSE(ParseChannelColors("lut", &parsed));
}

}  // namespace
}  // namespace fluoray
