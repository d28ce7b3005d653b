#include "serve/scene_patch.h"

#include <gtest/gtest.h>

#include "serve/http_message.h"

namespace fluoray::serve {
namespace {

using nlohmann::json;

TEST(MergePatch, ObjectsMergeAndNullRemoves) {
    json target = {{"view", {{"frame", 2}, {"fog", 0.5}}}, {"version", 1}};
    json out = MergePatch(target, {{"view", {{"fog", nullptr}, {"mode", "depth"}}}});
    EXPECT_EQ(out, json({{"view", {{"frame", 2}, {"mode", "depth"}}}, {"version", 1}}));
}

TEST(MergePatch, ArraysOfObjectsMergeByIndex) {
    json target = {{"layers", {{{"a", 1}, {"b", 2}}, {{"a", 3}}}}};
    json out = MergePatch(target, {{"layers", {json::object(), {{"a", 9}}}}});
    EXPECT_EQ(out, json({{"layers", {{{"a", 1}, {"b", 2}}, {{"a", 9}}}}}));
    // A shorter patch leaves the later elements alone.
    out = MergePatch(target, {{"layers", {{{"b", 7}}}}});
    EXPECT_EQ(out, json({{"layers", {{{"a", 1}, {"b", 7}}, {{"a", 3}}}}}));
}

TEST(MergePatch, OtherArraysAndValuesReplace) {
    json target = {{"color", {1, 0, 0}}, {"n", 1}};
    json out = MergePatch(target, {{"color", {0, 1}}, {"n", "x"}});
    EXPECT_EQ(out, json({{"color", {0, 1}}, {"n", "x"}}));
}

TEST(MergePatch, LongerArrayPatchIsRefusedNamingThePath) {
    json target = {{"layers", {{{"a", 1}}}}};
    try {
        MergePatch(target, {{"layers", {{{"a", 1}}, {{"a", 2}}}}});
        FAIL() << "expected an ApiError";
    } catch (const ApiError &e) {
        EXPECT_EQ(e.Status(), 400);
        EXPECT_EQ(e.Field(), "/layers");
    }
}

TEST(ErrorPath, FindsTheJsonPathOfParseSceneMessages) {
    EXPECT_EQ(ErrorPath("scene: /layers/0/group/channels/1/alpha: 1.5 is outside 0 to 1"),
              "/layers/0/group/channels/1/alpha");
    EXPECT_EQ(ErrorPath("scene: /bogus: unknown key"), "/bogus");
    EXPECT_EQ(ErrorPath("scene: not valid JSON"), "");
}

}  // namespace
}  // namespace fluoray::serve
