// TiffFile (page level) and ReadTiffStack on synthetic files written in the test with
// libtiff, or byte by byte where libtiff would refuse to write the header.
#include "io/tiff.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/error.h"
#include "io/format.h"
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
                    std::string path = dir.Path("t" + std::to_string(n++) + ".tif");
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

}  // namespace
}  // namespace fluoray
