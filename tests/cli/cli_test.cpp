// The fluoray executable end to end: every failure names what went wrong and exits
// non-zero; info reports the real stack's shape; render and demo write images.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include "cli/run_fluoray.h"

#include "io/image_io.h"
#include "shared_data.h"

namespace fs = std::filesystem;

namespace {

using fluoray::test::RunFluoray;

fs::path TempDir() {
    fs::path d = fs::temp_directory_path() /
                 ("fluoray_cli_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(d);
    return d;
}

const std::string kDna = std::string(FLUORAY_DATA_DIR) + "/neubias_xyzc_16bit__dna_conf_wf.tif";

}  // namespace

TEST(Cli, InfoOnRealHyperstack) {
    // Expected values from ../shared/data/MANIFEST.tsv (NEUBIAS training-resources,
    // CC-BY-4.0): Z45 C2 Y130 X133, u16, 0.512 um xy, 0.499 um z.
    if (!fs::exists(kDna)) FLUORAY_SKIP_WITHOUT_SHARED("shared data absent: " << kDna);
    std::string out;
    ASSERT_EQ(RunFluoray("info --json " + kDna, &out), 0) << out;
    nlohmann::json j = nlohmann::json::parse(out);
    EXPECT_EQ(j["size"]["x"], 133);
    EXPECT_EQ(j["size"]["y"], 130);
    EXPECT_EQ(j["size"]["z"], 45);
    EXPECT_EQ(j["channels"], 2);
    EXPECT_EQ(j["frames"], 1);
    EXPECT_EQ(j["dtype"], "u16");
    EXPECT_NEAR(j["spacing"]["x"].get<double>(), 0.512, 1e-3);
    EXPECT_NEAR(j["spacing"]["y"].get<double>(), 0.512, 1e-3);
    EXPECT_NEAR(j["spacing"]["z"].get<double>(), 0.499, 1e-3);
    EXPECT_EQ(j["unit"], "um");
    ASSERT_EQ(j["range"].size(), 2u);
    EXPECT_LE(j["range"][0][1].get<double>(), 61711.0);  // manifest: values [0..61711]
}

TEST(Cli, RenderRealStackWritesImage) {
    if (!fs::exists(kDna)) FLUORAY_SKIP_WITHOUT_SHARED("shared data absent: " << kDna);
    fs::path d = TempDir();
    std::string out;
    ASSERT_EQ(
        RunFluoray("render " + kDna + " -o " + (d / "dna.png").string() + " --size 67x65", &out), 0)
        << out;
    fluoray::Image img = fluoray::ReadImage((d / "dna.png").string());
    EXPECT_EQ(img.width, 67);
    EXPECT_EQ(img.height, 65);
    float sum = 0.0f;
    for (size_t i = 0; i < img.PixelCount(); ++i) sum += img.rgba[i * 4] + img.rgba[i * 4 + 1];
    EXPECT_GT(sum, 1.0f);  // the nuclei show up (red and green channels)
    fs::remove_all(d);
}

TEST(Cli, DemoWritesImage) {
    fs::path d = TempDir();
    std::string out;
    ASSERT_EQ(RunFluoray("demo -o " + (d / "demo.exr").string() + " --size 48x40", &out), 0) << out;
    fluoray::Image img = fluoray::ReadImage((d / "demo.exr").string());
    EXPECT_EQ(img.width, 48);
    float alpha = 0.0f;
    for (size_t i = 0; i < img.PixelCount(); ++i) alpha = std::max(alpha, img.rgba[i * 4 + 3]);
    EXPECT_GT(alpha, 0.5f);
    fs::remove_all(d);
}

TEST(Cli, FailuresNameTheProblemAndExitNonZero) {
    fs::path d = TempDir();
    std::string out;
    EXPECT_NE(RunFluoray("render /nonexistent/stack.tif -o " + (d / "x.png").string(), &out), 0);
    EXPECT_NE(out.find("/nonexistent/stack.tif"), std::string::npos) << out;

    EXPECT_NE(RunFluoray("demo -o " + (d / "x.png").string() + " --alpha 3", &out), 0);
    EXPECT_NE(out.find("--alpha"), std::string::npos) << out;

    EXPECT_NE(RunFluoray("demo -o " + (d / "x.png").string() + " --size 0x5", &out), 0);
    EXPECT_NE(out.find("--size"), std::string::npos) << out;

    EXPECT_NE(RunFluoray("demo -o " + (d / "x.bmp").string(), &out), 0);
    EXPECT_NE(out.find("x.bmp"), std::string::npos) << out;

    EXPECT_NE(RunFluoray("render", &out), 0);  // missing FILE

    // A scene with an unknown key and one with a value out of range.
    std::ofstream(d / "bad.json")
        << R"({"version": 1, "layers": [{"channel": {"file": "a.tif", "alhpa": 1}}]})";
    EXPECT_NE(
        RunFluoray("render " + (d / "bad.json").string() + " -o " + (d / "x.png").string(), &out),
        0);
    EXPECT_NE(out.find("/layers/0/channel/alhpa: unknown key"), std::string::npos) << out;
    std::ofstream(d / "range.json")
        << R"({"version": 1, "layers": [{"channel": {"file": "a.tif", "alpha": 2}}]})";
    EXPECT_NE(
        RunFluoray("render " + (d / "range.json").string() + " -o " + (d / "x.png").string(), &out),
        0);
    EXPECT_NE(out.find("/layers/0/channel/alpha: 2 is outside 0 to 1"), std::string::npos) << out;
    fs::remove_all(d);
}

TEST(Cli, SceneCommandRoundTripsThroughRender) {
    if (!fs::exists(kDna)) FLUORAY_SKIP_WITHOUT_SHARED("shared data absent: " << kDna);
    fs::path d = TempDir();
    std::string out;
    ASSERT_EQ(RunFluoray("scene " + kDna + " --channel-mode layered --size 40x39", &out), 0) << out;
    nlohmann::json j = nlohmann::json::parse(out);
    EXPECT_EQ(j["layers"][0]["group"]["mode"], "layered");
    EXPECT_EQ(j["layers"][0]["group"]["channels"].size(), 2u);
    // Default colours: several channels red, green, blue, then white.
    EXPECT_EQ(j["layers"][0]["group"]["channels"][0]["color"],
              nlohmann::json::array({1.0, 0.0, 0.0}));
    EXPECT_EQ(j["layers"][0]["group"]["channels"][1]["color"],
              nlohmann::json::array({0.0, 1.0, 0.0}));
    std::ofstream(d / "s.json") << out;
    // Rendering the scene equals rendering the file with the same options.
    ASSERT_EQ(
        RunFluoray("render " + (d / "s.json").string() + " -o " + (d / "a.exr").string(), &out), 0)
        << out;
    ASSERT_EQ(RunFluoray("render " + kDna + " --channel-mode layered --size 40x39 -o " +
                             (d / "b.exr").string(),
                         &out),
              0)
        << out;
    fluoray::Image a = fluoray::ReadImage((d / "a.exr").string());
    fluoray::Image b = fluoray::ReadImage((d / "b.exr").string());
    EXPECT_EQ(a.rgba, b.rgba);
    fs::remove_all(d);
}

TEST(Cli, ReferenceEngineRendersTheSameImage) {
    // --engine reference: the plain reference integrator; the fast marchers' image is the
    // same bit for bit (DVR with a shadow, MIP, depth mode, a mesh), and a wrong engine
    // name is refused.
    fs::path d = TempDir();
    std::string out;
    for (std::string extra : {"", " --mode mip", " --shadow 0.5 --channel-mode depth"}) {
        std::string base = "demo --size 48x40" + extra + " -o ";
        ASSERT_EQ(RunFluoray(base + (d / "fast.exr").string(), &out), 0) << out;
        ASSERT_EQ(RunFluoray(base + (d / "ref.exr").string() + " --engine reference", &out), 0)
            << out;
        fluoray::Image a = fluoray::ReadImage((d / "fast.exr").string());
        fluoray::Image b = fluoray::ReadImage((d / "ref.exr").string());
        ASSERT_EQ(a.rgba.size(), b.rgba.size());
        EXPECT_TRUE(a.rgba == b.rgba) << extra;
        float alpha = 0.0f;
        for (size_t i = 0; i < a.PixelCount(); ++i) alpha = std::max(alpha, a.rgba[i * 4 + 3]);
        EXPECT_GT(alpha, 0.1f) << extra;  // not an empty picture
    }
    EXPECT_NE(RunFluoray("demo -o " + (d / "x.exr").string() + " --engine gpu", &out), 0);
    EXPECT_NE(out.find("--engine"), std::string::npos) << out;
    fs::remove_all(d);
}

TEST(Cli, ReferenceEngineOnRealStack) {
    // The fast marchers against the reference on a real confocal stack (both channels,
    // 16-bit, anisotropic spacing): the same EXR, bit for bit, in DVR, MIP and cmip.
    if (!fs::exists(kDna)) FLUORAY_SKIP_WITHOUT_SHARED("shared data absent: " << kDna);
    fs::path d = TempDir();
    std::string out;
    for (std::string extra : {" --low 0.02", " --mode mip --azimuth 40 --perspective 30",
                              " --mode cmip --colormap-source z --elevation 25"}) {
        std::string base = "render " + kDna + " --size 67x65" + extra + " -o ";
        ASSERT_EQ(RunFluoray(base + (d / "fast.exr").string(), &out), 0) << out;
        ASSERT_EQ(RunFluoray(base + (d / "ref.exr").string() + " --engine reference", &out), 0)
            << out;
        fluoray::Image a = fluoray::ReadImage((d / "fast.exr").string());
        fluoray::Image b = fluoray::ReadImage((d / "ref.exr").string());
        EXPECT_TRUE(a.rgba == b.rgba) << extra;
        float sum = 0.0f;
        for (float v : a.rgba) sum += v;
        EXPECT_GT(sum, 1.0f) << extra;  // the nucleus shows up
    }
    fs::remove_all(d);
}
