// fluoray movie end to end: the movie path renders what frame-by-frame RenderScene
// renders; rotation, time and key frames place the camera and time point as the plan
// says; an interrupted-then-resumed export equals an uninterrupted one; bad time points
// are named and can be skipped; real series export.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/format.h"
#include "io/image_io.h"
#include "io/movie_test_util.h"
#include "io/scene_file.h"
#include "render/scene_renderer.h"
#include "shared_data.h"

namespace fs = std::filesystem;

namespace fluoray {
namespace {

using movietest::TempFolder;

int RunMovie(const std::string &args, std::string *out) {
    std::string cmd = std::string(FLUORAY_BINARY) + " " + args + " 2>&1";
    FILE *p = popen(cmd.c_str(), "r");
    if (!p) return -1;
    char buf[4096];
    out->clear();
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
    int status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Name(const std::string &dir, const char *pattern, int i) {
    char buf[256];
    std::snprintf(buf, sizeof buf, pattern, i);
    return dir + "/" + buf;
}

// The reference: the whole series read at once (io/series.h), each time point's u16
// maximum raised to that of the movie's first time point `first` (the movie's default:
// ranges fixed for the movie), found here by scanning the voxels.
class ReferenceProvider : public VolumeProvider {
  public:
    explicit ReferenceProvider(const std::string &file, int first = 0)
        : data_(ReadDataset(file)) {
        for (int c = 0; c < data_.info.channels; ++c) {
            const Volume &v0 = data_.At(c, first);
            float m = 0;
            for (size_t i = 0; i < v0.VoxelCount(); ++i)
                m = std::max(m, float(v0.Data<uint16_t>()[i]));
            for (int t = 0; t < data_.info.frames; ++t)
                data_.At(c, t).headerMax = std::max(data_.At(c, t).headerMax, m);
        }
    }
    const Volume &Get(const VolumeRef &ref, int frame) override {
        return data_.At(ref.channel, ref.frame >= 0 ? ref.frame : frame);
    }

  private:
    Dataset data_;
};

void ExpectSameImage(const Image &a, const Image &b, const std::string &what) {
    ASSERT_EQ(a.width, b.width) << what;
    ASSERT_EQ(a.height, b.height) << what;
    size_t differ = 0, first = 0;
    for (size_t i = 0; i < a.rgba.size(); ++i)
        if (a.rgba[i] != b.rgba[i] && !differ++) first = i;
    EXPECT_EQ(differ, 0u) << what << ": " << differ << " values differ, the first at pixel "
                          << first / 4 << " component " << first % 4 << ": " << a.rgba[first]
                          << " vs " << b.rgba[first];
}

class MovieTest : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_ = new TempFolder;
        files_ = movietest::WriteSeries(dir_->Path(), "cells", {24, 20, 8}, 2, 20);
        // The scene: both channels, red and green, a small picture.
        Scene s;
        s.width = 32, s.height = 24;
        Group g;
        g.name = "cells";
        for (int c = 0; c < 2; ++c) {
            Channel ch;
            ch.name = "channel " + std::to_string(c);
            ch.source = VolumeRef{files_[0], c, -1};
            ch.tf.color = DefaultChannelColor(c, 2);
            g.channels.push_back(ch);
        }
        s.layers.push_back(g);
        sceneText_ = SceneToJson(s);
        std::ofstream(*dir_ / "scene.json") << sceneText_;
    }
    static void TearDownTestSuite() {
        delete dir_;
        dir_ = nullptr;
    }
    static std::string ScenePath() { return *dir_ / "scene.json"; }
    // The scene exactly as the movie reads it, at time point t and azimuth a.
    static Scene SceneAt(int t, double azimuth = 0.0) {
        Scene s = ReadSceneFile(ScenePath());
        s.frame = t;
        s.camera.settings.angles.azimuth = azimuth;
        return s;
    }
    static TempFolder *dir_;
    static std::vector<std::string> files_;
    static std::string sceneText_;
};
TempFolder *MovieTest::dir_ = nullptr;
std::vector<std::string> MovieTest::files_;
std::string MovieTest::sceneText_;

TEST_F(MovieTest, TimeLapseEqualsFrameByFrameRenders) {
    TempFolder out;
    std::string log;
    // A budget of about three time points: the cache evicts and reads ahead throughout.
    ASSERT_EQ(RunMovie("movie " + ScenePath() + " --time 0:19 --cache-mb 0.05 -o " + out.Path() +
                           "/f_%02d.exr",
                       &log),
              0)
        << log;
    EXPECT_NE(log.find("wrote 20 frames"), std::string::npos) << log;
    ReferenceProvider ref(files_[0]);
    for (int t = 0; t < 20; ++t)
        ExpectSameImage(ReadImage(Name(out.Path(), "f_%02d.exr", t)), RenderScene(SceneAt(t), ref),
                        "time point " + std::to_string(t));
}

TEST_F(MovieTest, RotationTurnsTheCameraByTheEasedFraction) {
    TempFolder out;
    std::string log;
    ASSERT_EQ(RunMovie("movie " + ScenePath() + " --rotate y:360 --frames 4 --frame 3 -o " +
                           out.Path() + "/lin_%d.exr",
                       &log),
              0)
        << log;
    ASSERT_EQ(RunMovie("movie " + ScenePath() +
                           " --rotate y:360 --frames 4 --easing smoothstep "
                           "--frame 3 -o " +
                           out.Path() + "/ease_%d.exr",
                       &log),
              0)
        << log;
    ReferenceProvider ref(files_[0], 3);
    // Linear: frame k at 360·k/4 degrees. Smoothstep: frame 1 at 360·(3/16 − 2/64) = 56.25.
    for (int k = 0; k < 4; ++k)
        ExpectSameImage(ReadImage(Name(out.Path(), "lin_%d.exr", k)),
                        RenderScene(SceneAt(3, 90.0 * k), ref),
                        "linear frame " + std::to_string(k));
    ExpectSameImage(ReadImage(Name(out.Path(), "ease_%d.exr", 1)),
                    RenderScene(SceneAt(3, 56.25), ref), "smoothstep frame 1");
}

TEST_F(MovieTest, RotationAndTimeTogether) {
    TempFolder out;
    std::string log;
    // 4 frames over time points 0, 2, 4, 6 (one each) while turning 180 degrees.
    ASSERT_EQ(RunMovie("movie " + ScenePath() + " --rotate y:180 --time 0:6:2 -o " + out.Path() +
                           "/f_%d.exr",
                       &log),
              0)
        << log;
    ReferenceProvider ref(files_[0]);
    for (int k = 0; k < 4; ++k)
        ExpectSameImage(ReadImage(Name(out.Path(), "f_%d.exr", k)),
                        RenderScene(SceneAt(2 * k, 45.0 * k), ref), "frame " + std::to_string(k));
    EXPECT_FALSE(fs::exists(Name(out.Path(), "f_%d.exr", 4)));
}

TEST_F(MovieTest, KeyframesInTheSceneFile) {
    TempFolder out;
    std::string text = sceneText_;
    text.erase(text.find_last_of('}'));
    text += R"(, "keyframes": [
        {"frame": 0, "camera": {"azimuth": 0}, "time": 0},
        {"frame": 4, "camera": {"azimuth": 80}, "time": 8}]})";
    std::ofstream(out / "keys.json") << text;
    std::string log;
    ASSERT_EQ(RunMovie("movie " + out / "keys.json" + " -o " + out.Path() + "/k_%d.exr", &log), 0)
        << log;
    ReferenceProvider ref(files_[0]);
    ExpectSameImage(ReadImage(Name(out.Path(), "k_%d.exr", 2)), RenderScene(SceneAt(4, 40.0), ref),
                    "key frame 2 (halfway)");
    ExpectSameImage(ReadImage(Name(out.Path(), "k_%d.exr", 4)), RenderScene(SceneAt(8, 80.0), ref),
                    "key frame 4 (the last key)");
    EXPECT_FALSE(fs::exists(Name(out.Path(), "k_%d.exr", 5)));
}

TEST_F(MovieTest, InterruptedThenResumedEqualsUninterrupted) {
    TempFolder out;
    std::string log;
    const std::string args = "movie " + files_[0] + " --size 32x24 ";
    ASSERT_EQ(RunMovie(args + "-o " + out.Path() + "/whole/f_%03d.png", &log), 0) << log;
    // Stopped after 7 frames, as Ctrl-C after the 7th would.
    ASSERT_EQ(RunMovie(args + "--stop-after 7 -o " + out.Path() + "/parts/f_%03d.png", &log), 0)
        << log;
    int present = 0;
    for (int i = 0; i < 20; ++i)
        present += fs::exists(Name(out.Path() + "/parts", "f_%03d.png", i));
    EXPECT_EQ(present, 7);
    for (const auto &e : fs::directory_iterator(out.Path() + "/parts"))
        EXPECT_EQ(e.path().filename().string().rfind("f_", 0), 0u) << "stray file " << e.path();
    ASSERT_EQ(RunMovie(args + "--resume -o " + out.Path() + "/parts/f_%03d.png", &log), 0) << log;
    EXPECT_NE(log.find("wrote 13 frames"), std::string::npos) << log;
    EXPECT_NE(log.find("7 frames already on disk"), std::string::npos) << log;
    for (int i = 0; i < 20; ++i)
        ExpectSameImage(ReadImage(Name(out.Path() + "/parts", "f_%03d.png", i)),
                        ReadImage(Name(out.Path() + "/whole", "f_%03d.png", i)),
                        "frame " + std::to_string(i));
}

TEST_F(MovieTest, BadTimePointIsNamedAndCanBeSkipped) {
    TempFolder bad;
    std::vector<std::string> copies;
    for (const std::string &f : files_) {
        copies.push_back(bad / fs::path(f).filename().string());
        fs::copy_file(f, copies.back());
    }
    fs::resize_file(copies[5], 200);  // truncated: its IFDs are gone
    std::string log;
    const std::string args =
        "movie " + copies[0] + " --size 32x24 -o " + bad.Path() + "/out/f_%02d.png";
    EXPECT_NE(RunMovie(args, &log), 0) << log;
    EXPECT_NE(log.find(copies[5]), std::string::npos) << log;
    EXPECT_NE(log.find("time point 5"), std::string::npos) << log;
    ASSERT_EQ(RunMovie(args + " --skip-bad-frames", &log), 0) << log;
    EXPECT_NE(log.find("skipping frame 5"), std::string::npos) << log;
    for (int i = 0; i < 20; ++i)
        EXPECT_EQ(fs::exists(Name(bad.Path() + "/out", "f_%02d.png", i)), i != 5) << i;
}

TEST_F(MovieTest, BrightnessCsvShowsBleachingAndEqualization) {
    // The phantom bleaches (signal × (1 − 0.02 t)): with ranges fixed for the movie the
    // mean output brightness falls; scale-space equalization (spec section 4, H = 1) is
    // invariant to a global scale of the signal, so it keeps brightness far more even.
    TempFolder out;
    auto ratio = [&](const std::string &extra) {
        std::string log;
        const std::string csv = out / ("b" + std::to_string(extra.size()) + ".csv");
        EXPECT_EQ(RunMovie("movie " + files_[0] + " --size 32x24 --time 0:19:19 --brightness-csv " +
                               csv + " " + extra + " -o " + out.Path() + "/f" +
                               std::to_string(extra.size()) + "_%d.exr",
                           &log),
                  0)
            << log;
        std::ifstream in(csv);
        std::string header, line;
        std::getline(in, header);
        EXPECT_EQ(header, "frame,time_point,mean_luminance,mean_r,mean_g,mean_b");
        std::vector<double> mean;
        while (std::getline(in, line)) {
            std::stringstream s(line);
            std::string field;
            for (int k = 0; k < 3; ++k) std::getline(s, field, ',');
            mean.push_back(std::stod(field));
        }
        EXPECT_EQ(mean.size(), 2u);
        return mean.size() == 2 && mean[0] > 0 ? mean[1] / mean[0] : 0.0;
    };
    const double plain = ratio(""), equalized = ratio("--equalize 1");
    EXPECT_LT(plain, 0.9);  // bleached to 62 % of the signal at time point 19
    EXPECT_LT(std::abs(1.0 - equalized), std::abs(1.0 - plain));
}

TEST_F(MovieTest, ClearErrors) {
    std::string log;
    EXPECT_NE(RunMovie("movie " + files_[0] + " -o /tmp/no_number.png", &log), 0);
    EXPECT_NE(log.find("frame number"), std::string::npos) << log;
    EXPECT_NE(RunMovie("movie " + files_[0] + " --time 0:25 -o /tmp/f_%d.png", &log), 0);
    EXPECT_NE(log.find("--time"), std::string::npos) << log;
    EXPECT_NE(RunMovie("movie " + files_[0] + " --rotate w:90 -o /tmp/f_%d.png", &log), 0);
    EXPECT_NE(log.find("--rotate"), std::string::npos) << log;
}

TEST(Movie, Mp4ThroughFfmpeg) {
    TempFolder out;
    auto files = movietest::WriteSeries(out.Path(), "s", {16, 12, 4}, 1, 3);
    std::string log;
    const bool haveFfmpeg = std::system("command -v ffmpeg > /dev/null 2>&1") == 0;
    int rc = RunMovie("movie " + files[0] + " --size 32x24 -o " + out / "m.mp4", &log);
    if (!haveFfmpeg) {
        EXPECT_NE(rc, 0);
        EXPECT_NE(log.find("ffmpeg"), std::string::npos) << log;
        GTEST_SKIP() << "ffmpeg absent: checked the error only";
    }
    ASSERT_EQ(rc, 0) << log;
    EXPECT_GT(fs::file_size(out / "m.mp4"), 0u);
}

// Real data (MANIFEST.tsv): bigdataprocessor2's microglia series (BSD-style, EMBL) and
// napari-stress's oil-droplet time-lapse (BSD-3-Clause).
TEST(Movie, RealSeriesExport) {
    const std::string data = FLUORAY_DATA_DIR;
    const std::string bdp = data + "/bdp2_microglia_series/volume--C00--T84.tif";
    const std::string stress = data + "/napari-stress_ExampleTifSequence.tif";
    if (!fs::exists(bdp) || !fs::exists(stress)) FLUORAY_SKIP_WITHOUT_SHARED("shared data absent: " << data);
    TempFolder out;
    std::string log;
    ASSERT_EQ(RunMovie("movie " + bdp + " --size 64x64 -o " + out.Path() + "/bdp/f_%02d.png", &log),
              0)
        << log;
    ASSERT_EQ(RunMovie("movie " + stress + " --size 64x64 --rotate y:90 --time 0:20 -o " +
                           out.Path() + "/stress/f_%02d.png",
                       &log),
              0)
        << log;
    int bdpFrames = 0, stressFrames = 0;
    for (int i = 0; i < 30; ++i) {
        bdpFrames += fs::exists(Name(out.Path() + "/bdp", "f_%02d.png", i));
        stressFrames += fs::exists(Name(out.Path() + "/stress", "f_%02d.png", i));
    }
    EXPECT_EQ(bdpFrames, 3);      // T84, T105, T122
    EXPECT_EQ(stressFrames, 21);  // frames=21 in one file
    // Frames differ through time: the data move.
    Image a = ReadImage(Name(out.Path() + "/stress", "f_%02d.png", 0));
    Image b = ReadImage(Name(out.Path() + "/stress", "f_%02d.png", 20));
    EXPECT_NE(a.rgba, b.rgba);
}

}  // namespace
}  // namespace fluoray
