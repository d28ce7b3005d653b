#include "api/open_scene.h"

#include <gtest/gtest.h>

#include "api/dataset_json.h"
#include "api/dataset_provider.h"
#include "api/default_scene.h"
#include "core/error.h"
#include "io/scene_file.h"
#include "io/test_util.h"

namespace fluoray {
namespace {

// A 2-channel 8-bit ImageJ-less stack: 3 pages, channels interleaved in each pixel.
std::string WriteTwoChannelStack(const test::TempDir &dir) {
    std::vector<test::PageSpec> pages;
    for (int z = 0; z < 3; ++z) {
        test::PageSpec p;
        p.width = 4, p.height = 2, p.spp = 2;
        for (int i = 0; i < 4 * 2 * 2; ++i) p.data.push_back(uint8_t(10 * z + i));
        pages.push_back(p);
    }
    std::string path = dir.Path("stack.tif");
    test::WriteTiff(path, pages);
    return path;
}

TEST(InputKind, ByExtension) {
    EXPECT_EQ(InputKindOf("a/b.json"), InputKind::SceneFile);
    EXPECT_EQ(InputKindOf("a/b.JSON"), InputKind::SceneFile);
    EXPECT_EQ(InputKindOf("p.vrp"), InputKind::Project);
    EXPECT_EQ(InputKindOf("s.tif"), InputKind::DataFile);
    EXPECT_EQ(InputKindOf("noext"), InputKind::DataFile);
}

TEST(OpenScene, DataFileGivesItsDefaultSceneFromTheHeader) {
    test::TempDir dir;
    const std::string path = WriteTwoChannelStack(dir);
    DatasetProvider provider;
    OpenedScene opened = OpenScene(path, provider);
    EXPECT_EQ(opened.kind, InputKind::DataFile);
    DatasetInfo info = provider.Info(path);
    EXPECT_EQ(opened.scene, DefaultScene({path}, {info}));
    EXPECT_TRUE(opened.keyframes.empty());
}

TEST(OpenScene, SceneFileSplitsOffItsKeyframesAndResolvesPathsAgainstItsFolder) {
    test::TempDir dir;
    const std::string data = WriteTwoChannelStack(dir);
    DatasetProvider provider;
    Scene scene = DefaultScene({"stack.tif"}, {provider.Info(data)});
    scene.width = 40, scene.height = 20;
    std::string json = SceneToJson(scene);
    // Add two key frames to the written scene.
    nlohmann::json j = nlohmann::json::parse(json);
    j["keyframes"] = {{{"frame", 0}, {"camera", {{"azimuth", 0}}}},
                      {{"frame", 9}, {"camera", {{"azimuth", 90}}}}};
    test::WriteFileBytes(dir.Path("s.json"), [&] {
        std::string t = j.dump();
        return std::vector<uint8_t>(t.begin(), t.end());
    }());
    OpenedScene opened = OpenScene(dir.Path("s.json"), provider);
    EXPECT_EQ(opened.kind, InputKind::SceneFile);
    ASSERT_EQ(opened.keyframes.size(), 2u);
    EXPECT_EQ(opened.keyframes[1].frame, 9);
    EXPECT_EQ(opened.scene.width, 40);
    ASSERT_EQ(opened.scene.layers[0].channels.size(), 2u);
    EXPECT_EQ(std::filesystem::path(opened.scene.layers[0].channels[0].source.file),
              std::filesystem::path(dir.Path("stack.tif")));
    EXPECT_EQ(SceneFiles(opened.scene).size(), 1u);
}

TEST(OpenScene, MissingSceneFileNamesIt) {
    DatasetProvider provider;
    try {
        OpenScene("/nonexistent/x.json", provider);
        FAIL();
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/x.json"), std::string::npos);
    }
}

TEST(DatasetInfoJson, RangesSpanEveryTimePointPerChannel) {
    Dataset ds;
    ds.info.path = "mem";
    ds.info.format = "test";
    ds.info.size = {2, 1, 1};
    ds.info.channels = 2;
    ds.info.frames = 2;
    for (int t = 0; t < 2; ++t)
        for (int c = 0; c < 2; ++c) {
            Volume v({2, 1, 1}, VoxelType::U8);
            v.SetValue(0, 0, 0, float(10 * c + t));
            v.SetValue(1, 0, 0, float(100 + 10 * c + 3 * t));
            v.ComputeRange();
            ds.volumes.push_back(v);
        }
    nlohmann::json j = DatasetInfoJson(ds);
    EXPECT_EQ(j["channels"], 2);
    EXPECT_EQ(j["frames"], 2);
    EXPECT_EQ(j["dtype"], "u8");
    EXPECT_EQ(j["bits"], 8);
    // Channel 0: min over t of 0, 1 → 0; max of 100, 103 → 103.
    EXPECT_EQ(j["range"][0][0].get<double>(), 0.0);
    EXPECT_EQ(j["range"][0][1].get<double>(), 103.0);
    EXPECT_EQ(j["range"][1][0].get<double>(), 10.0);
    EXPECT_EQ(j["range"][1][1].get<double>(), 113.0);
}

}  // namespace
}  // namespace fluoray
