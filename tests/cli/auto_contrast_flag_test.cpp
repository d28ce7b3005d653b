// --auto-contrast [PERCENT] on `fluoray scene` and `fluoray render`: each channel's low
// threshold and offset set to the percentile window of its data (api/auto_contrast.h).
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include "cli/run_fluoray.h"

namespace fs = std::filesystem;

namespace {

using fluoray::test::RunFluoray;

// A 16×16×4 u8 ramp: value x·16 for x = 0..15, 64 voxels of each.
std::string WriteRamp() {
    fs::path d = fs::temp_directory_path() / ("fluoray_autocontrast_" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::string path = (d / "ramp.nrrd").string();
    std::ofstream out(path, std::ios::binary);
    out << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 4\nencoding: raw\n\n";
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) out.put(char(x * 16));
    return path;
}

}  // namespace

TEST(AutoContrastFlag, SceneTakesThePercentileWindow) {
    const std::string ramp = WriteRamp();
    std::string out;
    ASSERT_EQ(RunFluoray("scene " + ramp + " --auto-contrast 10", &out), 0) << out;
    nlohmann::json ch = nlohmann::json::parse(out)["layers"][0]["group"]["channels"][0];
    // 1024 voxels, 102 cut from each end: value 16 (rank 103) to value 224 (rank 922),
    // v = value/255, at the edges of the 4096 histogram bins.
    EXPECT_NEAR(ch["low"].get<double>(), std::floor(16.0 / 255.0 * 4096) / 4096, 1e-6);
    EXPECT_NEAR(ch["offset"].get<double>(), (std::floor(224.0 / 255.0 * 4096) + 1) / 4096, 1e-6);

    // Without a value: 0.35 % of 1024 is 3 voxels, so the window is the whole ramp.
    ASSERT_EQ(RunFluoray("scene " + ramp + " --auto-contrast", &out), 0) << out;
    ch = nlohmann::json::parse(out)["layers"][0]["group"]["channels"][0];
    EXPECT_NEAR(ch["low"].get<double>(), 0.0, 1e-6);
    EXPECT_NEAR(ch["offset"].get<double>(), (std::floor(240.0 / 255.0 * 4096) + 1) / 4096, 1e-6);

    ASSERT_EQ(RunFluoray("scene " + ramp, &out), 0) << out;
    ch = nlohmann::json::parse(out)["layers"][0]["group"]["channels"][0];
    EXPECT_EQ(ch["low"].get<double>(), 0.0);
    EXPECT_EQ(ch["offset"].get<double>(), 1.0);

    EXPECT_NE(RunFluoray("scene " + ramp + " --auto-contrast 70", &out), 0);
    EXPECT_NE(out.find("--auto-contrast"), std::string::npos) << out;
    fs::remove_all(fs::path(ramp).parent_path());
}

TEST(AutoContrastFlag, RenderAppliesIt) {
    const std::string ramp = WriteRamp();
    const std::string dir = fs::path(ramp).parent_path().string();
    std::string out;
    ASSERT_EQ(RunFluoray("render " + ramp + " -o " + dir + "/plain.png --size 16x16", &out), 0)
        << out;
    ASSERT_EQ(
        RunFluoray("render " + ramp + " --auto-contrast 10 -o " + dir + "/auto.png --size 16x16",
                   &out),
        0)
        << out;
    // The same as rendering the scene that `scene --auto-contrast 10` prints.
    ASSERT_EQ(
        RunFluoray("scene " + ramp + " --auto-contrast 10 --size 16x16 > " + dir + "/auto.json",
                   &out),
        0)
        << out;
    ASSERT_EQ(RunFluoray("render " + dir + "/auto.json -o " + dir + "/auto_scene.png", &out), 0)
        << out;
    auto bytes = [](const std::string &p) {
        std::ifstream in(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    EXPECT_EQ(bytes(dir + "/auto.png"), bytes(dir + "/auto_scene.png"));
    EXPECT_NE(bytes(dir + "/auto.png"), bytes(dir + "/plain.png"));
    fs::remove_all(dir);
}
