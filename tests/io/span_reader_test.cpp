// ReadSpans: both routes (O_DIRECT through bounce buffers, threaded pread) put every byte
// where its span says and measure the u8/u16 range, including samples that a 4 MiB chunk
// boundary cuts in two; bad span lists and short files fail naming the file.
#include "io/span_reader.h"

#include <tiffio.h>

#include <algorithm>
#include <cstring>

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/io_test_util.h"
#include "io/plane_copy.h"
#include "io/samples.h"
#include "io/test_util.h"  // WriteTiff
#include "io/tiff.h"

namespace fluoray {
namespace {

using testing::Bytes;

constexpr uint64_t kHeader = 107;               // odd: every chunk boundary cuts a u16 sample
constexpr uint64_t kChunk = uint64_t(4) << 20;  // span_reader.cpp's chunk size

Dataset U16Volumes(int count, glm::ivec3 size) {
    Dataset d;
    d.info.size = size;
    d.info.channels = count;
    d.info.frames = 1;
    d.info.type = VoxelType::U16;
    for (int i = 0; i < count; ++i)
        d.volumes.push_back(UninitializedVolume(size, VoxelType::U16, glm::dvec3(1.0), "um"));
    return d;
}

uint16_t Pattern(size_t i) {
    return uint16_t(100 + ((i * 2654435761u) >> 9) % 4000);  // 100 … 4099
}

// Three 1024 x 1024 x 3 u16 volumes (18 MiB) after a 107-byte header. The sample cut by
// the 4 MiB boundary holds the largest value of volume 0, the one cut by 8 MiB the
// smallest of volume 1.
struct SpanFile {
    testing::TempDir dir;
    std::string path = dir / "spans.bin";
    std::vector<uint16_t> samples;
    static constexpr size_t kPerVolume = size_t(1024) * 1024 * 3;
    size_t cut4 = (kChunk - 1 - kHeader) / 2, cut8 = (2 * kChunk - 1 - kHeader) / 2;
    SpanFile() {
        samples.resize(3 * kPerVolume);
        for (size_t i = 0; i < samples.size(); ++i) samples[i] = Pattern(i);
        samples[cut4] = 60001;
        samples[cut8] = 7;
        Bytes bytes(kHeader, 'h');
        bytes.resize(kHeader + samples.size() * 2);
        std::memcpy(bytes.data() + kHeader, samples.data(), samples.size() * 2);
        testing::WriteFile(path, bytes);
    }
    std::vector<FileSpan> Spans() const {
        std::vector<FileSpan> spans;
        for (size_t v = 0; v < 3; ++v)
            spans.push_back({kHeader + v * kPerVolume * 2, kPerVolume * 2, v, 0});
        return spans;
    }
};

TEST(SpanReader, BothRoutesPlaceEveryByteAndMeasureCutSamples) {
    SpanFile f;
    // The planted samples really straddle the chunk boundaries.
    ASSERT_EQ((kHeader + 2 * f.cut4) / kChunk + 1, (kHeader + 2 * f.cut4 + 1) / kChunk);
    ASSERT_EQ((kHeader + 2 * f.cut8) / kChunk + 1, (kHeader + 2 * f.cut8 + 1) / kChunk);
    ASSERT_GE(f.cut8, SpanFile::kPerVolume);
    ASSERT_LT(f.cut8, 2 * SpanFile::kPerVolume);
    for (SpanRoute route : {SpanRoute::Direct, SpanRoute::Buffered, SpanRoute::Auto}) {
        Dataset d = U16Volumes(3, glm::ivec3(1024, 1024, 3));
        ReadSpans(f.path, f.Spans(), &d, route);
        for (size_t v = 0; v < 3; ++v) {
            const uint16_t *want = f.samples.data() + v * SpanFile::kPerVolume;
            EXPECT_EQ(std::memcmp(d.volumes[v].bytes.data(), want, SpanFile::kPerVolume * 2), 0)
                << "volume " << v << " route " << int(route);
            auto [lo, hi] = std::minmax_element(want, want + SpanFile::kPerVolume);
            EXPECT_EQ(d.volumes[v].dataMin, float(*lo)) << "volume " << v;
            EXPECT_EQ(d.volumes[v].dataMax, float(*hi)) << "volume " << v;
        }
        // The planted extremes come only from the cut samples.
        EXPECT_EQ(d.volumes[0].dataMax, 60001.0f);
        EXPECT_EQ(d.volumes[1].dataMin, 7.0f);
        EXPECT_EQ(d.volumes[2].dataMin, 100.0f);
    }
}

TEST(SpanReader, SpansInAnyOrderMayShareFileBytes) {
    // Volume 0: its two halves swapped in the file; volume 1: the same bytes as volume 0.
    testing::TempDir dir;
    const std::string path = dir / "shared.bin";
    Bytes bytes(kHeader + 8, 0);
    const uint8_t values[8] = {5, 200, 6, 7, 9, 3, 250, 1};  // file order
    std::memcpy(bytes.data() + kHeader, values, 8);
    testing::WriteFile(path, bytes);
    Dataset d;
    d.info.channels = 2;
    for (int i = 0; i < 2; ++i)
        d.volumes.push_back(
            UninitializedVolume(glm::ivec3(2, 2, 2), VoxelType::U8, glm::dvec3(1.0), "um"));
    std::vector<FileSpan> spans = {{kHeader + 4, 4, 0, 0}, {kHeader, 4, 0, 4}, {kHeader, 8, 1, 0}};
    for (SpanRoute route : {SpanRoute::Direct, SpanRoute::Buffered}) {
        ReadSpans(path, spans, &d, route);
        const uint8_t *v0 = d.volumes[0].Data<uint8_t>(), *v1 = d.volumes[1].Data<uint8_t>();
        const uint8_t want0[8] = {9, 3, 250, 1, 5, 200, 6, 7};
        EXPECT_EQ(std::memcmp(v0, want0, 8), 0);
        EXPECT_EQ(std::memcmp(v1, values, 8), 0);
        EXPECT_EQ(d.volumes[0].dataMin, 1.0f);
        EXPECT_EQ(d.volumes[0].dataMax, 250.0f);
        EXPECT_EQ(d.volumes[1].dataMin, 1.0f);
    }
}

TEST(SpanReader, SpansThatDoNotTileTheVolumesAreRefused) {
    SpanFile f;
    Dataset d = U16Volumes(3, glm::ivec3(1024, 1024, 3));
    std::vector<FileSpan> gap = f.Spans();
    gap[1].bytes -= 2;  // the last sample of volume 1 never read
    EXPECT_THROW(ReadSpans(f.path, gap, &d), Error);
    std::vector<FileSpan> twice = f.Spans();
    twice.push_back(twice[2]);  // volume 2 read twice over
    EXPECT_THROW(ReadSpans(f.path, twice, &d), Error);
    std::vector<FileSpan> outside = f.Spans();
    outside[0].volume = 3;
    EXPECT_THROW(ReadSpans(f.path, outside, &d), Error);
}

TEST(SpanReader, AShortFileNamesItselfAndTheTruncation) {
    SpanFile f;
    Dataset d = U16Volumes(4, glm::ivec3(1024, 1024, 3));
    std::vector<FileSpan> spans = f.Spans();
    spans.push_back({kHeader + 3 * SpanFile::kPerVolume * 2, SpanFile::kPerVolume * 2, 3, 0});
    for (SpanRoute route : {SpanRoute::Direct, SpanRoute::Buffered}) {
        try {
            ReadSpans(f.path, spans, &d, route);
            ADD_FAILURE() << "no error, route " << int(route);
        } catch (const Error &e) {
            EXPECT_NE(std::string(e.what()).find(f.path), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(ReadSpans(f.dir / "missing.bin", f.Spans(), &d), Error);
}

TEST(SpanReader, MappedVolumesBorrowThePrivateMappingOfTheFile) {
    // Two 64 x 64 x 5 u16 volumes back to back after a header of 128 bytes (a multiple of
    // 64: mapped) or 107 (read instead): the same voxels and ranges either way; a write to
    // a mapped volume stays in the process; a short file is an error naming it.
    testing::TempDir dir;
    const size_t n = size_t(64) * 64 * 5;
    for (uint64_t header : {uint64_t(128), uint64_t(107)}) {
        const std::string path = dir / ("mapped" + std::to_string(header) + ".bin");
        std::vector<uint16_t> samples(2 * n);
        for (size_t i = 0; i < samples.size(); ++i) samples[i] = Pattern(i);
        samples[n - 1] = 65535;  // volume 0's maximum, its last voxel
        samples[n] = 3;          // volume 1's minimum, its first
        Bytes bytes(header, 'h');
        bytes.resize(header + samples.size() * 2);
        std::memcpy(bytes.data() + header, samples.data(), samples.size() * 2);
        testing::WriteFile(path, bytes);
        const std::vector<FileSpan> spans = {{header, n * 2, 0, 0}, {header + n * 2, n * 2, 1, 0}};
        Dataset d = U16Volumes(2, glm::ivec3(64, 64, 5));
        ReadSpans(path, spans, &d, SpanRoute::Map);
        for (size_t v = 0; v < 2; ++v) {
            const uint16_t *want = samples.data() + v * n;
            EXPECT_EQ(d.volumes[v].bytes.Borrowed(), header % 64 == 0) << header;
            EXPECT_EQ(std::memcmp(d.volumes[v].bytes.data(), want, n * 2), 0) << header;
            auto [lo, hi] = std::minmax_element(want, want + n);
            EXPECT_EQ(d.volumes[v].dataMin, float(*lo)) << header;
            EXPECT_EQ(d.volumes[v].dataMax, float(*hi)) << header;
        }
        EXPECT_EQ(d.volumes[0].dataMax, 65535.0f);
        EXPECT_EQ(d.volumes[1].dataMin, 3.0f);
        d.volumes[0].Data<uint16_t>()[0] = 1;  // copy on write: the file keeps its bytes
        EXPECT_EQ(testing::ReadAll(path), bytes) << header;
        // Volumes on the same file bytes are read, each its own copy.
        Dataset same = U16Volumes(2, glm::ivec3(64, 64, 5));
        ReadSpans(path, {{header, n * 2, 0, 0}, {header, n * 2, 1, 0}}, &same, SpanRoute::Map);
        EXPECT_FALSE(same.volumes[1].bytes.Borrowed());
        EXPECT_EQ(std::memcmp(same.volumes[1].bytes.data(), samples.data(), n * 2), 0);
        // A third volume past the end of the file.
        Dataset three = U16Volumes(3, glm::ivec3(64, 64, 5));
        try {
            ReadSpans(path, {spans[0], spans[1], {header + 4 * n, n * 2, 2, 0}}, &three,
                      SpanRoute::Map);
            ADD_FAILURE() << "no error, header " << header;
        } catch (const Error &e) {
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
        }
    }
}

// The TIFF stack's fast route (uncompressed strips read by ReadSpans) and libtiff's
// decoding of the same stack deflate-compressed give the same voxels and ranges.
TEST(SpanReader, UncompressedTiffStripsMatchTheDecodedStack) {
    testing::TempDir dir;
    std::vector<test::PageSpec> pages;
    for (int z = 0; z < 5; ++z) {
        test::PageSpec p;
        p.width = 37, p.height = 29, p.bits = 16, p.rowsPerStrip = 4;  // 8 strips, the last short
        p.data.resize(size_t(p.width) * p.height * 2);
        for (size_t i = 0; i < p.data.size() / 2; ++i) {
            uint16_t v = Pattern(i + size_t(z) * 1000);
            std::memcpy(p.data.data() + 2 * i, &v, 2);
        }
        pages.push_back(p);
    }
    test::WriteTiff(dir / "plain.tif", pages);
    for (test::PageSpec &p : pages) p.compression = COMPRESSION_ADOBE_DEFLATE;
    test::WriteTiff(dir / "deflate.tif", pages);
    Dataset plain = ReadTiffStack(dir / "plain.tif"), packed = ReadTiffStack(dir / "deflate.tif");
    ASSERT_EQ(plain.volumes.size(), 1u);
    ASSERT_EQ(plain.volumes[0].bytes.size(), packed.volumes[0].bytes.size());
    EXPECT_TRUE(plain.volumes[0].bytes == packed.volumes[0].bytes);
    EXPECT_EQ(plain.volumes[0].dataMin, packed.volumes[0].dataMin);
    EXPECT_EQ(plain.volumes[0].dataMax, packed.volumes[0].dataMax);
    EXPECT_GE(plain.volumes[0].dataMin, 100.0f);
    EXPECT_LE(plain.volumes[0].dataMax, 4099.0f);
}

// Planes stored separately (LSM's channels): each sample's strips are spans of its own
// volume, equal to libtiff's decoding of the page; interleaved samples, compressed or
// in-memory pages are no spans.
TEST(SpanReader, SeparateSamplePlanesAreSpansOfTheirOwnVolume) {
    testing::TempDir dir;
    test::PageSpec p;
    p.width = 21, p.height = 10, p.bits = 16, p.spp = 2, p.rowsPerStrip = 3;
    p.planar = PLANARCONFIG_SEPARATE;
    const size_t pixels = size_t(p.width) * p.height;
    std::vector<uint16_t> samples(2 * pixels);  // interleaved, as PageSpec wants
    for (size_t i = 0; i < samples.size(); ++i) samples[i] = uint16_t(1000 + 3 * i);
    p.data.resize(samples.size() * 2);
    std::memcpy(p.data.data(), samples.data(), p.data.size());
    test::WriteTiff(dir / "separate.tif", {p});
    TiffFile file(dir / "separate.tif");
    file.CheckPageData(0);
    std::vector<FileSpan> spans;
    ASSERT_TRUE(AppendPageSpans(file, 0, 0, 0, 0, &spans));
    ASSERT_TRUE(AppendPageSpans(file, 0, 1, 1, 0, &spans));
    EXPECT_EQ(spans.size(), 8u);  // 4 strips (3 + 3 + 3 + 1 rows) per sample
    Dataset d = U16Volumes(2, glm::ivec3(p.width, p.height, 1));
    ReadSpans(file.Name(), spans, &d);
    for (size_t i = 0; i < pixels; ++i) {
        ASSERT_EQ(d.volumes[0].Data<uint16_t>()[i], samples[2 * i]) << i;
        ASSERT_EQ(d.volumes[1].Data<uint16_t>()[i], samples[2 * i + 1]) << i;
    }
    EXPECT_EQ(d.volumes[0].dataMin, 1000.0f);
    EXPECT_EQ(d.volumes[1].dataMax, float(1000 + 3 * (2 * pixels - 1)));

    p.planar = PLANARCONFIG_CONTIG;
    test::WriteTiff(dir / "contig.tif", {p});
    TiffFile contig(dir / "contig.tif");
    std::vector<FileSpan> none;
    EXPECT_FALSE(AppendPageSpans(contig, 0, 0, 0, 0, &none));
    p.planar = PLANARCONFIG_SEPARATE, p.compression = COMPRESSION_ADOBE_DEFLATE;
    test::WriteTiff(dir / "deflate.tif", {p});
    TiffFile packed(dir / "deflate.tif");
    EXPECT_FALSE(AppendPageSpans(packed, 0, 0, 0, 0, &none));
    const std::vector<uint8_t> bytes = test::ReadFileBytes(dir / "separate.tif");
    TiffFile memory("memory.tif", bytes.data(), bytes.size());
    EXPECT_FALSE(AppendPageSpans(memory, 0, 0, 0, 0, &none));
    EXPECT_TRUE(none.empty());
}

}  // namespace
}  // namespace fluoray
