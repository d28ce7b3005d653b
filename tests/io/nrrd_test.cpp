// NRRD reader: synthetic files written here in each encoding and layout, read back voxel
// by voxel against the values written; bad headers and data give errors that say why.
#include "io/nrrd.h"

#include <cmath>

#include <gtest/gtest.h>

#include "io/io_test_util.h"

namespace fluoray {
namespace {

using testing::Bytes;
using testing::ThrowsWith;

// u16 ramp of a 4x3x2 grid: v = 1000 + x + 10y + 100z.
Bytes RampU16(bool bigEndian) {
    Bytes b;
    for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 4; ++x) {
                uint64_t v = 1000 + x + 10 * y + 100 * z;
                bigEndian ? testing::PutBe(&b, v, 2) : testing::PutLe(&b, v, 2);
            }
    return b;
}

void ExpectRamp(const Volume &v, int offset = 0) {
    ASSERT_EQ(v.size, glm::ivec3(4, 3, 2));
    ASSERT_EQ(v.type, VoxelType::U16);
    for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 4; ++x)
                ASSERT_EQ(v.Value(x, y, z), float(1000 + x + 10 * y + 100 * z + offset))
                    << x << "," << y << "," << z;
}

TEST(Nrrd, RawAttachedSpaceDirections) {
    testing::TempDir dir;
    std::string header =
        "NRRD0004\n# a comment\ntype: unsigned short\ndimension: 3\nsizes: 4 3 2\n"
        "space dimension: 3\nspace directions: (0.5,0,0) (0,0.3,0.4) (0,0,2)\n"
        "space units: \"microns\" \"microns\" \"microns\"\nendian: little\nencoding: raw\n"
        "note:=hello\n\n";
    testing::WriteFile(dir / "a.nrrd", testing::Concat(header, RampU16(false)));
    Dataset d = ReadNrrd(dir / "a.nrrd");
    EXPECT_EQ(d.info.format, "nrrd");
    EXPECT_EQ(d.info.channels, 1);
    EXPECT_EQ(d.info.frames, 1);
    ExpectRamp(d.At(0, 0));
    // Vector lengths: |(0,0.3,0.4)| = 0.5.
    EXPECT_DOUBLE_EQ(d.info.spacing.x, 0.5);
    EXPECT_DOUBLE_EQ(d.info.spacing.y, 0.5);
    EXPECT_DOUBLE_EQ(d.info.spacing.z, 2.0);
    EXPECT_TRUE(d.info.spacingFromFile);
    EXPECT_EQ(d.At(0, 0).dataMin, 1000.0f);
    EXPECT_EQ(d.At(0, 0).dataMax, 1000.0f + 3 + 20 + 100);
}

TEST(Nrrd, GzipBigEndianSignedIsOffset) {
    testing::TempDir dir;
    // int16 values -3..+3 stored big-endian; storage adds 32768.
    Bytes raw;
    for (int i = 0; i < 8; ++i) testing::PutBe(&raw, uint16_t(int16_t(i - 3)), 2);
    std::string header =
        "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nendian: big\nencoding: gzip\n"
        "spacings: 1.5 2.5 3.5\nunits: \"mm\" \"mm\" \"mm\"\n\n";
    testing::WriteFile(dir / "g.nrrd", testing::Concat(header, testing::Gzip(raw)));
    Dataset d = ReadNrrd(dir / "g.nrrd");
    const Volume &v = d.At(0, 0);
    ASSERT_EQ(v.type, VoxelType::U16);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(v.Data<uint16_t>()[i], 32768 + i - 3);
    EXPECT_DOUBLE_EQ(d.info.spacing.x, 1500.0);  // mm → um
    EXPECT_DOUBLE_EQ(d.info.spacing.z, 3500.0);
}

TEST(Nrrd, DetachedOldSpellingsAndSkips) {
    testing::TempDir dir;
    // A data file with two text lines, then junk, then the data at the very end: line skip
    // 2 and byte skip -1 ("the data are the last bytes").
    Bytes data = testing::Concat("line one\nline two\nJUNKJUNK", RampU16(true));
    testing::WriteFile(dir / "vol.raw", data);
    testing::WriteFile(dir / "vol.nhdr",
                       "NRRD0001\ntype: uint16\ndimension: 3\nsizes: 4 3 2\nendian: big\n"
                       "encoding: raw\nlineskip: 2\nbyteskip: -1\ndatafile: vol.raw\n");
    ExpectRamp(ReadNrrd(dir / "vol.nhdr").At(0, 0));
    // The same with an explicit byte skip of 8 (past "JUNKJUNK").
    testing::WriteFile(dir / "vol2.nhdr",
                       "NRRD0005\ntype: uint16\ndimension: 3\nsizes: 4 3 2\nendian: big\n"
                       "encoding: raw\nline skip: 2\nbyte skip: 8\ndata file: ./vol.raw\n");
    ExpectRamp(ReadNrrd(dir / "vol2.nhdr").At(0, 0));
}

TEST(Nrrd, DetachedListOfSliceFiles) {
    testing::TempDir dir;
    Bytes all = RampU16(false);
    Bytes z0(all.begin(), all.begin() + 24), z1(all.begin() + 24, all.end());
    testing::WriteFile(dir / "s0.raw", z0);
    testing::WriteFile(dir / "s1.raw.gz", testing::Gzip(z1));
    // Mixed encodings are not NRRD; use two gzip files for the list and a pattern.
    testing::WriteFile(dir / "s0.raw.gz", testing::Gzip(z0));
    testing::WriteFile(dir / "list.nhdr",
                       "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 4 3 2\nendian: little\n"
                       "encoding: gzip\ndata file: LIST\ns0.raw.gz\ns1.raw.gz\n");
    ExpectRamp(ReadNrrd(dir / "list.nhdr").At(0, 0));
    testing::WriteFile(dir / "pat.nhdr",
                       "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 4 3 2\nendian: little\n"
                       "encoding: gz\ndata file: s%d.raw.gz 0 1 1 2\n");
    ExpectRamp(ReadNrrd(dir / "pat.nhdr").At(0, 0));
}

TEST(Nrrd, Bzip2Float) {
    testing::TempDir dir;
    Bytes raw;
    for (int i = 0; i < 8; ++i) testing::PutRaw(&raw, float(i) * 0.25f - 1.0f);
    testing::WriteFile(dir / "f.nrrd",
                       testing::Concat("NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\n"
                                       "endian: little\nencoding: bzip2\n\n",
                                       testing::Bzip2(raw)));
    Dataset d = ReadNrrd(dir / "f.nrrd");
    const Volume &v = d.At(0, 0);
    ASSERT_EQ(v.type, VoxelType::F32);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(v.Data<float>()[i], float(i) * 0.25f - 1.0f);
    EXPECT_EQ(v.rangeMin, -1.0f);
    EXPECT_EQ(v.rangeMax, 0.75f);
    EXPECT_FALSE(d.info.spacingFromFile);
    // A user range overrides the data's.
    ReadOptions o;
    o.rangeMin = -2.0f;
    o.rangeMax = 2.0f;
    Dataset d2 = ReadNrrd(dir / "f.nrrd", o);
    EXPECT_EQ(d2.At(0, 0).rangeMin, -2.0f);
    EXPECT_EQ(d2.At(0, 0).rangeMax, 2.0f);
}

TEST(Nrrd, EveryScalarType) {
    struct Case {
        const char *name;
        int bytes;
        VoxelType storage;
        double stored0;  // what sample value 5 (or -5 for signed) becomes
        bool negative;
    };
    const Case cases[] = {
        {"uchar", 1, VoxelType::U8, 5, false},   {"signed char", 1, VoxelType::U8, 123, true},
        {"uint16", 2, VoxelType::U16, 5, false}, {"int16", 2, VoxelType::U16, 32763, true},
        {"uint32", 4, VoxelType::F32, 5, false}, {"int32", 4, VoxelType::F32, -5, true},
        {"uint64", 8, VoxelType::F32, 5, false}, {"longlong", 8, VoxelType::F32, -5, true},
        {"double", 8, VoxelType::F32, -5, true},
    };
    testing::TempDir dir;
    for (const Case &c : cases) {
        Bytes raw;
        if (std::string(c.name) == "double")
            testing::PutRaw(&raw, -5.0);
        else
            testing::PutLe(&raw, c.negative ? uint64_t(int64_t(-5)) : 5, c.bytes);
        std::string header = std::string("NRRD0004\ntype: ") + c.name +
                             "\ndimension: 3\nsizes: 1 1 1\nendian: little\nencoding: raw\n\n";
        testing::WriteFile(dir / "t.nrrd", testing::Concat(header, raw));
        Dataset d = ReadNrrd(dir / "t.nrrd");
        EXPECT_EQ(d.info.type, c.storage) << c.name;
        EXPECT_EQ(d.At(0, 0).Value(0, 0, 0), float(c.stored0)) << c.name;
    }
}

TEST(Nrrd, FourDimensionalChannelsAndTime) {
    testing::TempDir dir;
    // Leading vector axis of 2 (interleaved channels): sample = 10·c + x.
    Bytes inter;
    for (int x = 0; x < 3; ++x)
        for (int c = 0; c < 2; ++c) inter.push_back(uint8_t(10 * c + x));
    testing::WriteFile(dir / "c.nrrd",
                       testing::Concat("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 2 3 1 1\n"
                                       "kinds: vector domain domain domain\nencoding: raw\n\n",
                                       inter));
    Dataset d = ReadNrrd(dir / "c.nrrd");
    ASSERT_EQ(d.info.channels, 2);
    ASSERT_EQ(d.info.frames, 1);
    ASSERT_EQ(d.info.size, glm::ivec3(3, 1, 1));
    for (int c = 0; c < 2; ++c)
        for (int x = 0; x < 3; ++x) EXPECT_EQ(d.At(c, 0).Value(x, 0, 0), float(10 * c + x));
    // Trailing time axis: sample = 10·t + x.
    Bytes timed;
    for (int t = 0; t < 3; ++t)
        for (int x = 0; x < 2; ++x) timed.push_back(uint8_t(10 * t + x));
    testing::WriteFile(dir / "t.nrrd",
                       testing::Concat("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 2 1 1 3\n"
                                       "kinds: domain domain domain time\nencoding: raw\n\n",
                                       timed));
    Dataset t = ReadNrrd(dir / "t.nrrd");
    ASSERT_EQ(t.info.channels, 1);
    ASSERT_EQ(t.info.frames, 3);
    for (int f = 0; f < 3; ++f)
        for (int x = 0; x < 2; ++x) EXPECT_EQ(t.At(0, f).Value(x, 0, 0), float(10 * f + x));
}

TEST(Nrrd, AsciiAndTwoDimensions) {
    testing::TempDir dir;
    testing::WriteFile(dir / "a.nrrd",
                       "NRRD0004\ntype: int\ndimension: 2\nsizes: 3 2\nencoding: ascii\n\n"
                       "1 2 3\n-4 5 6\n");
    Dataset d = ReadNrrd(dir / "a.nrrd");
    ASSERT_EQ(d.info.size, glm::ivec3(3, 2, 1));
    EXPECT_EQ(d.At(0, 0).Value(0, 1, 0), -4.0f);
    EXPECT_EQ(d.At(0, 0).Value(2, 1, 0), 6.0f);
}

TEST(Nrrd, BadInputSaysWhy) {
    testing::TempDir dir;
    auto write = [&](const std::string &name, const std::string &text) {
        testing::WriteFile(dir / name, text);
        return dir / name;
    };
    std::string p = write("m.nrrd", "NRRX0004\n");
    EXPECT_TRUE(ThrowsWith([&] { ReadNrrd(p); }, "m.nrrd: not a NRRD file"));
    p = write("tr.nrrd",
              "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n\nabc");
    EXPECT_TRUE(ThrowsWith([&] { ReadNrrd(p); }, "truncated: raw data need 48 bytes"));
    p = write("ov.nrrd",
              "NRRD0004\ntype: double\ndimension: 4\nsizes: 2147483647 2147483647 2147483647 "
              "2147483647\nencoding: raw\n\nx");
    EXPECT_TRUE(ThrowsWith([&] { ReadNrrd(p); }, "dimensions overflow"));
    p = write("big.nrrd",
              "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 100000 100000 100\nencoding: gzip\n\n"
              "\x1f\x8b");
    EXPECT_TRUE(ThrowsWith([&] { ReadNrrd(p); }, "more than 2 gzip bytes can hold"));
    p = write("gz.nrrd",
              "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\nnot gzip");
    EXPECT_TRUE(ThrowsWith([&] { ReadNrrd(p); }, "corrupt zlib/gzip data"));
    p = write("nd.nhdr",
              "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
              "data file: nowhere.raw\n");
    EXPECT_TRUE(ThrowsWith([&] { ReadNrrd(p); }, "data file missing: "));
    p = write("ty.nrrd", "NRRD0004\ntype: block\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n");
    EXPECT_TRUE(ThrowsWith([&] { ReadNrrd(p); }, "unsupported type \"block\""));
    p = write("sz.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2\nencoding: raw\n\n");
    EXPECT_TRUE(ThrowsWith([&] { ReadNrrd(p); }, "\"sizes\" has 2 entries for dimension 3"));
    EXPECT_TRUE(ThrowsWith([&] { ReadNrrd(dir / "absent.nrrd"); }, "cannot open"));
    // A gzip stream holding more than the header says.
    Bytes more(16, 7);
    testing::WriteFile(dir / "more.nrrd",
                       testing::Concat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
                                       "encoding: gzip\n\n",
                                       testing::Gzip(more)));
    EXPECT_TRUE(ThrowsWith([&] { ReadNrrd(dir / "more.nrrd"); }, "more than the expected 8"));
    testing::WriteFile(dir / "less.nrrd",
                       testing::Concat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
                                       "encoding: bzip2\n\n",
                                       testing::Bzip2(Bytes(4, 7))));
    EXPECT_TRUE(ThrowsWith([&] { ReadNrrd(dir / "less.nrrd"); }, "hold 4 bytes, expected 8"));
}

}  // namespace
}  // namespace fluoray
