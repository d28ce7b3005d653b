#include "io/lazy_dataset.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/frame_cache.h"
#include "io/movie_test_util.h"
#include "shared_data.h"

namespace fluoray {
namespace {

using movietest::TempFolder;

const glm::ivec3 kSize{24, 20, 8};

std::string DataDir() {
    return FLUORAY_DATA_DIR;
}

void ExpectSameVolume(const Volume &a, const Volume &b, const std::string &what) {
    EXPECT_EQ(a.size, b.size) << what;
    EXPECT_EQ(a.type, b.type) << what;
    EXPECT_EQ(a.spacing, b.spacing) << what;
    EXPECT_TRUE(a.bytes == b.bytes) << what << ": voxels differ";
    EXPECT_EQ(a.dataMin, b.dataMin) << what;
    EXPECT_EQ(a.dataMax, b.dataMax) << what;
    EXPECT_EQ(a.headerMax, b.headerMax) << what;
    EXPECT_EQ(a.headerMaxHolds, b.headerMaxHolds) << what;
}

// Every frame the lazy reader gives equals the whole-file reader's (ReadDataset).
void ExpectSameAsReadDataset(const std::string &path, const char *kind) {
    auto lazy = LazyDataset::Open(path);
    Dataset whole = ReadDataset(path);
    EXPECT_STREQ(lazy->Kind(), kind);
    const DatasetInfo &a = lazy->Info(), &b = whole.info;
    EXPECT_EQ(a.size, b.size);
    EXPECT_EQ(a.channels, b.channels);
    EXPECT_EQ(a.frames, b.frames);
    EXPECT_EQ(a.type, b.type);
    EXPECT_EQ(a.spacing, b.spacing);
    EXPECT_EQ(a.unit, b.unit);
    EXPECT_EQ(a.spacingFromFile, b.spacingFromFile);
    EXPECT_EQ(lazy->FrameBytes(),
              uint64_t(b.size.x) * b.size.y * b.size.z * b.channels * VoxelBytes(b.type));
    for (int t = 0; t < a.frames; ++t) {
        std::vector<Volume> f = lazy->ReadFrame(t);
        ASSERT_EQ(int(f.size()), b.channels);
        for (int c = 0; c < b.channels; ++c)
            ExpectSameVolume(f[size_t(c)], whole.At(c, t),
                             path + " t=" + std::to_string(t) + " c=" + std::to_string(c));
    }
}

TEST(LazyDataset, SeriesFramesEqualReadDataset) {
    TempFolder dir;
    auto files = movietest::WriteSeries(dir.Path(), "cells", kSize, 2, 4, 4095.0);
    ExpectSameAsReadDataset(files[0], "series");
    ExpectSameAsReadDataset(files[2], "series");  // any member stands for the series
}

TEST(LazyDataset, HyperstackFramesEqualReadDataset) {
    TempFolder dir;
    std::vector<Dataset> frames;
    std::vector<const Volume *> vols;
    for (int t = 0; t < 5; ++t) frames.push_back(movietest::BleachingPhantom(kSize, 2, t));
    for (const Dataset &d : frames)
        for (const Volume &v : d.volumes) vols.push_back(&v);
    const std::string path = dir / "fourd.tif";
    movietest::WriteHyperstack(path, vols, 2, 5);
    ExpectSameAsReadDataset(path, "tiff-frames");
    // And it is the phantom that was written.
    auto lazy = LazyDataset::Open(path);
    EXPECT_TRUE(lazy->ReadFrame(3)[1].bytes == frames[3].volumes[1].bytes);
}

TEST(LazyDataset, RawNrrdFramesEqualReadDataset) {
    TempFolder dir;
    // Two interleaved channels (a leading vector axis), then three time points; u16.
    const char *files[][2] = {
        {"c.nrrd", "sizes: 2 11 7 5\nkinds: vector domain domain domain\nspacings: nan 0.5 0.5 2"},
        {"t.nrrd", "sizes: 11 7 5 3\nkinds: domain domain domain time\nspacings: 0.5 0.5 2 1"}};
    for (const auto &[name, axes] : files) {
        const std::string path = dir / name;
        {
            std::ofstream f(path, std::ios::binary);
            f << "NRRD0004\ntype: uint16\ndimension: 4\n"
              << axes << "\nendian: little\nencoding: raw\n\n";
            for (uint32_t i = 0; i < 11 * 7 * 5 * 3; ++i) {
                const uint16_t v = uint16_t(i * 97 % 4001);
                f.write(reinterpret_cast<const char *>(&v), 2);
            }
        }
        ExpectSameAsReadDataset(path, "nrrd-frames");
    }
}

TEST(LazyDataset, OpenReadsOnlyTheFirstFile) {
    // A corrupt later time point does not stop the opening, and reading it names the
    // file and the time point.
    TempFolder dir;
    auto files = movietest::WriteSeries(dir.Path(), "cells", kSize, 1, 5);
    std::filesystem::resize_file(files[3], 300);
    auto lazy = LazyDataset::Open(files[0]);
    EXPECT_EQ(lazy->Frames(), 5);
    EXPECT_NO_THROW(lazy->ReadFrame(2));
    try {
        lazy->ReadFrame(3);
        FAIL() << "expected an error";
    } catch (const Error &e) {
        std::string m = e.what();
        EXPECT_EQ(m.rfind(files[3], 0), 0u) << m;
        EXPECT_NE(m.find("time point 3"), std::string::npos) << m;
    }
    EXPECT_NO_THROW(lazy->ReadFrame(4));
}

TEST(LazyDataset, MissingSeriesMemberIsNamed) {
    // Channels in separate files (BigDataProcessor's naming): a hole in the grid.
    TempFolder dir;
    for (int t = 0; t < 3; ++t) {
        Dataset d = movietest::BleachingPhantom(kSize, 2, t);
        for (int c = 0; c < 2; ++c) {
            if (t == 1 && c == 1) continue;  // missing
            std::string p =
                dir / ("volume--C0" + std::to_string(c) + "--T" + std::to_string(t) + ".tif");
            movietest::WriteHyperstack(p, {&d.volumes[size_t(c)]}, 1, 1);
        }
    }
    auto lazy = LazyDataset::Open(dir / "volume--C00--T0.tif");
    EXPECT_EQ(lazy->Channels(), 2);
    EXPECT_EQ(lazy->Frames(), 3);
    EXPECT_NO_THROW(lazy->ReadFrame(0));
    try {
        lazy->ReadFrame(1);
        FAIL() << "expected an error";
    } catch (const Error &e) {
        std::string m = e.what();
        EXPECT_NE(m.find("T=1 C=1"), std::string::npos) << m;
        EXPECT_NE(m.find("time point 1"), std::string::npos) << m;
    }
    // Frame 2's two files are assembled as two channels.
    Dataset d2 = movietest::BleachingPhantom(kSize, 2, 2);
    std::vector<Volume> f2 = lazy->ReadFrame(2);
    EXPECT_TRUE(f2[0].bytes == d2.volumes[0].bytes);
    EXPECT_TRUE(f2[1].bytes == d2.volumes[1].bytes);
}

TEST(LazyDataset, FixRangeHoldsTheReferenceMaximum) {
    TempFolder dir;
    auto files = movietest::WriteSeries(dir.Path(), "cells", kSize, 2, 12);  // no max= stated
    auto lazy = LazyDataset::Open(files[0]);
    std::vector<Volume> first = lazy->ReadFrame(0);
    // The brightest voxel of time point 0, per channel, found by scanning.
    float max0[2] = {0, 0};
    for (int c = 0; c < 2; ++c)
        for (size_t i = 0; i < first[size_t(c)].VoxelCount(); ++i)
            max0[c] = std::max(max0[c], float(first[size_t(c)].Data<uint16_t>()[i]));
    std::vector<Volume> before = lazy->ReadFrame(11);
    lazy->FixRange(first);
    std::vector<Volume> after = lazy->ReadFrame(11);
    for (int c = 0; c < 2; ++c) {
        // Bleached: dimmer than time point 0, so without the fix its own max is used.
        ASSERT_LT(before[size_t(c)].dataMax, max0[c]);
        EXPECT_EQ(MaxValue(before[size_t(c)]), before[size_t(c)].dataMax);
        EXPECT_EQ(MaxValue(after[size_t(c)]), max0[c]);
        EXPECT_EQ(ScalarScale(after[size_t(c)]), 65535.0f / max0[c]);
    }
}

TEST(LazyDataset, CacheOverASeriesReadsAheadWithinBudget) {
    TempFolder dir;
    auto files = movietest::WriteSeries(dir.Path(), "cells", kSize, 2, 20);
    auto lazy = LazyDataset::Open(files[0]);
    const uint64_t fb = lazy->FrameBytes();
    const uint64_t budget = 3 * fb;
    FrameCache cache(
        lazy->Frames(), [&](int t) { return lazy->ReadFrame(t); }, budget, fb);
    for (int t = 0; t < 20; ++t) {
        std::vector<int> next;
        for (int k = t + 1; k < 20; ++k) next.push_back(k);
        cache.SetSchedule(next);
        FramePtr f = cache.Get(t);
        ReadOptions one;
        one.series = false;
        EXPECT_TRUE(f->volumes[1].bytes == ReadDataset(files[size_t(t)], one).volumes[1].bytes)
            << t;
        // Let the read-ahead thread catch up now and then (an event, not a timing).
        if (t % 5 == 0)
            for (int i = 0; i < 400 && cache.Stats().readAheadLoads < uint64_t(t + 1); ++i)
                std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    FrameCacheStats s = cache.Stats();
    EXPECT_GT(s.readAheadUsed, 0u);
    EXPECT_LE(s.peakBytes, budget + fb);
}

TEST(LazyDataset, MissingFileIsAnError) {
    try {
        LazyDataset::Open("/nonexistent/cells_T00.tif");
        FAIL();
    } catch (const Error &e) {
        EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/cells_T00.tif: ", 0), 0u);
    }
}

// Real data (MANIFEST.tsv): bigdataprocessor2's microglia series (BSD-style, EMBL) and
// napari-stress's oil-droplet time-lapse (BSD-3-Clause).
TEST(LazyDataset, RealMicrogliaSeries) {
    std::string p = DataDir() + "/bdp2_microglia_series/volume--C00--T84.tif";
    if (!std::filesystem::exists(p)) FLUORAY_SKIP_WITHOUT_SHARED(p << " absent");
    ExpectSameAsReadDataset(p, "series");
    EXPECT_EQ(LazyDataset::Open(p)->Frames(), 3);
}

TEST(LazyDataset, RealHyperstackTimeLapse) {
    std::string p = DataDir() + "/napari-stress_ExampleTifSequence.tif";
    if (!std::filesystem::exists(p)) FLUORAY_SKIP_WITHOUT_SHARED(p << " absent");
    ExpectSameAsReadDataset(p, "tiff-frames");
    auto lazy = LazyDataset::Open(p);
    EXPECT_EQ(lazy->Frames(), 21);
    EXPECT_EQ(lazy->Info().size, glm::ivec3(31, 30, 16));
}

}  // namespace
}  // namespace fluoray
