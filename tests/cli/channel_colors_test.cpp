// --channel-colors on the commands that make a data file's default scene: the colours
// the shared LIF's LUTs state (Green, Red) by default, FluoRender's red and green with
// `spec`; a bad value is refused naming the flag.
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/run_fluoray.h"
#include "shared_data.h"

namespace fluoray {
namespace {

using test::RunFluoray;

std::vector<std::vector<float>> Colors(const std::string &sceneJson) {
    std::vector<std::vector<float>> colors;
    const nlohmann::json scene = nlohmann::json::parse(sceneJson);
    for (const auto &c : scene["layers"][0]["group"]["channels"])
        colors.push_back(c["color"].get<std::vector<float>>());
    return colors;
}

TEST(ChannelColors, FileStatedByDefaultSpecOnRequest) {
    const std::string lif =
        std::string(FLUORAY_DATA_DIR) + "/leica_PR2729_frameOrderCombinedScanTypes.lif";
    if (!std::ifstream(lif)) FLUORAY_SKIP_WITHOUT_SHARED("shared data absent: " << lif);
    std::string out;
    ASSERT_EQ(RunFluoray("scene " + lif, &out), 0) << out;
    EXPECT_EQ(Colors(out), (std::vector<std::vector<float>>{{0, 1, 0}, {1, 0, 0}}));
    ASSERT_EQ(RunFluoray("scene --channel-colors spec " + lif, &out), 0) << out;
    EXPECT_EQ(Colors(out), (std::vector<std::vector<float>>{{1, 0, 0}, {0, 1, 0}}));
    EXPECT_NE(RunFluoray("scene --channel-colors lut " + lif, &out), 0);
    EXPECT_NE(out.find("--channel-colors"), std::string::npos) << out;
}

}  // namespace
}  // namespace fluoray
