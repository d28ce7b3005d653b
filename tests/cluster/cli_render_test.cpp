// `mpirun -np K fluoray render FILE`: the bricks composited across K ranks give the
// single-process image (DVR, MIP and meshes exactly; the bar for DVR is 1e-5 per
// component); a rank that cannot read its brick ends the job, non-zero, with its message,
// and never hangs.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <tiffio.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "cluster_test_util.h"
#include "core/brick_layout.h"
#include "core/phantom.h"
#include "io/image_io.h"
#include "io/movie_test_util.h"

namespace fluoray {
namespace {

using clustertest::RunFluoray;
using clustertest::RunFluorayRanks;
using clustertest::TestRanks;
using movietest::TempFolder;

// A 2-channel u16 phantom, z the longest axis (the first cut lies across the rays).
std::string WritePhantom(const TempFolder &dir) {
    PhantomSettings ps;
    ps.size = {24, 20, 32};
    ps.channels = 2;
    ps.nuclei = 5;
    ps.filaments = 5;
    ps.spots = 0;
    Dataset d = MakePhantom(ps);
    std::vector<const Volume *> vols;
    for (const Volume &v : d.volumes) vols.push_back(&v);
    const std::string path = dir / "cells.tif";
    movietest::WriteHyperstack(path, vols, 2, 1);
    return path;
}

void ExpectImagesEqual(const std::string &a, const std::string &b, float tolerance) {
    const Image one = ReadImage(a), many = ReadImage(b);
    ASSERT_EQ(one.width, many.width);
    ASSERT_EQ(one.height, many.height);
    float worst = 0.0f;
    for (size_t i = 0; i < one.rgba.size(); ++i)
        worst = std::max(worst, std::fabs(one.rgba[i] - many.rgba[i]));
    EXPECT_LE(worst, tolerance) << a << " vs " << b;
}

class CliRender : public testing::Test {
  protected:
    void SetUp() override {}
    // Renders `flags` in one process and across the ranks; compares the EXRs.
    void Compare(const std::string &flags, float tolerance) {
        file_ = WritePhantom(dir_);
        std::string out;
        const std::string args = "render " + file_ + " --size 24x20 --alpha 0.3 " + flags;
        ASSERT_EQ(RunFluoray(args + " -o " + dir_ / "one.exr", &out), 0) << out;
        ASSERT_EQ(RunFluorayRanks(TestRanks(), args + " -o " + dir_ / "many.exr", &out), 0) << out;
        ExpectImagesEqual(dir_ / "one.exr", dir_ / "many.exr", tolerance);
    }
    TempFolder dir_;
    std::string file_;
};

TEST_F(CliRender, DvrAcrossRanksEqualsOneProcess) {
    Compare("", 0.0f);
}

// A translucent sphere through the middle of the volume (every brick face), read by every
// rank from the OBJ file.
TEST_F(CliRender, MeshAcrossRanksIsExact) {
    // The in-process tests (RanksMarch.MeshesAreExact) cover every rank count.
    if (TestRanks() != 3) GTEST_SKIP() << "run at 3 ranks";
    const std::string obj = dir_ / "ball.obj";
    FILE *f = std::fopen(obj.c_str(), "w");
    ASSERT_TRUE(f);
    const int n = 12;
    const double pi = 3.14159265358979323846;
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j < 2 * n; ++j) {
            const double th = pi * i / n, ph = pi * j / n;
            std::fprintf(f, "v %g %g %g\n", 12.0 + 7.0 * std::sin(th) * std::cos(ph),
                         10.0 + 7.0 * std::sin(th) * std::sin(ph), 16.0 + 7.0 * std::cos(th));
        }
    auto vertex = [&](int i, int j) { return 1 + i * 2 * n + (j % (2 * n)); };
    for (int i = 0; i < n; ++i)  // no triangle with two corners on a pole
        for (int j = 0; j < 2 * n; ++j) {
            if (i + 1 < n)
                std::fprintf(f, "f %d %d %d\n", vertex(i, j), vertex(i + 1, j),
                             vertex(i + 1, j + 1));
            if (i > 0)
                std::fprintf(f, "f %d %d %d\n", vertex(i, j), vertex(i + 1, j + 1),
                             vertex(i, j + 1));
        }
    std::fclose(f);
    Compare("--mesh " + obj, 0.0f);
    std::string out;
    ASSERT_EQ(
        RunFluoray("render " + file_ + " --size 24x20 --alpha 0.3 -o " + dir_ / "plain.exr", &out),
        0)
        << out;
    EXPECT_NE(ReadImage(dir_ / "one.exr").rgba, ReadImage(dir_ / "plain.exr").rgba)
        << "the mesh is not in the picture";
}

TEST_F(CliRender, MipAcrossRanksIsExact) {
    // The in-process tests (rank_marcher_test.cpp) hold MIP exact at every rank count.
    if (TestRanks() != 2) GTEST_SKIP() << "run at 2 ranks";
    Compare("--mode mip", 0.0f);
}

// The phantom's first channel as a deflate-compressed z-stack whose last plane's
// compressed bytes are garbage: the file opens, every plane but the last decodes, so only
// the rank whose brick holds the far end of the stack fails, and only when it reads.
std::string WriteBrokenStack(const TempFolder &dir) {
    PhantomSettings ps;
    ps.size = {24, 20, 32};
    ps.channels = 1;
    ps.nuclei = 5;
    ps.spots = 0;
    const Volume v = MakePhantom(ps).volumes[0];
    const std::string path = dir / "broken.tif";
    TIFF *tif = TIFFOpen(path.c_str(), "w");
    EXPECT_TRUE(tif);
    if (!tif) return path;
    const size_t plane = size_t(v.size.x) * size_t(v.size.y) * 2;
    std::vector<uint64_t> strips;
    for (int z = 0; z < v.size.z; ++z) {
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(v.size.x));
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(v.size.y));
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 16);
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
        TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
        TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_ADOBE_DEFLATE);
        TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, uint32_t(v.size.y));
        const auto *bytes = reinterpret_cast<const uint8_t *>(v.bytes.data()) + size_t(z) * plane;
        EXPECT_GE(TIFFWriteEncodedStrip(tif, 0, const_cast<uint8_t *>(bytes), tmsize_t(plane)), 0);
        TIFFWriteDirectory(tif);
    }
    TIFFClose(tif);
    // 2. The last page's strip, found by libtiff, overwritten with bytes inflate rejects.
    tif = TIFFOpen(path.c_str(), "r");
    TIFFSetDirectory(tif, uint16_t(v.size.z - 1));
    uint64_t *offsets = nullptr, *counts = nullptr;
    TIFFGetField(tif, TIFFTAG_STRIPOFFSETS, &offsets);
    TIFFGetField(tif, TIFFTAG_STRIPBYTECOUNTS, &counts);
    const uint64_t at = offsets[0], n = counts[0];
    TIFFClose(tif);
    FILE *f = std::fopen(path.c_str(), "r+b");
    std::fseek(f, long(at), SEEK_SET);
    const std::vector<uint8_t> garbage(size_t(n), 0xFF);
    std::fwrite(garbage.data(), 1, garbage.size(), f);
    std::fclose(f);
    return path;
}

TEST_F(CliRender, UnreadableBrickEndsTheJobWithItsMessage) {
    if (TestRanks() < 2) GTEST_SKIP() << "one process: the CLI tests' broken files cover it";
    const std::string broken = WriteBrokenStack(dir_);
    std::string out;
    const int status = RunFluorayRanks(
        TestRanks(), "render " + broken + " --size 24x20 -o " + dir_ / "x.png", &out, 60);
    EXPECT_NE(status, 0) << out;
    EXPECT_NE(status, 124) << "the job hung: " << out;
    EXPECT_NE(out.find("broken.tif"), std::string::npos) << out;
    // The message of the first rank whose brick (with its ghosts) holds the last plane,
    // said once.
    if (TestRanks() > 1) {
        const std::vector<VoxelBox> bricks = SplitKd({24, 20, 32}, TestRanks());
        int first = 0;
        while (WithGhost(bricks[size_t(first)], {24, 20, 32}).hi.z < 32) ++first;
        const std::string who = "rank " + std::to_string(first) + ": ";
        EXPECT_NE(out.find(who), std::string::npos) << out;
        EXPECT_EQ(out.find(who), out.rfind(who)) << out;
    }
    EXPECT_FALSE(std::filesystem::exists(dir_ / "x.png"));
}

}  // namespace
}  // namespace fluoray
