#include "api/auto_contrast.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace fluoray {
namespace {

TEST(PercentileWindow, CutsThePercentFromEachEnd) {
    // 100 voxels in bins 0..99 (one each): 5 % cuts five from each end.
    std::vector<uint64_t> h(kHistogramBins, 0);
    for (int b = 0; b < 100; ++b) h[size_t(b)] = 1;
    ContrastWindow w = PercentileWindow(h, 5.0);
    EXPECT_FLOAT_EQ(w.low, 5.0f / kHistogramBins);    // rank 6 → bin 5, its lower edge
    EXPECT_FLOAT_EQ(w.high, 95.0f / kHistogramBins);  // rank 95 → bin 94, its upper edge
    ContrastWindow all = PercentileWindow(h, 0.0);
    EXPECT_FLOAT_EQ(all.low, 0.0f);
    EXPECT_FLOAT_EQ(all.high, 100.0f / kHistogramBins);
    EXPECT_THROW(PercentileWindow(h, 50.0), Error);
    EXPECT_THROW(PercentileWindow(h, -1.0), Error);
    ContrastWindow empty = PercentileWindow(std::vector<uint64_t>(kHistogramBins, 0), 1.0);
    EXPECT_FLOAT_EQ(empty.low, 0.0f);
    EXPECT_FLOAT_EQ(empty.high, 1.0f);
}

TEST(ScaledValueHistogram, SixteenBitValuesAreScaledByTheMaxValue) {
    // A u16 volume whose header states 65535 for data that reach 7480: v = raw/65535.
    Volume v(glm::ivec3(4, 1, 1), VoxelType::U16);
    uint16_t *d = v.Data<uint16_t>();
    d[0] = 0, d[1] = 100, d[2] = 7000, d[3] = 7480;
    v.ComputeRange();
    v.headerMax = 65535.0f;
    std::vector<uint64_t> h = ScaledValueHistogram(v);
    ASSERT_EQ(h.size(), size_t(kHistogramBins));
    // bin = floor(raw/65535 · 4096): 0, 6.25, 437.5, 467.5.
    EXPECT_EQ(h[0], 1u);
    EXPECT_EQ(h[6], 1u);
    EXPECT_EQ(h[437], 1u);
    EXPECT_EQ(h[467], 1u);
    // Without a header maximum the data's maximum is the scale: 7480 → v = 1 (the
    // last bin), 7000 → 7000/7480 · 4096 = 3833.2.
    v.headerMax = 0.0f;
    h = ScaledValueHistogram(v);
    EXPECT_EQ(h[4095], 1u);
    EXPECT_EQ(h[3833], 1u);
}

TEST(ApplyContrastWindow, SetsLowAndOffset) {
    TransferFunction tf;
    ApplyContrastWindow({0.1f, 0.3f}, &tf);
    EXPECT_FLOAT_EQ(tf.low, 0.1f);
    EXPECT_FLOAT_EQ(tf.offset, 0.3f);
    EXPECT_FLOAT_EQ(tf.high, TransferFunction{}.high);
    EXPECT_FLOAT_EQ(tf.gamma3d, TransferFunction{}.gamma3d);
}

}  // namespace
}  // namespace fluoray
