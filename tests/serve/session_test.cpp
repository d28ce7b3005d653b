#include "serve/session.h"

#include <gtest/gtest.h>

namespace fluoray::serve {
namespace {

// Frames timed by an exact model ms = fixed + perWork · pixels · sampleRate.
FrameBudget Measured(double fixed, double perWork) {
    FrameBudget b;
    for (int side : {512, 256, 128, 384, 64})
        for (double rate : {2.0, 1.0})
            b.Record(double(side) * side, rate, fixed + perWork * side * side * rate);
    return b;
}

TEST(FrameBudget, FitsTheFixedAndProportionalParts) {
    FrameBudget b = Measured(10.0, 1e-4);
    EXPECT_NEAR(b.FixedMs(), 10.0, 1e-6);
    EXPECT_NEAR(b.MsPerWork(), 1e-4, 1e-12);
}

TEST(FrameBudget, ChoosesTheLargestPreviewThatFits) {
    FrameBudget b = Measured(10.0, 1e-4);
    const double pixels = 512.0 * 512.0, rate = 2.0;  // work 524288: 52.4 ms + 10
    // 45 ms leaves 35 for the work: full size at half the sample rate (26.2 ms).
    PreviewChoice c = b.Choose(pixels, rate, 45.0);
    EXPECT_EQ(c.scale, 1.0);
    EXPECT_EQ(c.rateFactor, 0.5);
    // 20 ms leaves 10: 3/4 at half rate is 14.7, 1/2 at full rate 13.1, 1/2 at half 6.6.
    c = b.Choose(pixels, rate, 20.0);
    EXPECT_EQ(c.scale, 0.5);
    EXPECT_EQ(c.rateFactor, 0.5);
    // A generous budget: the full frame.
    c = b.Choose(pixels, rate, 100.0);
    EXPECT_EQ(c.scale, 1.0);
    EXPECT_EQ(c.rateFactor, 1.0);
}

TEST(FrameBudget, FixedPartOverTheBudgetDoesNotShrinkThePreviewToNothing) {
    // 100 ms fixed: a 45 ms budget cannot be met; the variable part may take up to half
    // the fixed part (50 ms): full size at half rate (26.2 ms).
    FrameBudget b = Measured(100.0, 1e-4);
    PreviewChoice c = b.Choose(512.0 * 512.0, 2.0, 45.0);
    EXPECT_EQ(c.scale, 1.0);
    EXPECT_EQ(c.rateFactor, 0.5);
}

TEST(FrameBudget, OneSizeSeenIsTakenAsProportional) {
    FrameBudget b;
    b.Record(100.0 * 100.0, 1.0, 20.0);
    b.Record(100.0 * 100.0, 1.0, 20.0);
    EXPECT_EQ(b.FixedMs(), 0.0);
    EXPECT_NEAR(b.MsPerWork(), 20.0 / 1e4, 1e-12);
    FrameBudget none;
    PreviewChoice c = none.Choose(1e6, 1.0, 45.0);  // nothing measured: a first guess
    EXPECT_EQ(c.scale, 0.5);
}

}  // namespace
}  // namespace fluoray::serve
