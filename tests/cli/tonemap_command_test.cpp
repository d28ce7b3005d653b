// Tests of `fluoray tonemap` (cli/tonemap_command.cpp) through the binary: bad flags or
// files give an error that names them. (A pixel round trip needs io/, which this module's
// test program does not link; it belongs in tests/cli.)
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace fluoray {
namespace {

struct CommandRun {
    int status = 0;
    std::string output;  // stdout and stderr
};

CommandRun Fluoray(const std::string &args) {
    CommandRun r;
    const std::string cmd = std::string(FLUORAY_BINARY) + " " + args + " 2>&1";
    FILE *pipe = popen(cmd.c_str(), "r");
    if (!pipe) return {-1, "popen failed"};
    std::array<char, 512> buf;
    while (fgets(buf.data(), int(buf.size()), pipe)) r.output += buf.data();
    r.status = pclose(pipe);
    return r;
}

// The binary is built by the `fluoray` target, which this test program does not depend on.
#define SKIP_WITHOUT_BINARY()                     \
    if (!std::filesystem::exists(FLUORAY_BINARY)) \
    GTEST_SKIP() << "fluoray binary not built yet (" << FLUORAY_BINARY << ")"

std::filesystem::path TempDir() {
    auto dir = std::filesystem::temp_directory_path() /
               ("fluoray_tonemap_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    return dir;
}

TEST(TonemapCommand, RejectsOutOfRangeFlagsNamingThem) {
    SKIP_WITHOUT_BINARY();
    CommandRun r = Fluoray("tonemap in.exr -o out.exr --gamma 5");
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.output.find("--gamma"), std::string::npos) << r.output;
    r = Fluoray("tonemap in.exr -o out.exr --luminance 2");
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.output.find("--luminance"), std::string::npos) << r.output;
    r = Fluoray("tonemap in.exr -o out.exr --equalize 0.5,0.2");
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.output.find("--equalize"), std::string::npos) << r.output;
}

TEST(TonemapCommand, BadFileIsNamed) {
    SKIP_WITHOUT_BINARY();
    const auto dir = TempDir();
    const std::string missing = (dir / "missing.exr").string();
    CommandRun r = Fluoray("tonemap " + missing + " -o " + (dir / "o.exr").string());
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.output.find(missing), std::string::npos) << r.output;
    r = Fluoray("tonemap " + (dir / "picture.png").string() + " -o " + (dir / "o.exr").string());
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.output.find("picture.png"), std::string::npos) << r.output;
    std::filesystem::remove_all(dir);
}

TEST(TonemapCommand, HelpListsTheFlags) {
    SKIP_WITHOUT_BINARY();
    CommandRun r = Fluoray("tonemap --help");
    EXPECT_EQ(r.status, 0);
    for (const char *flag : {"--gamma", "--luminance", "--equalize", "--output"})
        EXPECT_NE(r.output.find(flag), std::string::npos) << flag;
}

}  // namespace
}  // namespace fluoray
