// `mpirun -np K fluoray movie`: the ranks share the frames, and the files are those one
// process writes, byte for byte; a job stopped part way and restarted with --resume
// completes the same movie; a video is refused with the reason. With --bricks the frames
// of one volume split into bricks across the ranks are one process's frames too.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cluster_test_util.h"
#include "core/phantom.h"
#include "io/movie_test_util.h"

namespace fs = std::filesystem;

namespace fluoray {
namespace {

using clustertest::FileBytes;
using clustertest::RunFluoray;
using clustertest::RunFluorayRanks;
using clustertest::TestRanks;
using movietest::TempFolder;

// A 2-channel u16 series of 5 time points, turned and played over 9 frames (more frames
// than ranks, a prime number so that no split is even).
class CliMovie : public testing::Test {
  protected:
    void SetUp() override {
        series_ = movietest::WriteSeries(dir_.Path(), "cells", {24, 20, 8}, 2, 5).front();
        args_ = series_ + " --rotate y:90 --time 0:4 --frames 9 --size 40x32";
    }
    // Compares folder/ with the single-process movie, rendered here into one/.
    void ExpectSameMovie(const std::string &folder) {
        std::string out;
        ASSERT_EQ(RunFluoray("movie " + args_ + " -o " + dir_ / "one/f_%02d.png", &out), 0) << out;
        for (int i = 0; i < 9; ++i) {
            char name[16];
            std::snprintf(name, sizeof name, "f_%02d.png", i);
            const std::string one = dir_ / ("one/" + std::string(name));
            const std::string many = dir_ / (folder + "/" + name);
            ASSERT_TRUE(fs::exists(many)) << many;
            EXPECT_EQ(FileBytes(one), FileBytes(many)) << "frame " << i;
        }
        EXPECT_FALSE(fs::exists(dir_ / (folder + "/f_09.png")));
    }
    TempFolder dir_;
    std::string series_, args_;
};

TEST_F(CliMovie, FramesAcrossRanksEqualOneProcess) {
    std::string out;
    ASSERT_EQ(
        RunFluorayRanks(TestRanks(), "movie " + args_ + " -o " + dir_ / "many/f_%02d.png", &out), 0)
        << out;
    ExpectSameMovie("many");
    // Rank 0 alone reports: one summary line for the whole job.
    size_t count = 0;
    for (size_t p = out.find("wrote 9 frames"); p != std::string::npos;
         p = out.find("wrote 9 frames", p + 1))
        ++count;
    EXPECT_EQ(count, 1u) << out;
}

TEST_F(CliMovie, StoppedJobResumes) {
    // Three ranks: uneven shares (9 frames); the other rank counts run only the test above.
    if (TestRanks() != 3) GTEST_SKIP() << "run at 3 ranks";
    std::string out;
    // Every rank stops after its first frame, as if the job had been ended.
    ASSERT_EQ(
        RunFluorayRanks(TestRanks(),
                        "movie " + args_ + " -o " + dir_ / "part/f_%02d.png --stop-after 1", &out),
        0)
        << out;
    int written = 0;
    for (const auto &e : fs::directory_iterator(dir_.Path() + "/part"))
        written += e.path().extension() == ".png";
    EXPECT_EQ(written, std::min(TestRanks(), 9)) << out;
    ASSERT_EQ(RunFluorayRanks(TestRanks(),
                              "movie " + args_ + " -o " + dir_ / "part/f_%02d.png --resume", &out),
              0)
        << out;
    ExpectSameMovie("part");
}

TEST_F(CliMovie, VideoAcrossRanksIsRefusedWithTheReason) {
    if (TestRanks() != 2) GTEST_SKIP() << "run at 2 ranks (one rank writes videos as one process)";
    std::string out;
    EXPECT_NE(RunFluorayRanks(TestRanks(), "movie " + args_ + " -o " + dir_ / "m.mp4", &out), 0);
    EXPECT_NE(out.find("image sequence"), std::string::npos) << out;
}

// One 2-channel u16 hyperstack of 2 time points, the second half as bright (its frames
// keep the first's value range, as one process keeps it: they are dimmer), z the longest axis: a rotating
// time-lapse drawn brick by brick across the ranks, rank 0 writing every frame.
TEST_F(CliMovie, BrickFramesEqualOneProcess) {
    // The in-process tests (rank_marcher_test.cpp) hold every march exact at 1 to 4 ranks.
    if (TestRanks() != 3) GTEST_SKIP() << "run at 3 ranks";
    PhantomSettings ps;
    ps.size = {24, 20, 32};
    ps.channels = 2;
    ps.nuclei = 5;
    ps.filaments = 5;
    ps.spots = 0;
    std::vector<Volume> volumes = MakePhantom(ps).volumes;
    for (int c = 0; c < 2; ++c) {
        Volume dimmer = volumes[size_t(c)];
        for (int z = 0; z < ps.size.z; ++z)
            for (int y = 0; y < ps.size.y; ++y)
                for (int x = 0; x < ps.size.x; ++x)
                    dimmer.SetValue(x, y, z, std::floor(0.5f * dimmer.Value(x, y, z)));
        volumes.push_back(std::move(dimmer));
    }
    std::vector<const Volume *> pages;
    for (const Volume &v : volumes) pages.push_back(&v);
    const std::string file = dir_ / "lapse.tif";
    movietest::WriteHyperstack(file, pages, 2, 2);
    const std::string args = "movie " + file + " --rotate y:90 --time 0:1 --frames 4 --size 40x32";
    std::string out;
    ASSERT_EQ(RunFluoray(args + " -o " + dir_ / "one/f_%02d.png", &out), 0) << out;
    ASSERT_EQ(RunFluorayRanks(TestRanks(), args + " --bricks -o " + dir_ / "many/f_%02d.png", &out),
              0)
        << out;
    for (int i = 0; i < 4; ++i) {
        const std::string name = "/f_0" + std::to_string(i) + ".png";
        ASSERT_TRUE(fs::exists(dir_ / ("many" + name))) << out;
        EXPECT_EQ(FileBytes(dir_ / ("one" + name)), FileBytes(dir_ / ("many" + name)))
            << "frame " << i;
    }
    // The fixed range matters here: each time point by its own range differs.
    ASSERT_EQ(RunFluoray(args + " --per-frame-range -o " + dir_ / "own/f_%02d.png", &out), 0)
        << out;
    EXPECT_NE(FileBytes(dir_ / "one/f_03.png"), FileBytes(dir_ / "own/f_03.png"));
    EXPECT_NE(out.find("wrote 4 frames"), std::string::npos) << out;
}

}  // namespace
}  // namespace fluoray
