// --series and --spacing end to end: the fluoray executable picks a CZI scene or a LIF
// image by index or name on info, render and scene, gives a slice folder its voxel size,
// and refuses bad values with a message and a non-zero exit.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shared_data.h"

namespace fs = std::filesystem;

namespace {

int RunCli(const std::string &args, std::string *out) {
    const std::string cmd = std::string(FLUORAY_BINARY) + " " + args + " 2>&1";
    FILE *p = popen(cmd.c_str(), "r");
    if (!p) return -1;
    char buf[4096];
    out->clear();
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
    const int status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string kData = FLUORAY_DATA_DIR;
const std::string kCzi = kData + "/neubias_xyz__multiple_images.czi";
const std::string kLif = kData + "/leica_PR2729_frameOrderCombinedScanTypes.lif";

}  // namespace

TEST(ReadFlags, SeriesPicksCziSceneAndLifImage) {
    if (!fs::exists(kCzi) || !fs::exists(kLif)) FLUORAY_SKIP_WITHOUT_SHARED("shared data absent");
    std::string out;
    // MANIFEST.tsv: 2 scenes of 251x251x2.
    ASSERT_EQ(RunCli("info --json --series 1 " + kCzi, &out), 0) << out;
    nlohmann::json j = nlohmann::json::parse(out);
    EXPECT_EQ(j["metadata"]["scene"], "1");
    EXPECT_EQ(j["size"]["x"], 251);
    EXPECT_NE(RunCli("info --series 2 " + kCzi, &out), 0);
    EXPECT_NE(out.find("scene 2 requested, the file has 2"), std::string::npos) << out;
    // The LIF's one image, by name; info lists it.
    ASSERT_EQ(RunCli("info --json --series TileScan_001 " + kLif, &out), 0) << out;
    j = nlohmann::json::parse(out);
    EXPECT_EQ(j["metadata"]["series 0"], "TileScan_001: 64x64x3, 2c, 2t, 4 tiles");
    EXPECT_NE(RunCli("scene --series Nope " + kLif, &out), 0);
    EXPECT_NE(out.find("no series named \"Nope\""), std::string::npos) << out;
    const fs::path png =
        fs::temp_directory_path() / ("fluoray_series_" + std::to_string(getpid()) + ".png");
    ASSERT_EQ(RunCli("render --series 0 --size 32x32 -o " + png.string() + " " + kLif, &out), 0)
        << out;
    EXPECT_TRUE(fs::exists(png));
    fs::remove(png);
}

TEST(ReadFlags, SpacingGivesASliceFolderItsVoxelSize) {
    const std::string folder = kData + "/scifio_leica_stack";
    if (!fs::exists(folder)) FLUORAY_SKIP_WITHOUT_SHARED("shared data absent");
    std::string out;
    ASSERT_EQ(RunCli("info --json --spacing 0.5,0.25,2 " + folder, &out), 0) << out;
    nlohmann::json j = nlohmann::json::parse(out);
    EXPECT_EQ(j["size"]["z"], 3);
    EXPECT_EQ(j["spacing"]["x"], 0.5);
    EXPECT_EQ(j["spacing"]["y"], 0.25);
    EXPECT_EQ(j["spacing"]["z"], 2.0);
    EXPECT_EQ(j["spacing_from_file"], true);
    EXPECT_NE(RunCli("info --spacing 0.5,x,2 " + folder, &out), 0);
    EXPECT_NE(out.find("--spacing: expected X,Y,Z"), std::string::npos) << out;
}
