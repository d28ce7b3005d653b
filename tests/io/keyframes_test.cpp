#include "io/keyframes.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace fluoray {
namespace {

const char *kTwoKeys = R"({"version": 1, "layers": [],
  "keyframes": [
    {"frame": 0, "camera": {"azimuth": 0, "zoom": 1}, "time": 0, "tf": {"alpha": 0.2}},
    {"frame": 10, "camera": {"azimuth": 90}, "time": 5, "clip": {"hi": [1, 0.5, 1]}},
    {"frame": 20, "camera": {"zoom": 3}, "tf": {"alpha": 0.6}}
  ]})";

TEST(Keyframes, LinearInterpolationPerTrack) {
    auto keys = ParseKeyframes(kTwoKeys, "s.json");
    ASSERT_EQ(keys.size(), 3u);
    auto v = KeyframeValues(keys, 5, Easing::Linear);
    EXPECT_DOUBLE_EQ(v["camera.azimuth"], 45.0);
    EXPECT_DOUBLE_EQ(v["time"], 2.5);
    // zoom: keys at 0 (1) and 20 (3): a quarter of the way at frame 5.
    EXPECT_DOUBLE_EQ(v["camera.zoom"], 1.5);
    // alpha: keys at 0 (0.2) and 20 (0.6).
    EXPECT_NEAR(v["tf.alpha"], 0.3, 1e-12);
    // clip.hi.y: only key 10 sets it: held before and after.
    EXPECT_DOUBLE_EQ(v["clip.hi.y"], 0.5);
    auto late = KeyframeValues(keys, 30, Easing::Linear);
    EXPECT_DOUBLE_EQ(late["camera.azimuth"], 90.0);  // held after the last key
    EXPECT_DOUBLE_EQ(late["camera.zoom"], 3.0);
}

TEST(Keyframes, SmoothstepEasing) {
    EXPECT_DOUBLE_EQ(Ease(Easing::SmoothStep, 0.25), 0.15625);  // 3/16 − 2/64
    EXPECT_DOUBLE_EQ(Ease(Easing::SmoothStep, 0.5), 0.5);
    EXPECT_DOUBLE_EQ(Ease(Easing::Linear, 0.25), 0.25);
    auto keys = ParseKeyframes(kTwoKeys, "s.json");
    auto v = KeyframeValues(keys, 2.5, Easing::SmoothStep);
    EXPECT_DOUBLE_EQ(v["camera.azimuth"], 90.0 * 0.15625);
    // A key's own easing wins over the default.
    keys[0].hasEasing = true;
    keys[0].easing = Easing::Linear;
    EXPECT_DOUBLE_EQ(KeyframeValues(keys, 2.5, Easing::SmoothStep)["camera.azimuth"], 22.5);
}

TEST(Keyframes, ApplySetsTheScene) {
    Scene s;
    Group g;
    g.channels.resize(2);
    s.layers.push_back(g);
    ApplyKeyframeValues({{"camera.azimuth", 30.0},
                         {"time", 2.5},
                         {"clip.hi.y", 0.5},
                         {"tf.alpha", 0.25},
                         {"camera.zoom", 2.0}},
                        &s);
    EXPECT_EQ(s.camera.settings.angles.azimuth, 30.0);
    EXPECT_EQ(s.camera.settings.zoom, 2.0);
    EXPECT_EQ(s.frame, 3);  // rounded to the nearest time point
    for (const Channel &c : s.layers[0].channels) {
        EXPECT_EQ(c.clip.hi.y, 0.5f);
        EXPECT_EQ(c.clip.hi.x, 1.0f);
        EXPECT_EQ(c.tf.alpha, 0.25f);
    }
}

TEST(Keyframes, NoKeyframesIsEmpty) {
    EXPECT_TRUE(ParseKeyframes(R"({"version": 1})", "s.json").empty());
}

TEST(Keyframes, StrippedTextHasNoKeyframes) {
    std::string s = WithoutKeyframes(kTwoKeys, "s.json");
    EXPECT_EQ(s.find("keyframes"), std::string::npos);
    EXPECT_NE(s.find("layers"), std::string::npos);
}

void ExpectError(const std::string &text, const std::string &part) {
    try {
        ParseKeyframes(text, "s.json");
        FAIL() << "expected an error for " << text;
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).rfind("s.json: ", 0), 0u) << e.what();
    }
}

TEST(Keyframes, BadKeysAreNamed) {
    ExpectError(R"({"keyframes": [{"frame": 0, "tf": {"alpah": 1}}]})", "/keyframes/0/tf/alpah");
    ExpectError(R"({"keyframes": [{"frame": 3}, {"frame": 2}]})", "/keyframes/1/frame");
    ExpectError(R"({"keyframes": [{"camera": {}}]})", "/keyframes/0/frame");
    ExpectError(R"({"keyframes": [{"frame": 0, "tf": {"alpha": 2}}]})", "outside");
    ExpectError(R"({"keyframes": [{"frame": 0, "clip": {"lo": [0, 0]}}]})", "/keyframes/0/clip/lo");
    ExpectError(R"({"keyframes": [{"frame": 0, "easing": "cubic"}]})", "/keyframes/0/easing");
    ExpectError(R"({"keyframes": {"frame": 0}})", "/keyframes");
    ExpectError("{", "not valid JSON");
}

}  // namespace
}  // namespace fluoray
