#include "api/movie.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/frame_pattern.h"
#include "io/video_writer.h"

namespace fluoray {
namespace {

Scene Base() {
    Scene s;
    s.camera.settings.angles = ViewAngles{10.0, 5.0, 0.0};
    return s;
}

TEST(PlanMovie, RotationTurnsByDegreesTimesIOverNSoALoopRepeatsNoFrame) {
    MovieSpec spec;
    spec.rotation = MovieRotation{1, 360.0};
    spec.frames = 8;
    std::vector<Scene> plan = PlanMovie(Base(), {}, spec, 1);
    ASSERT_EQ(plan.size(), 8u);
    for (int i = 0; i < 8; ++i) {
        EXPECT_DOUBLE_EQ(plan[size_t(i)].camera.settings.angles.azimuth, 10.0 + 45.0 * i);
        EXPECT_DOUBLE_EQ(plan[size_t(i)].camera.settings.angles.elevation, 5.0);
    }
}

TEST(PlanMovie, ElevationAndRollAxes) {
    MovieSpec spec;
    spec.frames = 4;
    spec.rotation = MovieRotation{0, 90.0};
    EXPECT_DOUBLE_EQ(PlanMovie(Base(), {}, spec, 1)[2].camera.settings.angles.elevation, 50.0);
    spec.rotation = MovieRotation{2, -40.0};
    EXPECT_DOUBLE_EQ(PlanMovie(Base(), {}, spec, 1)[3].camera.settings.angles.roll, -30.0);
}

TEST(PlanMovie, SmoothstepEasesTheTurn) {
    MovieSpec spec;
    spec.rotation = MovieRotation{1, 100.0};
    spec.frames = 4;
    spec.easing = Easing::SmoothStep;
    // u = 1/4: 3u² − 2u³ = 0.15625.
    EXPECT_DOUBLE_EQ(PlanMovie(Base(), {}, spec, 1)[1].camera.settings.angles.azimuth,
                     10.0 + 15.625);
}

TEST(PlanMovie, TimePointsSpreadAsFloorOfIMOverN) {
    MovieSpec spec;
    spec.timePoints = std::vector<int>{4, 5, 6};
    spec.frames = 7;
    std::vector<Scene> plan = PlanMovie(Base(), {}, spec, 10);
    const int expected[7] = {4, 4, 4, 5, 5, 6, 6};  // floor(i·3/7)
    for (int i = 0; i < 7; ++i) EXPECT_EQ(plan[size_t(i)].frame, expected[i]) << i;
}

TEST(PlanMovie, DefaultsPlayASeriesAndTurnAStillVolume) {
    std::vector<Scene> series = PlanMovie(Base(), {}, MovieSpec{}, 5);
    ASSERT_EQ(series.size(), 5u);
    for (int t = 0; t < 5; ++t) EXPECT_EQ(series[size_t(t)].frame, t);
    EXPECT_DOUBLE_EQ(series[4].camera.settings.angles.azimuth, 10.0);  // no turn
    std::vector<Scene> still = PlanMovie(Base(), {}, MovieSpec{}, 1);
    ASSERT_EQ(still.size(), 360u);
    EXPECT_DOUBLE_EQ(still[90].camera.settings.angles.azimuth, 100.0);
}

TEST(PlanMovie, RotationWithTimeTakesTheLongerCount) {
    MovieSpec spec;
    spec.rotation = MovieRotation{};
    spec.timePoints = std::vector<int>{0, 1, 2};
    EXPECT_EQ(PlanMovie(Base(), {}, spec, 3).size(), 3u);
}

TEST(PlanMovie, KeyframesSetTheLengthAndTheirValues) {
    Keyframe a, b;
    a.frame = 0, a.values["camera.zoom"] = 1.0;
    b.frame = 10, b.values["camera.zoom"] = 3.0;
    std::vector<Scene> plan = PlanMovie(Base(), {a, b}, MovieSpec{}, 1);
    ASSERT_EQ(plan.size(), 11u);
    EXPECT_DOUBLE_EQ(plan[5].camera.settings.zoom, 2.0);
}

TEST(PlanMovie, RefusesToTurnALookAtCamera) {
    Scene s = Base();
    s.camera.lookAt = true;
    MovieSpec spec;
    spec.rotation = MovieRotation{};
    EXPECT_THROW(PlanMovie(s, {}, spec, 1), Error);
}

TEST(ParseTimePoints, RangesStepsAndErrorsNamingTheFlag) {
    EXPECT_EQ(ParseTimePoints("2:5", 10), (std::vector<int>{2, 3, 4, 5}));
    EXPECT_EQ(ParseTimePoints("9:0:-4", 10), (std::vector<int>{9, 5, 1}));
    EXPECT_EQ(ParseTimePoints("0:9:3", 10), (std::vector<int>{0, 3, 6, 9}));
    for (const char *bad : {"5", "1:10", "-1:2", "3:1", "0:4:0", "a:b", "1:2:3:4"}) {
        try {
            ParseTimePoints(bad, 10, "time");
            FAIL() << bad;
        } catch (const Error &e) {
            EXPECT_EQ(std::string(e.what()).rfind("time: ", 0), 0u) << e.what();
        }
    }
}

TEST(ParseRotation, AxisAndDegrees) {
    EXPECT_EQ(ParseRotation("x").axis, 0);
    EXPECT_DOUBLE_EQ(ParseRotation("x").degrees, 360.0);
    EXPECT_EQ(ParseRotation("Z:-90").axis, 2);
    EXPECT_DOUBLE_EQ(ParseRotation("Z:-90").degrees, -90.0);
    EXPECT_THROW(ParseRotation("w:90"), Error);
    EXPECT_THROW(ParseRotation("y:"), Error);
    EXPECT_THROW(ParseRotation("y:inf"), Error);
}

TEST(FramePattern, OneIntegerConversion) {
    EXPECT_EQ(FramePattern("f_%04d.png").Name(7), "f_0007.png");
    EXPECT_EQ(FramePattern("100%%_%d.png").Name(12), "100%_12.png");
    EXPECT_THROW(FramePattern("f.png"), Error);
    EXPECT_THROW(FramePattern("f_%d_%d.png"), Error);
    EXPECT_THROW(FramePattern("f_%s.png"), Error);
    EXPECT_THROW(FramePattern("f_%00004d.png"), Error);
}

TEST(MovieOutput, VideoNamesAndChecks) {
    EXPECT_TRUE(IsVideoFile("a/b.MP4"));
    EXPECT_TRUE(IsVideoFile("b.mkv"));
    EXPECT_FALSE(IsVideoFile("b.png"));
    MovieOutput out;
    out.path = "m.mp4";
    out.resume = true;
    EXPECT_THROW(CheckMovieOutput(out), Error);
    out.path = "f.gif";
    out.resume = false;
    EXPECT_THROW(CheckMovieOutput(out), Error);
    out.path = "f_%d.exr";
    out.write.bits = 16;
    EXPECT_THROW(CheckMovieOutput(out), Error);
    out.write.bits = 0;
    EXPECT_NO_THROW(CheckMovieOutput(out));
}

}  // namespace
}  // namespace fluoray
