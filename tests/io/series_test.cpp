// File series: names parsed into time, channel and plane fields; series assembled from
// NRRD members written here (so only the series logic is under test); the real series of
// the shared data (bigdataprocessor2 microglia time points, BSD-style EMBL licence;
// scifio Leica per-plane files, BSD-2-Clause).
#include "io/series.h"

#include <gtest/gtest.h>

#include "io/format.h"
#include "io/io_test_util.h"
#include "shared_data.h"

namespace fluoray {
namespace {

using testing::ThrowsWith;

TEST(Series, NamePatterns) {
    EXPECT_EQ(SeriesPattern("embryo_T001.tif"), "embryo_T###.tif");
    EXPECT_EQ(SeriesPattern("volume--C00--T84.tif"), "volume--C##--T##.tif");
    EXPECT_EQ(SeriesPattern("cells_t0001.tif"), "cells_t####.tif");
    EXPECT_EQ(SeriesPattern("leica_stack_Series014_z000_ch00.tif"),
              "leica_stack_Series014_z###_ch##.tif");
    // Ids not followed by digits are text.
    EXPECT_EQ(SeriesPattern("s_1_t_1_c_1_z_1.ome.tiff"), "");
    EXPECT_EQ(SeriesPattern("neubias_xyzc_16bit__dna.tif"), "");
}

// A 2x2x1 u8 NRRD whose voxels are all `value`.
void WriteNrrd(const std::string &path, int value, int nx = 2) {
    std::string header = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: " + std::to_string(nx) +
                         " 2 1\nencoding: raw\n\n";
    testing::WriteFile(path,
                       testing::Concat(header, testing::Bytes(size_t(nx) * 2, uint8_t(value))));
}

TEST(Series, TimeSeriesSortsNumerically) {
    testing::TempDir dir;
    // 1, 2, 10: sorted as numbers, not as text ("10" < "2").
    WriteNrrd(dir / "vol_T10.nrrd", 30);
    WriteNrrd(dir / "vol_T2.nrrd", 20);
    WriteNrrd(dir / "vol_T1.nrrd", 10);
    WriteNrrd(dir / "other_T1.nrrd", 99);  // another series: ignored
    Dataset d = ReadDataset(dir / "vol_T2.nrrd");
    ASSERT_EQ(d.info.frames, 3);
    ASSERT_EQ(d.info.channels, 1);
    EXPECT_EQ(d.At(0, 0).Value(1, 1, 0), 10.0f);
    EXPECT_EQ(d.At(0, 1).Value(1, 1, 0), 20.0f);
    EXPECT_EQ(d.At(0, 2).Value(1, 1, 0), 30.0f);
    EXPECT_EQ(d.At(0, 2).dataMax, 30.0f);
    // series = false: the one file.
    ReadOptions o;
    o.series = false;
    Dataset one = ReadDataset(dir / "vol_T2.nrrd", o);
    EXPECT_EQ(one.info.frames, 1);
    EXPECT_EQ(one.At(0, 0).Value(0, 0, 0), 20.0f);
}

TEST(Series, PlanesAndChannels) {
    testing::TempDir dir;
    for (int z = 0; z < 3; ++z)
        for (int c = 0; c < 2; ++c) {
            char name[64];
            std::snprintf(name, sizeof name, "s_z%03d_ch%02d.nrrd", z, c);
            WriteNrrd(dir / name, 10 * c + z);
        }
    Dataset d = ReadDataset(dir / "s_z001_ch01.nrrd");
    ASSERT_EQ(d.info.size, glm::ivec3(2, 2, 3));
    ASSERT_EQ(d.info.channels, 2);
    ASSERT_EQ(d.info.frames, 1);
    for (int c = 0; c < 2; ++c)
        for (int z = 0; z < 3; ++z) EXPECT_EQ(d.At(c, 0).Value(1, 0, z), float(10 * c + z));
}

TEST(Series, MissingOrMismatchedMemberSaysWhich) {
    testing::TempDir dir;
    WriteNrrd(dir / "a_T1_C1.nrrd", 1);
    WriteNrrd(dir / "a_T1_C2.nrrd", 2);
    WriteNrrd(dir / "a_T2_C1.nrrd", 3);
    EXPECT_TRUE(
        ThrowsWith([&] { ReadDataset(dir / "a_T1_C1.nrrd"); }, "series member missing: T=2 C=2"));
    WriteNrrd(dir / "b_T1.nrrd", 1);
    WriteNrrd(dir / "b_T2.nrrd", 1, 3);
    EXPECT_TRUE(ThrowsWith([&] { ReadDataset(dir / "b_T1.nrrd"); },
                           "b_T2.nrrd: differs from the series' first member"));
}

TEST(Series, RealSeriesOfTheSharedData) {
    std::string data = testing::DataDir();
    if (data.empty()) FLUORAY_SKIP_WITHOUT_SHARED("FLUORAY_DATA_DIR (shared/data) absent");
    // MANIFEST: 3 time points (T84, T105, T122) of 58x110x191 (ZYX) uint16.
    Dataset t = ReadDataset(data + "/bdp2_microglia_series/volume--C00--T105.tif");
    EXPECT_EQ(t.info.size, glm::ivec3(191, 110, 58));
    EXPECT_EQ(t.info.frames, 3);
    EXPECT_EQ(t.info.channels, 1);
    EXPECT_EQ(t.info.type, VoxelType::U16);
    // MANIFEST: value ranges [4..109], [4..108], [4..119] in T order.
    EXPECT_EQ(t.At(0, 0).dataMax, 109.0f);
    EXPECT_EQ(t.At(0, 1).dataMax, 108.0f);
    EXPECT_EQ(t.At(0, 2).dataMax, 119.0f);
    // MANIFEST: 3 planes of 256x256 uint8.
    Dataset z = ReadDataset(data + "/scifio_leica_stack/leica_stack_Series014_z000_ch00.tif");
    EXPECT_EQ(z.info.size, glm::ivec3(256, 256, 3));
    EXPECT_EQ(z.info.channels, 1);
    EXPECT_EQ(z.info.frames, 1);
    EXPECT_EQ(z.info.type, VoxelType::U8);
}

}  // namespace
}  // namespace fluoray
