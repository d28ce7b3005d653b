// TiffFile (page level) and ReadTiffStack on synthetic files written in the test with
// libtiff, or byte by byte where libtiff would refuse to write the header.
#include "io/tiff.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/error.h"
#include "io/format.h"
#include "io/lazy_dataset.h"
#include "io/test_util.h"

namespace fluoray {
namespace {

using test::BuildRawTiff;
using test::PageSpec;
using test::RawEntry;
using test::RawGreyPage;
using test::TempDir;
using test::WriteTiff;

// A deterministic pattern with runs (so that every codec has something to compress) and
// with every byte of a sample significant (so byte-order mistakes show).
uint32_t Hash(uint32_t x) {
    x ^= x >> 16, x *= 0x7feb352du, x ^= x >> 15, x *= 0x846ca68bu, x ^= x >> 16;
    return x;
}
std::vector<uint8_t> Pattern(size_t samples, int bits, int sampleFormat, uint32_t seed) {
    std::vector<uint8_t> out(samples * size_t(bits / 8));
    for (size_t i = 0; i < samples; ++i) {
        uint32_t h = Hash(uint32_t(i / 3) * 7919u + seed);  // runs of 3
        uint8_t *p = &out[i * size_t(bits / 8)];
        if (bits == 8) {
            *p = uint8_t(h);
        } else if (bits == 16) {
            uint16_t v = uint16_t(h);
            std::memcpy(p, &v, 2);
        } else if (sampleFormat == SAMPLEFORMAT_IEEEFP) {
            float v = float(int32_t(h)) / 65536.0f;
            std::memcpy(p, &v, 4);
        } else {
            std::memcpy(p, &h, 4);
        }
    }
    return out;
}

PageSpec MakePage(int w, int h, int spp, int bits, int sampleFormat, uint32_t seed) {
    PageSpec p;
    p.width = w, p.height = h, p.spp = spp, p.bits = bits, p.sampleFormat = sampleFormat;
    if (spp == 3) p.photometric = PHOTOMETRIC_RGB;
    p.data = Pattern(size_t(w) * h * spp, bits, sampleFormat, seed);
    return p;
}

bool Contains(const std::string &s, const std::string &part) {
    return s.find(part) != std::string::npos;
}

std::vector<uint8_t> ReadAll(const TiffFile &file, int page) {
    const TiffPageInfo &p = file.Page(page);
    std::vector<uint8_t> out(size_t(p.width) * p.height * p.samplesPerPixel *
                             size_t(p.bitsPerSample / 8));
    file.ReadPage(page, out.data(), out.size());
    return out;
}

// ---- TiffFile ----------------------------------------------------------------------

TEST(TiffFile, DecodesEveryLayoutAndCodecExactly) {
    TempDir dir;
    const int codecs[] = {COMPRESSION_NONE, COMPRESSION_LZW, COMPRESSION_ADOBE_DEFLATE,
                          COMPRESSION_PACKBITS};
    struct Kind {
        int bits, format;
    } kinds[] = {{8, SAMPLEFORMAT_UINT}, {16, SAMPLEFORMAT_UINT}, {32, SAMPLEFORMAT_IEEEFP}};
    int n = 0;
    for (int codec : codecs)
        for (Kind k : kinds)
            for (int tiled = 0; tiled < 2; ++tiled)
                for (int planar : {PLANARCONFIG_CONTIG, PLANARCONFIG_SEPARATE}) {
                    // 37 × 21: neither a multiple of the 16-pixel tile nor of the strip.
                    int spp = planar == PLANARCONFIG_SEPARATE ? 3 : 1;
                    std::vector<PageSpec> pages;
                    for (int i = 0; i < 2; ++i) {
                        PageSpec p = MakePage(37, 21, spp, k.bits, k.format, uint32_t(n * 10 + i));
                        p.compression = codec, p.planar = planar;
                        if (tiled)
                            p.tile = 16;
                        else
                            p.rowsPerStrip = 5;
                        pages.push_back(p);
                    }
                    std::string path = dir.Path(std::to_string(n++) + ".tif");
                    WriteTiff(path, pages);
                    TiffFile file(path);
                    ASSERT_EQ(file.PageCount(), 2) << path;
                    for (int i = 0; i < 2; ++i) {
                        const TiffPageInfo &info = file.Page(i);
                        EXPECT_EQ(info.tiled, tiled != 0);
                        EXPECT_EQ(info.compression, codec);
                        EXPECT_EQ(info.planarConfig, planar);
                        EXPECT_EQ(ReadAll(file, i), pages[size_t(i)].data)
                            << "codec " << codec << " bits " << k.bits << " tiled " << tiled
                            << " planar " << planar << " page " << i;
                    }
                }
}

TEST(TiffFile, OpensFromMemoryLikeFromDisk) {
    TempDir dir;
    std::string path = dir.Path("m.tif");
    std::vector<PageSpec> pages = {MakePage(20, 10, 1, 16, 1, 1), MakePage(20, 10, 1, 16, 1, 2)};
    pages[1].compression = COMPRESSION_ADOBE_DEFLATE;
    WriteTiff(path, pages);
    std::vector<uint8_t> bytes = test::ReadFileBytes(path);
    TiffFile file("inside.oib/stream7", bytes.data(), bytes.size());
    EXPECT_EQ(file.Name(), "inside.oib/stream7");
    EXPECT_EQ(file.FileSize(), bytes.size());
    ASSERT_EQ(file.PageCount(), 2);
    EXPECT_EQ(ReadAll(file, 0), pages[0].data);
    EXPECT_EQ(ReadAll(file, 1), pages[1].data);
}

TEST(TiffFile, ReadsBigTiffAndBigEndian) {
    TempDir dir;
    std::string big = dir.Path("big.tif");
    std::vector<PageSpec> pages = {MakePage(9, 7, 1, 16, 1, 3)};
    WriteTiff(big, pages, /*bigTiff=*/true);
    TiffFile file(big);
    EXPECT_TRUE(file.BigTiff());
    EXPECT_EQ(ReadAll(file, 0), pages[0].data);

    // Big-endian: libtiff writes "MM" with the "b" mode flag.
    std::string mm = dir.Path("mm.tif");
    TIFF *tif = TIFFOpen(mm.c_str(), "wb");
    ASSERT_TRUE(tif);
    uint16_t px[6] = {0x0102, 0x0304, 0xA0B0, 1, 2, 65535};
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, 3u);
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, 2u);
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 16);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, 2u);
    uint16_t written[6];
    std::memcpy(written, px, sizeof px);  // libtiff byte-swaps the buffer it writes
    TIFFWriteEncodedStrip(tif, 0, written, sizeof written);
    TIFFClose(tif);
    TiffFile be(mm);
    EXPECT_TRUE(be.BigEndian());
    uint16_t got[6];
    be.ReadPage(0, got, sizeof got);
    EXPECT_EQ(std::memcmp(got, px, sizeof px), 0);  // host order
}

TEST(TiffFile, PageInfoReportsTheTags) {
    TempDir dir;
    std::string path = dir.Path("info.tif");
    PageSpec p = MakePage(33, 17, 1, 8, 1, 4);
    p.photometric = PHOTOMETRIC_PALETTE;
    p.description = "hello";
    p.xResolution = 4.0f, p.yResolution = 2.0f, p.resolutionUnit = RESUNIT_CENTIMETER;
    PageSpec thumb = MakePage(8, 4, 1, 8, 1, 5);
    thumb.subfileType = FILETYPE_REDUCEDIMAGE;
    WriteTiff(path, {p, thumb});
    TiffFile file(path);
    const TiffPageInfo &a = file.Page(0);
    EXPECT_EQ(a.width, 33);
    EXPECT_EQ(a.height, 17);
    EXPECT_EQ(a.bitsPerSample, 8);
    EXPECT_EQ(a.photometric, PHOTOMETRIC_PALETTE);
    EXPECT_EQ(a.imageDescription, "hello");
    EXPECT_EQ(a.xResolution, 4.0);
    EXPECT_EQ(a.yResolution, 2.0);
    EXPECT_EQ(a.resolutionUnit, RESUNIT_CENTIMETER);
    EXPECT_EQ(a.subfileType, 0);
    EXPECT_EQ(file.Page(1).subfileType, FILETYPE_REDUCEDIMAGE);
    EXPECT_EQ(file.Page(1).width, 8);
    EXPECT_THROW(file.Page(2), Error);
}

TEST(TiffFile, TagBytesReadsPrivateTagsFromTheIfd) {
    TempDir dir;
    std::vector<uint8_t> lsmInfo(40);
    for (size_t i = 0; i < lsmInfo.size(); ++i) lsmInfo[i] = uint8_t(i * 7 + 1);
    std::vector<RawEntry> page = RawGreyPage(4, 2, 8, test::kDataOffset, 8);
    page.push_back({34412, 1, {}, "", lsmInfo});
    page.push_back({50000, 3, {1, 2, 65535}, "", {}});
    std::vector<uint8_t> data = {1, 2, 3, 4, 5, 6, 7, 8};
    std::string path = dir.Path("tags.tif");
    test::WriteFileBytes(path, BuildRawTiff({page}, data));
    TiffFile file(path);
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(file.TagBytes(0, 34412, &bytes));
    EXPECT_EQ(bytes, lsmInfo);
    TiffTag tag;
    ASSERT_TRUE(file.Tag(0, 50000, &tag));
    EXPECT_EQ(tag.type, 3);
    EXPECT_EQ(tag.count, 3u);
    ASSERT_EQ(tag.bytes.size(), 6u);
    uint16_t v[3];
    std::memcpy(v, tag.bytes.data(), 6);
    EXPECT_EQ(v[0], 1);
    EXPECT_EQ(v[2], 65535);
    ASSERT_TRUE(file.Tag(0, 256, &tag));  // an inline LONG
    uint32_t width;
    std::memcpy(&width, tag.bytes.data(), 4);
    EXPECT_EQ(width, 4u);
    EXPECT_FALSE(file.TagBytes(0, 34413, &bytes));
    EXPECT_EQ(ReadAll(file, 0), data);
}

TEST(TiffFile, IfdLoopEndsThePageList) {
    TempDir dir;
    std::vector<uint8_t> data(6, 9);
    auto page = RawGreyPage(3, 2, 8, test::kDataOffset, 6);
    std::string path = dir.Path("loop.tif");
    test::WriteFileBytes(path, BuildRawTiff({page, page}, data, /*loopToFirst=*/true));
    TiffFile file(path);
    EXPECT_EQ(file.PageCount(), 2);
    EXPECT_EQ(ReadAll(file, 1), data);
}

TEST(TiffFile, ThousandsOfBogusIfdsFailFast) {
    TempDir dir;
    // 5000 IFDs that each lack every required tag but the width.
    std::vector<std::vector<RawEntry>> pages(5000, std::vector<RawEntry>{{256, 4, {7}, "", {}}});
    std::string path = dir.Path("bogus.tif");
    test::WriteFileBytes(path, BuildRawTiff(pages, {}));
    try {
        TiffFile file(path);
        FAIL() << "expected an error";
    } catch (const Error &e) {
        EXPECT_TRUE(Contains(e.what(), path)) << e.what();
    }
}

TEST(TiffFile, CorruptDataThrowsWithLibtiffMessageAndPrintsNothing) {
    TempDir dir;
    std::string path = dir.Path("corrupt.tif");
    PageSpec p = MakePage(64, 64, 1, 16, 1, 6);
    p.compression = COMPRESSION_ADOBE_DEFLATE;
    WriteTiff(path, {p, p});
    // Overwrite the second page's compressed bytes with garbage.
    std::vector<uint8_t> bytes = test::ReadFileBytes(path);
    TiffFile good(path);
    const TiffPageInfo &info = good.Page(1);
    for (uint64_t i = 0; i < info.chunkByteCounts[0]; ++i)
        bytes[size_t(info.chunkOffsets[0] + i)] = uint8_t(Hash(uint32_t(i)));
    std::string bad = dir.Path("corrupt2.tif");
    test::WriteFileBytes(bad, bytes);
    testing::internal::CaptureStderr();
    std::string message;
    try {
        TiffFile file(bad);
        ReadAll(file, 1);
    } catch (const Error &e) {
        message = e.what();
    }
    std::string printed = testing::internal::GetCapturedStderr();
    EXPECT_TRUE(Contains(message, bad + ": page 1: ")) << message;
    EXPECT_GT(message.size(), (bad + ": page 1: cannot decode strip 0: ").size()) << message;
    EXPECT_EQ(printed, "");
}

TEST(TiffFile, TruncatedFileThrowsNamingTheFile) {
    TempDir dir;
    std::string path = dir.Path("whole.tif");
    std::vector<PageSpec> pages;
    for (int i = 0; i < 4; ++i) pages.push_back(MakePage(50, 40, 1, 16, 1, uint32_t(i)));
    WriteTiff(path, pages);
    std::vector<uint8_t> bytes = test::ReadFileBytes(path);
    bytes.resize(bytes.size() / 2);
    std::string cut = dir.Path("cut.tif");
    test::WriteFileBytes(cut, bytes);
    try {
        TiffFile file(cut);
        for (int i = 0; i < file.PageCount(); ++i) ReadAll(file, i);
        FAIL() << "a truncated file read without error";
    } catch (const Error &e) {
        EXPECT_TRUE(Contains(e.what(), cut + ": ")) << e.what();
        EXPECT_TRUE(Contains(e.what(), "truncated")) << e.what();
    }
}

TEST(TiffFile, AbsurdDimensionsAreRefusedBeforeDecoding) {
    TempDir dir;
    std::vector<uint8_t> data(100, 1);
    std::string path = dir.Path("huge.tif");
    test::WriteFileBytes(
        path, BuildRawTiff({RawGreyPage(100000, 100000, 8, test::kDataOffset, 100)}, data));
    TiffFile file(path);
    EXPECT_EQ(file.Page(0).width, 100000);
    try {
        file.CheckPageData(0);
        FAIL() << "expected an error";
    } catch (const Error &e) {
        EXPECT_TRUE(Contains(e.what(), path + ": page 0: ")) << e.what();
    }
    std::vector<uint8_t> small(10);
    EXPECT_THROW(file.ReadPage(0, small.data(), small.size()), Error);
}

TEST(TiffFile, MissingFileThrowsNamingIt) {
    try {
        TiffFile file("/nonexistent/x.tif");
        FAIL();
    } catch (const Error &e) {
        EXPECT_TRUE(Contains(e.what(), "/nonexistent/x.tif: ")) << e.what();
    }
    std::vector<uint8_t> junk = {'G', 'I', 'F', '8', '9', 'a', 0, 0, 0, 0};
    EXPECT_THROW(TiffFile("junk", junk.data(), junk.size()), Error);
}

// ---- ReadTiffStack -----------------------------------------------------------------

// Page k of a stack holds 1000·k + x + 10·y (fits u16), so every voxel says where it
// came from.
PageSpec IndexPage(int w, int h, int k, int bits = 16) {
    PageSpec p;
    p.width = w, p.height = h, p.bits = bits;
    p.data.resize(size_t(w) * h * size_t(bits / 8));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            uint32_t v =
                bits == 8 ? uint32_t(k * 50 + x + 10 * y) : uint32_t(1000 * k + x + 10 * y);
            if (bits == 8)
                p.data[size_t(y * w + x)] = uint8_t(v);
            else {
                uint16_t v16 = uint16_t(v);
                std::memcpy(&p.data[size_t(y * w + x) * 2], &v16, 2);
            }
        }
    return p;
}

TEST(TiffStack, PlainStackIsOneSlicePerPageSkippingThumbnails) {
    TempDir dir;
    std::string path = dir.Path("plain.tif");
    std::vector<PageSpec> pages = {IndexPage(5, 4, 0, 8), IndexPage(5, 4, 1, 8)};
    PageSpec thumb = IndexPage(2, 2, 9, 8);
    thumb.subfileType = FILETYPE_REDUCEDIMAGE;
    pages.push_back(thumb);
    pages.push_back(IndexPage(5, 4, 2, 8));
    pages[2].compression = COMPRESSION_LZW;
    WriteTiff(path, pages);
    Dataset d = ReadTiffStack(path);
    EXPECT_EQ(d.info.format, "tiff");
    EXPECT_EQ(d.info.size, glm::ivec3(5, 4, 3));
    EXPECT_EQ(d.info.channels, 1);
    EXPECT_EQ(d.info.frames, 1);
    EXPECT_EQ(d.info.type, VoxelType::U8);
    EXPECT_FALSE(d.info.spacingFromFile);
    EXPECT_EQ(d.info.spacing, glm::dvec3(1.0));
    ASSERT_EQ(d.volumes.size(), 1u);
    const Volume &v = d.At(0, 0);
    for (int z = 0; z < 3; ++z)
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 5; ++x) ASSERT_EQ(v.Value(x, y, z), z * 50 + x + 10 * y);
    EXPECT_EQ(v.dataMin, 0.0f);
    EXPECT_EQ(v.dataMax, 2 * 50 + 4 + 30);
}

TEST(TiffStack, SignedIsOffsetAndFloatIsKept) {
    TempDir dir;
    PageSpec s16;
    s16.width = 3, s16.height = 1, s16.bits = 16, s16.sampleFormat = SAMPLEFORMAT_INT;
    int16_t sv[3] = {-32768, -1, 32767};
    s16.data.resize(6);
    std::memcpy(s16.data.data(), sv, 6);
    WriteTiff(dir.Path("s16.tif"), {s16});
    Dataset a = ReadTiffStack(dir.Path("s16.tif"));
    ASSERT_EQ(a.info.type, VoxelType::U16);
    EXPECT_EQ(a.At(0, 0).Value(0, 0, 0), 0.0f);
    EXPECT_EQ(a.At(0, 0).Value(1, 0, 0), 32767.0f);
    EXPECT_EQ(a.At(0, 0).Value(2, 0, 0), 65535.0f);

    PageSpec f;
    f.width = 4, f.height = 1, f.bits = 32, f.sampleFormat = SAMPLEFORMAT_IEEEFP;
    float fv[4] = {-2.5f, 0.1f, 1e-20f, 3e5f};
    f.data.resize(16);
    std::memcpy(f.data.data(), fv, 16);
    f.compression = COMPRESSION_ADOBE_DEFLATE;
    WriteTiff(dir.Path("f32.tif"), {f});
    Dataset b = ReadTiffStack(dir.Path("f32.tif"));
    ASSERT_EQ(b.info.type, VoxelType::F32);
    for (int x = 0; x < 4; ++x) EXPECT_EQ(b.At(0, 0).Value(x, 0, 0), fv[x]);
    EXPECT_EQ(b.At(0, 0).rangeMin, -2.5f);
    EXPECT_EQ(b.At(0, 0).rangeMax, 3e5f);
    ReadOptions opt;
    opt.rangeMin = 0.0f, opt.rangeMax = 10.0f;
    Dataset c = ReadTiffStack(dir.Path("f32.tif"), opt);
    EXPECT_EQ(c.At(0, 0).rangeMin, 0.0f);
    EXPECT_EQ(c.At(0, 0).rangeMax, 10.0f);
}

TEST(TiffStack, SamplesPerPixelAreChannels) {
    TempDir dir;
    for (int planar : {PLANARCONFIG_CONTIG, PLANARCONFIG_SEPARATE}) {
        std::vector<PageSpec> pages;
        for (int z = 0; z < 2; ++z) {
            PageSpec p = MakePage(6, 5, 3, 16, 1, uint32_t(z));
            p.planar = planar;
            pages.push_back(p);
        }
        std::string path = dir.Path("rgb" + std::to_string(planar) + ".tif");
        WriteTiff(path, pages);
        Dataset d = ReadTiffStack(path);
        ASSERT_EQ(d.info.channels, 3);
        ASSERT_EQ(d.info.size, glm::ivec3(6, 5, 2));
        for (int c = 0; c < 3; ++c)
            for (int z = 0; z < 2; ++z)
                for (int i = 0; i < 30; ++i) {
                    uint16_t want;
                    std::memcpy(&want, &pages[size_t(z)].data[size_t(i * 3 + c) * 2], 2);
                    ASSERT_EQ(d.At(c, 0).Value(i % 6, i / 6, z), want);
                }
    }
}

TEST(TiffStack, PaletteIsReadAsRawIndices) {
    TempDir dir;
    PageSpec p = IndexPage(7, 3, 1, 8);
    p.photometric = PHOTOMETRIC_PALETTE;  // WriteTiff's LUT maps i to 65535 − 257·i, ...
    WriteTiff(dir.Path("pal.tif"), {p});
    Dataset d = ReadTiffStack(dir.Path("pal.tif"));
    EXPECT_EQ(d.info.channels, 1);
    EXPECT_EQ(d.At(0, 0).Value(3, 2, 0), 50 + 3 + 20);
}

TEST(TiffStack, ImageJHyperstackOrderCalibrationAndMax) {
    TempDir dir;
    const int C = 2, Z = 3, T = 2, W = 9, H = 4;
    std::vector<PageSpec> pages;
    for (int k = 0; k < C * Z * T; ++k) {
        PageSpec p = IndexPage(W, H, k);
        p.description =
            "ImageJ=1.54f\nimages=12\nchannels=2\nslices=3\nframes=2\nhyperstack=true\n"
            "mode=composite\nunit=micron\nspacing=0.25\nloop=false\nmin=0.0\nmax=4095.0\n";
        p.xResolution = 10.0f, p.yResolution = 5.0f, p.resolutionUnit = RESUNIT_NONE;
        if (k % 3 == 1) p.compression = COMPRESSION_ADOBE_DEFLATE;
        pages.push_back(p);
    }
    std::string path = dir.Path("hyper.tif");
    WriteTiff(path, pages);
    Dataset d = ReadTiffStack(path);
    EXPECT_EQ(d.info.format, "imagej-tiff");
    EXPECT_EQ(d.info.size, glm::ivec3(W, H, Z));
    EXPECT_EQ(d.info.channels, C);
    EXPECT_EQ(d.info.frames, T);
    EXPECT_EQ(d.info.type, VoxelType::U16);
    EXPECT_EQ(d.info.unit, "um");
    EXPECT_TRUE(d.info.spacingFromFile);
    EXPECT_DOUBLE_EQ(d.info.spacing.x, 0.1);
    EXPECT_DOUBLE_EQ(d.info.spacing.y, 0.2);
    EXPECT_DOUBLE_EQ(d.info.spacing.z, 0.25);
    ASSERT_EQ(d.volumes.size(), size_t(C * T));
    for (int t = 0; t < T; ++t)
        for (int c = 0; c < C; ++c) {
            const Volume &v = d.At(c, t);
            EXPECT_EQ(v.headerMax, 4095.0f);
            EXPECT_EQ(v.spacing, d.info.spacing);
            for (int z = 0; z < Z; ++z) {
                int k = c + C * (z + Z * t);  // C fastest, then Z, then T
                for (int y = 0; y < H; ++y)
                    for (int x = 0; x < W; ++x)
                        ASSERT_EQ(v.Value(x, y, z), 1000 * k + x + 10 * y) << c << t << z;
            }
            EXPECT_EQ(v.dataMin, 1000 * (c + C * Z * t));
            EXPECT_EQ(v.dataMax, 1000 * (c + C * (Z - 1 + Z * t)) + 8 + 30);
            // A hyperstack's max= holds although the data exceed it (FluoRender's rule).
            EXPECT_TRUE(v.headerMaxHolds);
            EXPECT_EQ(MaxValue(v), 4095.0f);
        }
}

// FluoRender 2.26 takes max= as the 16-bit maximum only from a hyperstack (hyperstack=true
// or a frames= line), as its leading digits, whatever the data reach; a plain ImageJ
// stack's max= is a maximum the data may exceed. Pages hold 1000·k + x + 10·y, up to 3038.
TEST(TiffStack, ImageJMaximumHoldsInHyperstacksOnly) {
    TempDir dir;
    struct Kind {
        const char *name, *layout;
        bool holds;
        float maxValue;
    } kinds[] = {
        {"hyper", "images=4\nchannels=2\nslices=2\nhyperstack=true\n", true, 2500.0f},
        {"frames", "images=4\nslices=2\nframes=2\n", true, 2500.0f},
        {"plain", "images=4\nslices=4\n", false, 3038.0f},
    };
    for (const Kind &k : kinds) {
        std::vector<PageSpec> pages;
        for (int i = 0; i < 4; ++i) {
            PageSpec p = IndexPage(9, 4, i);
            p.description = std::string("ImageJ=1.54f\n") + k.layout + "min=0.0\nmax=2500.75\n";
            pages.push_back(p);
        }
        const std::string path = dir.Path(std::string(k.name) + ".tif");
        WriteTiff(path, pages);
        Dataset d = ReadTiffStack(path);
        for (const Volume &v : d.volumes) {
            EXPECT_EQ(v.headerMaxHolds, k.holds) << k.name;
            EXPECT_EQ(v.headerMax, k.holds ? 2500.0f : 2500.75f) << k.name;
            EXPECT_EQ(MaxValue(v), k.maxValue) << k.name;
        }
        // Data below a maximum that holds still scale by it.
        if (k.holds) {
            EXPECT_EQ(ScalarScale(d.At(0, 0)), 65535.0f / 2500.0f) << k.name;
        }
        // The per-time-point reader agrees.
        for (const Volume &v : LazyDataset::Open(path)->ReadFrame(0)) {
            EXPECT_EQ(v.headerMaxHolds, k.holds) << k.name << " (lazy)";
            EXPECT_EQ(v.headerMax, k.holds ? 2500.0f : 2500.75f) << k.name << " (lazy)";
        }
    }
}

TEST(TiffStack, ResolutionUnits) {
    TempDir dir;
    auto read = [&](float res, int unit, const std::string &desc) {
        PageSpec p = IndexPage(4, 4, 0);
        p.xResolution = p.yResolution = res, p.resolutionUnit = unit, p.description = desc;
        std::string path = dir.Path("r.tif");
        WriteTiff(path, {p});
        return ReadTiffStack(path).info;
    };
    DatasetInfo cm = read(20000.0f, RESUNIT_CENTIMETER, "");  // 20000 px/cm = 0.5 um
    EXPECT_DOUBLE_EQ(cm.spacing.x, 0.5);
    EXPECT_EQ(cm.unit, "um");
    EXPECT_TRUE(cm.spacingFromFile);  // a single slice needs no z
    DatasetInfo inch = read(72.0f, RESUNIT_INCH, "");
    EXPECT_EQ(inch.spacing, glm::dvec3(1.0));
    EXPECT_FALSE(inch.spacingFromFile);
    DatasetInfo one = read(1.0f, RESUNIT_NONE, "");
    EXPECT_FALSE(one.spacingFromFile);
    DatasetInfo nm = read(0.5f, RESUNIT_NONE, "ImageJ=1.53t\nunit=nm\n");
    EXPECT_DOUBLE_EQ(nm.spacing.x, 2.0);
    EXPECT_EQ(nm.unit, "nm");
    DatasetInfo mu = read(4.0f, RESUNIT_NONE, "ImageJ=1.53t\nunit=\\u00B5m\n");
    EXPECT_EQ(mu.unit, "um");
    EXPECT_DOUBLE_EQ(mu.spacing.y, 0.25);
}

// ImageJ's layout for stacks over 4 GB: one IFD, then every image back to back.
std::vector<uint8_t> ContiguousImageJ(int images, int stored, int w, int h) {
    std::vector<uint8_t> data;
    for (int k = 0; k < stored; ++k)
        for (int i = 0; i < w * h; ++i) data.push_back(uint8_t(k * 16 + i));
    std::string desc = "ImageJ=1.54f\nimages=" + std::to_string(images) +
                       "\nslices=" + std::to_string(images) + "\n";
    return BuildRawTiff(
        {RawGreyPage(uint32_t(w), uint32_t(h), 8, test::kDataOffset, uint32_t(w * h), desc)}, data);
}

TEST(TiffStack, ImageJContiguousImagesAfterTheFirstPage) {
    TempDir dir;
    std::string path = dir.Path("contig.tif");
    test::WriteFileBytes(path, ContiguousImageJ(3, 3, 4, 2));
    Dataset d = ReadTiffStack(path);
    ASSERT_EQ(d.info.size, glm::ivec3(4, 2, 3));
    for (int z = 0; z < 3; ++z)
        for (int i = 0; i < 8; ++i) ASSERT_EQ(d.At(0, 0).Value(i % 4, i / 4, z), z * 16 + i);

    std::string cut = dir.Path("contig_cut.tif");
    test::WriteFileBytes(cut, ContiguousImageJ(3, 2, 4, 2));
    try {
        ReadTiffStack(cut);
        FAIL();
    } catch (const Error &e) {
        EXPECT_TRUE(Contains(e.what(), cut + ": truncated")) << e.what();
    }
}

TEST(TiffStack, ImageJClaimOfAMillionImagesIsRefused) {
    TempDir dir;
    std::string path = dir.Path("million.tif");
    test::WriteFileBytes(path, ContiguousImageJ(1000000, 1, 64, 64));
    try {
        ReadTiffStack(path);
        FAIL();
    } catch (const Error &e) {
        EXPECT_TRUE(Contains(e.what(), path + ": ")) << e.what();
        EXPECT_TRUE(Contains(e.what(), "images=1000000")) << e.what();
    }
    // Two pages claiming a third that does not exist.
    std::vector<PageSpec> pages = {IndexPage(4, 4, 0), IndexPage(4, 4, 1)};
    pages[0].compression = COMPRESSION_LZW;
    pages[0].description = "ImageJ=1.54f\nimages=3\nslices=3\n";
    WriteTiff(dir.Path("three.tif"), pages);
    EXPECT_THROW(ReadTiffStack(dir.Path("three.tif")), Error);
}

TEST(TiffStack, AbsurdHeadersThrowWithoutAllocating) {
    TempDir dir;
    std::vector<uint8_t> data(100, 1);
    // Uncompressed: 10^10 bytes claimed, 100 stored.
    std::string raw = dir.Path("huge_raw.tif");
    test::WriteFileBytes(
        raw, BuildRawTiff({RawGreyPage(100000, 100000, 8, test::kDataOffset, 100)}, data));
    // Deflate: 10^10 bytes from 100 bytes would be 10^8:1.
    auto entries = RawGreyPage(100000, 100000, 8, test::kDataOffset, 100);
    entries[3].values = {COMPRESSION_ADOBE_DEFLATE};
    std::string zip = dir.Path("huge_zip.tif");
    test::WriteFileBytes(zip, BuildRawTiff({entries}, data));
    // 16-bit 40000 × 40000 × 3 pages: within the overflow limits, beyond the stack cap
    // once the stored bytes would justify it — here they do not.
    for (const std::string &path : {raw, zip}) {
        try {
            ReadTiffStack(path);
            FAIL() << path;
        } catch (const Error &e) {
            EXPECT_TRUE(Contains(e.what(), path + ": ")) << e.what();
        }
    }
    // Strip offset past the end of the file.
    std::string past = dir.Path("past.tif");
    test::WriteFileBytes(past, BuildRawTiff({RawGreyPage(10, 10, 8, 1u << 30, 100)}, data));
    try {
        ReadTiffStack(past);
        FAIL();
    } catch (const Error &e) {
        EXPECT_TRUE(Contains(e.what(), past + ": page 0: truncated")) << e.what();
    }
}

TEST(TiffStack, TruncatedStackThrowsNamingTheFile) {
    TempDir dir;
    std::vector<PageSpec> pages;
    for (int k = 0; k < 6; ++k) pages.push_back(IndexPage(30, 20, k));
    for (int codec : {COMPRESSION_NONE, COMPRESSION_ADOBE_DEFLATE}) {
        for (PageSpec &p : pages) p.compression = codec;
        std::string path = dir.Path("t.tif");
        WriteTiff(path, pages);
        std::vector<uint8_t> bytes = test::ReadFileBytes(path);
        bytes.resize(bytes.size() / 2);
        std::string cut = dir.Path("cut" + std::to_string(codec) + ".tif");
        test::WriteFileBytes(cut, bytes);
        try {
            ReadTiffStack(cut);
            FAIL() << codec;
        } catch (const Error &e) {
            EXPECT_TRUE(Contains(e.what(), cut + ": ")) << e.what();
        }
    }
}

TEST(TiffStack, MismatchedPagesAreAnError) {
    TempDir dir;
    WriteTiff(dir.Path("mix.tif"), {IndexPage(4, 4, 0), IndexPage(5, 4, 1)});
    EXPECT_THROW(ReadTiffStack(dir.Path("mix.tif")), Error);
}

// ---- Format detection and ReadDataset ----------------------------------------------

TEST(Format, DetectsByMagicFirstThenExtension) {
    TempDir dir;
    auto file = [&](const std::string &name, const std::string &bytes) {
        std::string path = dir.Path(name);
        test::WriteFileBytes(path, std::vector<uint8_t>(bytes.begin(), bytes.end()));
        return path;
    };
    EXPECT_EQ(DetectFormat(file("a.dat", std::string("II*\0\x08\0\0\0", 8))), "tiff");
    EXPECT_EQ(DetectFormat(file("b.dat", std::string("MM\0*\0\0\0\x08", 8))), "tiff");
    EXPECT_EQ(DetectFormat(file("c.dat", std::string("II+\0\x08\0\0\0", 8))), "tiff");
    EXPECT_EQ(DetectFormat(file("d.tif", "NRRD0004\n")), "nrrd");  // magic wins
    EXPECT_EQ(DetectFormat(file("e.dat", "ZISRAWFILE\0\0")), "czi");
    EXPECT_EQ(DetectFormat(file("f.dat", "\xD0\xCF\x11\xE0\xA1\xB1\x1A\xE1")), "oib");
    EXPECT_EQ(DetectFormat(file("g.dat", "\xDA\xCE\xBE\x0A....")), "nd2");
    EXPECT_EQ(DetectFormat(file("h.CZI", "????")), "czi");
    EXPECT_EQ(DetectFormat(file("i.ome.tiff", "")), "tiff");
    EXPECT_EQ(DetectFormat(file("j.xyz", "hello")), "");
    EXPECT_EQ(DetectFormat(dir.Path("missing.nrrd")), "nrrd");
}

TEST(Format, ReadDatasetReadsTiffAndNamesTheFileOnFailure) {
    TempDir dir;
    std::string path = dir.Path("s.tif");
    WriteTiff(path, {IndexPage(3, 2, 0), IndexPage(3, 2, 1)});
    Dataset d = ReadDataset(path);
    EXPECT_EQ(d.info.size, glm::ivec3(3, 2, 2));
    EXPECT_EQ(d.At(0, 0).Value(2, 1, 1), 1000 + 2 + 10);
    for (const std::string &bad : {dir.Path("none.tif"), dir.Path("x.xyz")}) {
        if (bad.find(".xyz") != std::string::npos) test::WriteFileBytes(bad, {1, 2, 3});
        try {
            ReadDataset(bad);
            FAIL() << bad;
        } catch (const Error &e) {
            EXPECT_TRUE(Contains(e.what(), bad + ": ")) << e.what();
        }
    }
}

}  // namespace
}  // namespace fluoray
