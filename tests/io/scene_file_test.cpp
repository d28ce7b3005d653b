// Scene files: JSON round trip and the errors for each kind of mistake.
#include <gtest/gtest.h>

#include "core/error.h"
#include "io/scene_file.h"

using namespace fluoray;

namespace {

Scene Unusual() {
    Scene s;
    s.width = 640, s.height = 480, s.frame = 3;
    s.camera.settings.angles = {30, 20, 5};
    s.camera.settings.zoom = 1.4;
    s.camera.settings.projection = Projection::Perspective;
    s.camera.settings.fovYDeg = 25;
    s.background = {0.1f, 0.2f, 0.3f};
    s.mode = GroupMode::Layered;
    s.viewTone = ToneParams({1.2f, 1.0f, 0.8f}, glm::vec3(1.1f), glm::vec3(0.25f));
    s.fog = 0.5f;
    Group g;
    g.name = "neurons";
    g.mode = GroupMode::Depth;
    g.links = {"alpha", "gamma3d"};
    Channel c;
    c.name = "GFP";
    c.source = {"/data/a.tif", 1, 2};
    c.source.spacing = {1.0, 1.0, 3.0};
    c.tf.gamma3d = 1.3f;
    c.tf.offset = 0.8f;
    c.tf.boundary = 0.1f;
    c.tf.low = 0.05f;
    c.tf.high = 0.9f;
    c.tf.color = {0.0f, 1.0f, 0.5f};
    c.tf.alpha = 0.45f;
    c.tf.transparent = true;
    c.tf.shading = true;
    c.tf.sampleRate = 1.5f;
    c.mode = RenderMode::Cmip;
    c.interpolation = Interpolation::Nearest;
    c.colormap = {ColormapName::Hot, true, 0.1f, 0.8f, ColormapSource::Z};
    c.shadingOverlay = true;
    c.shadow = {true, 0.5f};
    c.clip = Box{glm::vec3(0.1f, 0.0f, 0.2f), glm::vec3(0.9f, 1.0f, 0.7f)};
    g.channels = {c, c};
    g.channels[1].visible = false;
    g.channels[1].source.series = "TileScan_001";
    s.layers.push_back(g);
    Group bare;
    bare.bareChannel = true;
    bare.channels = {c};
    s.layers.push_back(bare);
    return s;
}

std::string ErrorOf(const std::string &json) {
    try {
        ParseScene(json, "s.json", "");
    } catch (const Error &e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(SceneFile, RoundTripIsExact) {
    Scene s = Unusual();
    Scene back = ParseScene(SceneToJson(s), "s.json", "");
    EXPECT_TRUE(back == s) << SceneToJson(s) << "\n---\n" << SceneToJson(back);
    // Defaults round-trip too.
    Scene d;
    d.layers.push_back(Group{});
    d.layers[0].channels.push_back(Channel{});
    d.layers[0].channels[0].source.file = "x.tif";
    EXPECT_TRUE(ParseScene(SceneToJson(d), "s.json", "") == d);
}

TEST(SceneFile, MinimalSceneTakesDefaults) {
    Scene s = ParseScene(R"({"version": 1, "layers": [{"channel": {"file": "a.tif"}}]})", "s.json",
                         "/data");
    ASSERT_EQ(s.layers.size(), 1u);
    const Channel &c = s.layers[0].channels[0];
    EXPECT_EQ(c.source.file, "/data/a.tif");  // relative paths resolve against the file
    EXPECT_EQ(c.tf, TransferFunction{});
    EXPECT_FLOAT_EQ(c.tf.gamma3d, 0.7f);  // FluoRender's shipped default
    EXPECT_FLOAT_EQ(s.viewTone.brightness.r, 1.135f);
    EXPECT_EQ(s.mode, GroupMode::Composite);
}

// "series": an index (written back as a number) or a name; anything else is an error.
TEST(SceneFile, ChannelsPickTheirSeries) {
    const Scene s = ParseScene(
        R"({"version": 1, "layers": [{"group": {"channels": [{"file": "a.lif", "series": 2},
           {"file": "a.lif", "series": "Folder/Stack"}, {"file": "a.lif"}]}}]})",
        "s.json", "");
    const auto &ch = s.layers[0].channels;
    EXPECT_EQ(ch[0].source.series, "2");
    EXPECT_EQ(ch[1].source.series, "Folder/Stack");
    EXPECT_EQ(ch[2].source.series, "");
    const std::string out = SceneToJson(s);
    EXPECT_NE(out.find("\"series\": 2"), std::string::npos) << out;
    EXPECT_EQ(ParseScene(out, "s.json", ""), s);
    for (const char *bad : {"-1", "1.5", "\"  \"", "true", "[0]"})
        EXPECT_NE(ErrorOf(std::string(R"({"version": 1, "layers": [{"channel": {"file": "a",
                                          "series": )") +
                          bad + "}}]}")
                      .find("/layers/0/channel/series: expected a series index"),
                  std::string::npos)
            << bad;
}

TEST(SceneFile, ErrorsNameTheJsonPath) {
    const std::string head =
        R"({"version": 1, "layers": [{"group": {"channels": [{"file": "a.tif", )";
    const std::string tail = "}]}}]}";
    EXPECT_NE(ErrorOf(head + R"("alhpa": 0.5)" + tail)
                  .find("s.json: /layers/0/group/channels/0/alhpa: unknown key"),
              std::string::npos);
    EXPECT_NE(ErrorOf(head + R"("alpha": "high")" + tail)
                  .find("/layers/0/group/channels/0/alpha: expected a number"),
              std::string::npos);
    EXPECT_NE(ErrorOf(head + R"("alpha": 1.5)" + tail)
                  .find("/layers/0/group/channels/0/alpha: 1.5 is outside 0 to 1"),
              std::string::npos);
    EXPECT_NE(ErrorOf(head + R"("mode": "fancy")" + tail).find("/mode: \"fancy\" is not one of"),
              std::string::npos);
    EXPECT_NE(ErrorOf(R"({"layers": []})").find("/version: missing"), std::string::npos);
    EXPECT_NE(ErrorOf(R"({"version": 2, "layers": []})").find("newer"), std::string::npos);
    EXPECT_NE(
        ErrorOf(R"({"version": 1, "layers": [{"channel": {}}]})").find("/layers/0/channel/file"),
        std::string::npos);
    EXPECT_NE(ErrorOf("{not json").find("s.json: not valid JSON"), std::string::npos);
    EXPECT_NE(
        ErrorOf(
            R"({"version": 1, "view": {"size": [0, 10]}, "layers": [{"channel": {"file": "a"}}]})")
            .find("/view/size/0: 0 is outside 1 to 16384"),
        std::string::npos);
}
