// Data files as brick sources (io/brick_file.h): every brick equals the same box of the
// whole file read by ReadDataset, for each page layout the TIFF case reads differently.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>

#include "core/brick_layout.h"
#include "core/error.h"
#include "io/brick_file.h"
#include "shared_data.h"
#include "test_util.h"

using namespace fluoray;
using fluoray::test::PageSpec;
using fluoray::test::TempDir;

namespace {

// Every box of a few layouts (and some random boxes) against the whole read.
void ExpectBricksEqualWholeRead(const std::string &path, int channel = 0, int frame = 0) {
    ReadOptions options;
    options.series = false;
    const Dataset whole = ReadDataset(path, options);
    const Volume &v = whole.At(channel, frame);
    std::shared_ptr<BrickSource> src = OpenFileBrickSource(path, options, channel, frame);
    ASSERT_TRUE(src) << path;
    const VolumeHeader &h = src->Header();
    EXPECT_EQ(h.size, v.size);
    EXPECT_EQ(h.type, v.type);
    EXPECT_EQ(h.spacing, v.spacing);
    EXPECT_EQ(h.unit, v.unit);
    EXPECT_EQ(h.headerMax, v.headerMax);
    VolumeHeader measured = h;
    MeasureRange(*src, &measured, 1 << 16);
    EXPECT_EQ(measured.dataMin, v.dataMin);
    EXPECT_EQ(measured.dataMax, v.dataMax);
    std::mt19937 rng(7);
    std::vector<VoxelBox> boxes = RegularBricks(v.size, {7, 5, 3});
    for (VoxelBox b : SplitKd(v.size, 3)) boxes.push_back(b);
    for (int i = 0; i < 20; ++i) {
        VoxelBox b;
        for (int a = 0; a < 3; ++a) {
            std::uniform_int_distribution<int> d(0, v.size[a] - 1);
            int p = d(rng), q = d(rng);
            b.lo[a] = std::min(p, q), b.hi[a] = std::max(p, q) + 1;
        }
        boxes.push_back(b);
    }
    const size_t vb = VoxelBytes(v.type);
    for (const VoxelBox &b : boxes) {
        Volume got = src->Read(b);
        ASSERT_EQ(got.size, b.Size());
        ASSERT_EQ(got.type, v.type);
        Volume want = CopyBox(v, b);
        ASSERT_EQ(std::memcmp(got.bytes.data(), want.bytes.data(), got.VoxelCount() * vb), 0)
            << path << " " << BoxText(b);
    }
    EXPECT_THROW(src->Read({glm::ivec3(0), v.size + 1}), Error);
}

template <typename T>
std::vector<uint8_t> Plane(int w, int h, int z, int c) {
    std::vector<uint8_t> bytes(size_t(w) * h * sizeof(T));
    T *p = reinterpret_cast<T *>(bytes.data());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            p[size_t(y) * w + x] =
                T((x * 13 + y * 7 + z * 31 + c * 101) % 251 + (sizeof(T) > 1 ? 9 * x : 0));
    return bytes;
}

}  // namespace

TEST(TiffBrickSource, EqualsTheWholeReadForEveryPageLayout) {
    TempDir dir;
    struct Layout {
        const char *name;
        int bits, format, compression, rowsPerStrip, tile;
    };
    const Layout layouts[] = {
        {"u8 strips", 8, SAMPLEFORMAT_UINT, COMPRESSION_NONE, 3, 0},
        {"u16 one strip", 16, SAMPLEFORMAT_UINT, COMPRESSION_NONE, 0, 0},
        {"u16 deflate", 16, SAMPLEFORMAT_UINT, COMPRESSION_ADOBE_DEFLATE, 4, 0},
        {"u16 tiles", 16, SAMPLEFORMAT_UINT, COMPRESSION_NONE, 0, 16},
        {"f32 strips", 32, SAMPLEFORMAT_IEEEFP, COMPRESSION_NONE, 2, 0},
    };
    for (const Layout &l : layouts) {
        const int w = 37, h = 23, nz = 9;
        std::vector<PageSpec> pages;
        for (int z = 0; z < nz; ++z) {
            PageSpec p;
            p.width = w, p.height = h, p.bits = l.bits, p.sampleFormat = l.format;
            p.compression = l.compression, p.rowsPerStrip = l.rowsPerStrip, p.tile = l.tile;
            p.data = l.bits == 8    ? Plane<uint8_t>(w, h, z, 0)
                     : l.bits == 16 ? Plane<uint16_t>(w, h, z, 0)
                                    : Plane<float>(w, h, z, 0);
            pages.push_back(p);
        }
        const std::string path =
            dir.Path(std::string("stack") + std::to_string(l.bits) + "_" +
                     std::to_string(l.compression) + "_" + std::to_string(l.tile) + ".tif");
        fluoray::test::WriteTiff(path, pages);
        SCOPED_TRACE(l.name);
        ExpectBricksEqualWholeRead(path);
    }
}

TEST(TiffBrickSource, HyperstackChannelsAndTimePoints) {
    TempDir dir;
    const int w = 19, h = 11, nz = 5, nc = 2, nt = 3;
    std::vector<PageSpec> pages;
    for (int t = 0; t < nt; ++t)
        for (int z = 0; z < nz; ++z)
            for (int c = 0; c < nc; ++c) {
                PageSpec p;
                p.width = w, p.height = h, p.bits = 16, p.rowsPerStrip = 4;
                p.data = Plane<uint16_t>(w, h, z + 7 * t, c);
                if (pages.empty())
                    p.description =
                        "ImageJ=1.54f\nimages=30\nchannels=2\nslices=5\nframes=3\n"
                        "hyperstack=true\nspacing=2.5\nunit=micron\nmin=0\nmax=4095\n";
                p.xResolution = p.yResolution = 4.0f;
                p.resolutionUnit = RESUNIT_NONE;
                pages.push_back(p);
            }
    const std::string path = dir.Path("hyper.tif");
    fluoray::test::WriteTiff(path, pages);
    for (int t = 0; t < nt; ++t)
        for (int c = 0; c < nc; ++c) ExpectBricksEqualWholeRead(path, c, t);
    EXPECT_THROW(OpenFileBrickSource(path, ReadOptions{}, 2, 0), Error);
    EXPECT_THROW(OpenFileBrickSource(path, ReadOptions{}, 0, 3), Error);
}

namespace {

// A NRRD of `header` lines (the blank line after them added) and `samples` attached.
void WriteNrrd(const std::string &path, const std::string &header,
               const std::vector<uint8_t> &samples) {
    std::vector<uint8_t> bytes(header.begin(), header.end());
    bytes.push_back('\n');  // ends the last line
    bytes.push_back('\n');  // the blank line before the data
    bytes.insert(bytes.end(), samples.begin(), samples.end());
    fluoray::test::WriteFileBytes(path, bytes);
}

// n samples of `bytesPer` bytes: sample i = (i·37 + i/7) mod 2^(8·bytesPer) - wrapping
// patterns that differ between neighbours along every axis.
std::vector<uint8_t> Samples(size_t n, int bytesPer, bool bigEndian) {
    std::vector<uint8_t> b;
    for (size_t i = 0; i < n; ++i) {
        const uint64_t v = i * 37 + i / 7 + (bytesPer > 1 ? i * 2011 : 0);
        for (int k = 0; k < bytesPer; ++k)
            b.push_back(uint8_t(v >> (8 * (bigEndian ? bytesPer - 1 - k : k))));
    }
    return b;
}

}  // namespace

TEST(NrrdBrickSource, EqualsTheWholeReadForEachLayout) {
    TempDir dir;
    const size_t n = 19 * 13 * 9;
    // u16 little and big endian, attached.
    WriteNrrd(dir.Path("le.nrrd"),
              "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 19 13 9\nendian: little\n"
              "encoding: raw\nspacings: 0.5 0.25 2",
              Samples(n, 2, false));
    WriteNrrd(dir.Path("be.nrrd"),
              "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 19 13 9\nendian: big\nencoding: raw",
              Samples(n, 2, true));
    // int16 (stored offset to u16) and float (f32 range measured).
    WriteNrrd(dir.Path("i16.nrrd"),
              "NRRD0004\ntype: short\ndimension: 3\nsizes: 19 13 9\nendian: little\n"
              "encoding: raw",
              Samples(n, 2, false));
    WriteNrrd(dir.Path("f64.nrrd"),
              "NRRD0004\ntype: double\ndimension: 3\nsizes: 19 13 9\nendian: little\n"
              "encoding: raw",
              Samples(n, 8, false));
    for (const char *f : {"le.nrrd", "be.nrrd", "i16.nrrd", "f64.nrrd"}) {
        SCOPED_TRACE(f);
        ExpectBricksEqualWholeRead(dir.Path(f));
    }
    // Detached, with line and byte skips: the data after two lines and 5 bytes.
    {
        std::vector<uint8_t> data = {'a', '\n', 'b', '\n', 'J', 'U', 'N', 'K', '!'};
        const std::vector<uint8_t> s = Samples(n, 1, false);
        data.insert(data.end(), s.begin(), s.end());
        fluoray::test::WriteFileBytes(dir.Path("d.raw"), data);
        const std::string h =
            "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 19 13 9\nencoding: raw\n"
            "line skip: 2\nbyte skip: 5\ndata file: d.raw\n";
        fluoray::test::WriteFileBytes(dir.Path("d.nhdr"), std::vector<uint8_t>(h.begin(), h.end()));
        SCOPED_TRACE("d.nhdr");
        ExpectBricksEqualWholeRead(dir.Path("d.nhdr"));
    }
    // Interleaved channels (a leading vector axis: x strides over both) and time points.
    WriteNrrd(dir.Path("c.nrrd"),
              "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 2 19 13 9\n"
              "kinds: vector domain domain domain\nencoding: raw",
              Samples(2 * n, 1, false));
    WriteNrrd(dir.Path("t.nrrd"),
              "NRRD0004\ntype: uint16\ndimension: 4\nsizes: 19 13 9 3\n"
              "kinds: domain domain domain time\nendian: little\nencoding: raw",
              Samples(3 * n, 2, false));
    for (int c = 0; c < 2; ++c) ExpectBricksEqualWholeRead(dir.Path("c.nrrd"), c, 0);
    for (int t = 0; t < 3; ++t) ExpectBricksEqualWholeRead(dir.Path("t.nrrd"), 0, t);
    EXPECT_THROW(OpenFileBrickSource(dir.Path("c.nrrd"), ReadOptions{}, 2, 0), Error);
    EXPECT_THROW(OpenFileBrickSource(dir.Path("t.nrrd"), ReadOptions{}, 0, 3), Error);
    // A truncated file is refused at open, naming it.
    WriteNrrd(dir.Path("short.nrrd"),
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 19 13 9\nencoding: raw",
              Samples(n - 1, 1, false));
    try {
        OpenFileBrickSource(dir.Path("short.nrrd"), ReadOptions{});
        ADD_FAILURE() << "a truncated NRRD opened";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("short.nrrd"), std::string::npos) << e.what();
    }
}

TEST(BrickFile, OtherFormatsFallBackToTheWholeRead) {
    TempDir dir;
    const std::string path = dir.Path("v.nrrd");
    {
        // ASCII NRRD: no brick reader (only raw NRRD has one).
        std::string header =
            "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 3 2\nencoding: ascii\n\n";
        for (int i = 0; i < 24; ++i) header += std::to_string(i * 10) + " ";
        fluoray::test::WriteFileBytes(path, std::vector<uint8_t>(header.begin(), header.end()));
    }
    EXPECT_FALSE(OpenFileBrickSource(path, ReadOptions{}));
    std::shared_ptr<BrickSource> src = OpenBrickSource(path, ReadOptions{});
    ASSERT_TRUE(src->Resident());
    Volume b = src->Read({{1, 1, 1}, {3, 3, 2}});
    EXPECT_EQ(b.Value(0, 0, 0), float((1 + 4 * 1 + 12 * 1) * 10));
    EXPECT_THROW(OpenBrickSource(dir.Path("missing.tif"), ReadOptions{}), Error);
}

TEST(BrickFile, RealTiffsEqualTheWholeRead) {
    const std::string data = FLUORAY_DATA_DIR;
    const char *files[] = {"neubias_xyzc_16bit__dna_conf_wf.tif",
                           "neubias_xyz_8bit__nuclei_autothresh.tif", "stardist_img3d.tif",
                           "bdp2_microglia_series/volume--C00--T84.tif"};
    if (!std::filesystem::exists(data + "/" + files[0]))
        FLUORAY_SKIP_WITHOUT_SHARED("shared data absent: " << data);
    int opened = 0;
    for (const char *f : files) {
        SCOPED_TRACE(f);
        const std::string path = data + "/" + f;
        ReadOptions one;
        one.series = false;
        if (!OpenFileBrickSource(path, one)) continue;  // a layout without a brick reader
        ++opened;
        const Dataset whole = ReadDataset(path, one);
        for (int c = 0; c < whole.info.channels; ++c) {
            std::shared_ptr<BrickSource> src = OpenFileBrickSource(path, one, c, 0);
            const Volume &v = whole.At(c, 0);
            ASSERT_EQ(src->Header().size, v.size);
            EXPECT_EQ(src->Header().spacing, v.spacing);
            for (const VoxelBox &b : SplitKd(v.size, 5)) {
                Volume got = src->Read(b), want = CopyBox(v, b);
                ASSERT_EQ(std::memcmp(got.bytes.data(), want.bytes.data(),
                                      got.VoxelCount() * VoxelBytes(v.type)),
                          0)
                    << BoxText(b);
            }
        }
    }
    EXPECT_EQ(opened, 4);  // ImageJ hyperstack and stack, deflate and LZW pages
}
