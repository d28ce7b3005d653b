// Leica LIF and LOF readers: files written here from the LIF layout (UTF-16 XML header, version 1
// and 2 memory blocks) with several images, read back against the values written;
// series picked by index and name; images fluoray cannot render refused by name; the
// shared tile-scan file against a numpy decoding of its memory block at test time;
// broken headers give errors that say why. LOF files (one image: header block, memory,
// XML block) written from their layout, in both XML forms, read as the same image.
#include "io/lif.h"
#include "io/lof.h"

#include <map>

#include <gtest/gtest.h>

#include "core/text.h"
#include "io/format.h"
#include "io/io_test_util.h"
#include "io/python_decoder.h"
#include "shared_data.h"

namespace fluoray {
namespace {

using testing::Bytes;
using testing::ThrowsWith;

void PutUtf16(Bytes *b, const std::string &ascii) {
    for (char c : ascii) b->push_back(uint8_t(c)), b->push_back(0);
}

struct LifImageSpec {
    std::string name, dims, channels, attachment;  // XML fragments
    Bytes data;
    int64_t statedSize = -1;  // Memory Size in the XML; -1: data.size()
};

// One LIF file: the images side by side under a root element, one memory block each
// (names MemBlock_1, 2, ...), plus the root's empty block.
Bytes WriteLif(const std::vector<LifImageSpec> &images, bool version1 = false,
               const std::string &xmlOverride = "") {
    std::string xml =
        "<LMSDataContainerHeader Version=\"" + std::string(version1 ? "1" : "2") +
        "\"><Element Name=\"test.lif\"><Memory Size=\"0\" MemoryBlockID=\"MemBlock_0\"/>"
        "<Children>";
    for (size_t i = 0; i < images.size(); ++i) {
        const LifImageSpec &im = images[i];
        std::string name = im.name, folder;
        const size_t slash = name.find('/');
        if (slash != std::string::npos)
            folder = name.substr(0, slash), name = name.substr(slash + 1);
        if (!folder.empty()) xml += "<Element Name=\"" + folder + "\"><Children>";
        const int64_t size = im.statedSize >= 0 ? im.statedSize : int64_t(im.data.size());
        xml += "<Element Name=\"" + name + "\"><Data><Image>" + im.attachment +
               "<ImageDescription><Channels>" + im.channels + "</Channels><Dimensions>" + im.dims +
               "</Dimensions></ImageDescription></Image></Data><Memory Size=\"" +
               std::to_string(size) + "\" MemoryBlockID=\"MemBlock_" + std::to_string(i + 1) +
               "\"/></Element>";
        if (!folder.empty()) xml += "</Children></Element>";
    }
    xml += "</Children></Element></LMSDataContainerHeader>";
    if (!xmlOverride.empty()) xml = xmlOverride;
    Bytes b;
    testing::PutLe(&b, 0x70, 4);
    testing::PutLe(&b, 5 + 2 * xml.size(), 4);
    b.push_back(0x2A);
    testing::PutLe(&b, xml.size(), 4);
    PutUtf16(&b, xml);
    auto block = [&](const std::string &name, const Bytes &data) {
        testing::PutLe(&b, 0x70, 4);
        testing::PutLe(&b, 0, 4);
        b.push_back(0x2A);
        testing::PutLe(&b, data.size(), version1 ? 4 : 8);
        b.push_back(0x2A);
        testing::PutLe(&b, name.size(), 4);
        PutUtf16(&b, name);
        b.insert(b.end(), data.begin(), data.end());
    };
    block("MemBlock_0", {});
    for (size_t i = 0; i < images.size(); ++i)
        block("MemBlock_" + std::to_string(i + 1), images[i].data);
    return b;
}

std::string DimXml(int id, int n, double lengthM, uint64_t inc, const char *unit = "m") {
    return "<DimensionDescription DimID=\"" + std::to_string(id) + "\" NumberOfElements=\"" +
           std::to_string(n) + "\" Origin=\"0\" Length=\"" + FormatDouble(lengthM) + "\" Unit=\"" +
           unit + "\" BitInc=\"0\" BytesInc=\"" + std::to_string(inc) + "\"/>";
}

std::string ChannelXml(int bits, uint64_t inc, const char *lut, int dataType = 0) {
    return "<ChannelDescription DataType=\"" + std::to_string(dataType) + "\" Resolution=\"" +
           std::to_string(bits) + "\" LUTName=\"" + lut + "\" BytesInc=\"" + std::to_string(inc) +
           "\"/>";
}

// A 4 x 3 x 2 stack of two 12-bit channels stored z-major with the channels interleaved
// per pixel (X stride 4 bytes: c0, c1): v(x, y, z, c) = 100 + x + 10y + 100z + 1000c.
LifImageSpec Stack16() {
    LifImageSpec s;
    s.name = "Folder/Stack16";
    s.channels = ChannelXml(12, 0, "Green") + ChannelXml(12, 2, "Magenta");
    // X 4 over 3 um, Y 3 over 1 um, Z 2 over -2 um (Leica stores a negative z length).
    s.dims = DimXml(1, 4, 3e-6, 4) + DimXml(2, 3, 1e-6, 16) + DimXml(3, 2, -2e-6, 48);
    for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 4; ++x)
                for (int c = 0; c < 2; ++c)
                    testing::PutLe(&s.data, 100 + x + 10 * y + 100 * z + 1000 * c, 2);
    return s;
}

LifImageSpec XzScan() {
    LifImageSpec s;
    s.name = "XZ";
    s.channels = ChannelXml(8, 0, "Gray");
    s.dims = DimXml(1, 4, 3e-6, 1) + DimXml(3, 5, 4e-6, 4);
    s.data.assign(20, 7);
    return s;
}

LifImageSpec Lambda() {
    LifImageSpec s;
    s.name = "Lambda";
    s.channels = ChannelXml(8, 0, "Gray");
    s.dims = DimXml(1, 2, 1e-6, 1) + DimXml(2, 2, 1e-6, 2) + DimXml(5, 3, 1e-7, 4);
    s.data.assign(12, 7);
    return s;
}

TEST(Lif, SeriesListedAndPickedByIndexAndName) {
    testing::TempDir dir;
    for (bool v1 : {false, true}) {
        const std::string p = dir / (v1 ? "v1.lif" : "v2.lif");
        testing::WriteFile(p, WriteLif({XzScan(), Stack16(), Lambda()}, v1));
        EXPECT_EQ(DetectFormat(p), "lif");
        ReadOptions o;
        o.seriesIndex = 1;
        for (const ReadOptions &opt : {o, [] {
                                           ReadOptions n;
                                           n.seriesName = "Stack16";
                                           return n;
                                       }()}) {
            Dataset d = ReadLif(p, opt);
            EXPECT_EQ(d.info.format, "lif");
            ASSERT_EQ(d.info.size, glm::ivec3(4, 3, 2));
            ASSERT_EQ(d.info.channels, 2);
            EXPECT_EQ(d.info.type, VoxelType::U16);
            EXPECT_EQ(d.info.bitsUsed, 12);
            for (int c = 0; c < 2; ++c)
                for (int z = 0; z < 2; ++z)
                    for (int y = 0; y < 3; ++y)
                        for (int x = 0; x < 4; ++x)
                            ASSERT_EQ(d.At(c, 0).Value(x, y, z),
                                      float(100 + x + 10 * y + 100 * z + 1000 * c));
            // Length / (N - 1): 3/3, 1/2, 2/1 um.
            EXPECT_DOUBLE_EQ(d.info.spacing.x, 1.0);
            EXPECT_DOUBLE_EQ(d.info.spacing.y, 0.5);
            EXPECT_DOUBLE_EQ(d.info.spacing.z, 2.0);
            EXPECT_TRUE(d.info.spacingFromFile);
            EXPECT_EQ(d.info.channelInfo[0].color, glm::vec3(0, 1, 0));
            EXPECT_EQ(d.info.channelInfo[1].color, glm::vec3(1, 0, 1));
            EXPECT_TRUE(d.info.channelInfo[1].hasColor);
            // Every series is listed, the unreadable ones with why.
            std::map<std::string, std::string> extra(d.info.extra.begin(), d.info.extra.end());
            EXPECT_EQ(extra["series"], "3");
            EXPECT_NE(extra["series 0"].find("XZ: 4x1x5"), std::string::npos) << extra["series 0"];
            EXPECT_NE(extra["series 0"].find("not readable"), std::string::npos);
            EXPECT_EQ(extra["series 1"], "Folder/Stack16: 4x3x2, 2c, 1t");
            EXPECT_NE(extra["series 2"].find("lambda"), std::string::npos);
        }
        // The full path names it too.
        ReadOptions full;
        full.seriesName = "Folder/Stack16";
        EXPECT_EQ(ReadLif(p, full).info.size, glm::ivec3(4, 3, 2));
    }
}

// A dataset address (io/format.h) carries its own series, over the options' one.
TEST(Lif, DatasetAddressPicksItsSeries) {
    testing::TempDir dir;
    const std::string p = dir / "a.lif";
    testing::WriteFile(p, WriteLif({XzScan(), Stack16(), Lambda()}));
    std::string file, series;
    SplitDatasetAddress(DatasetAddress(p, "Stack16"), &file, &series);
    EXPECT_EQ(file, p);
    EXPECT_EQ(series, "Stack16");
    EXPECT_EQ(DatasetAddress(p, ""), p);
    ReadOptions o;
    o.seriesIndex = 2;  // the lambda sweep, overridden by the address
    EXPECT_EQ(ReadDataset(DatasetAddress(p, "Stack16"), o).info.size, glm::ivec3(4, 3, 2));
    EXPECT_EQ(ReadDataset(DatasetAddress(p, "1")).At(1, 0).Value(3, 2, 1),
              float(100 + 3 + 20 + 100 + 1000));
    EXPECT_EQ(ReadDataset(DatasetAddress(p, "1")).info.path, p);
    EXPECT_TRUE(ThrowsWith([&] { ReadDataset(DatasetAddress(p, "5")); },
                           "series 5 requested, the file has 3"));
    EXPECT_TRUE(ThrowsWith([&] { SelectSeries(" ", &o); }, "names no series"));
}

TEST(Lif, UnrenderableImagesRefusedWithWhy) {
    testing::TempDir dir;
    const std::string p = dir / "a.lif";
    testing::WriteFile(p, WriteLif({XzScan(), Stack16(), Lambda()}));
    EXPECT_TRUE(ThrowsWith([&] { ReadLif(p); }, "series 0 \"XZ\" cannot be read: an XZ scan"));
    ReadOptions o;
    o.seriesIndex = 2;
    EXPECT_TRUE(ThrowsWith([&] { ReadLif(p, o); }, "a lambda sweep"));
    o.seriesIndex = 3;
    EXPECT_TRUE(ThrowsWith([&] { ReadLif(p, o); }, "series 3 requested, the file has 3"));
    ReadOptions n;
    n.seriesName = "nope";
    EXPECT_TRUE(ThrowsWith([&] { ReadLif(p, n); }, "no series named \"nope\""));
}

// Four 2 x 2 tiles at stage positions 1 um apart with 0.5 um pixels: offsets of 2 pixels
// (FlipX mirrors x); tile m holds 10m + x + 3y, u8, tiles outermost after Y.
TEST(Lif, TilesPlacedAtStagePositions) {
    for (bool flipX : {false, true}) {
        LifImageSpec s;
        s.name = "Tiles";
        s.channels = ChannelXml(8, 0, "Red");
        s.dims = DimXml(1, 2, 0.5e-6, 1) + DimXml(2, 2, 0.5e-6, 2) + DimXml(10, 4, 0, 4);
        s.attachment = "<Attachment Name=\"TileScanInfo\" FlipX=\"" + std::to_string(flipX) +
                       "\" FlipY=\"0\" SwapXY=\"0\">";
        const int field[4][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
        for (const auto &f : field)
            s.attachment += "<Tile FieldX=\"" + std::to_string(f[0]) + "\" FieldY=\"" +
                            std::to_string(f[1]) + "\" PosX=\"" + FormatDouble(1e-6 * f[0]) +
                            "\" PosY=\"" + FormatDouble(1e-6 * f[1] + 0.01) + "\"/>";
        s.attachment += "</Attachment>";
        for (int m = 0; m < 4; ++m)
            for (int y = 0; y < 2; ++y)
                for (int x = 0; x < 2; ++x) s.data.push_back(uint8_t(10 * m + x + 3 * y));
        testing::TempDir dir;
        testing::WriteFile(dir / "t.lif", WriteLif({s}));
        Dataset d = ReadLif(dir / "t.lif");
        ASSERT_EQ(d.info.size, glm::ivec3(4, 4, 1));
        for (int m = 0; m < 4; ++m) {
            const int ox = flipX ? 2 - 2 * field[m][0] : 2 * field[m][0], oy = 2 * field[m][1];
            for (int y = 0; y < 2; ++y)
                for (int x = 0; x < 2; ++x)
                    EXPECT_EQ(d.At(0, 0).Value(ox + x, oy + y, 0), float(10 * m + x + 3 * y))
                        << "tile " << m << " flipX " << flipX;
        }
    }
}

TEST(Lif, BadFiles) {
    testing::TempDir dir;
    auto fails = [&](const Bytes &b, const std::string &part) {
        const std::string p = dir / "bad.lif";
        testing::WriteFile(p, b);
        return ThrowsWith([&] { ReadLif(p); }, p + ": ") && ThrowsWith([&] { ReadLif(p); }, part);
    };
    EXPECT_TRUE(fails(Bytes(8, 0), "not a LIF file"));
    EXPECT_TRUE(fails(WriteLif({}, false, "<LMSDataContainerHeader><Element"), "does not parse"));
    // The XML says more bytes than the block holds.
    LifImageSpec big = Stack16();
    big.statedSize = int64_t(big.data.size()) + 2;
    EXPECT_TRUE(fails(WriteLif({big}), "XML says 98 bytes, memory block MemBlock_1 holds 96"));
    // Dimensions that address past the image's memory.
    LifImageSpec strides = Stack16();
    strides.dims = DimXml(1, 4, 3e-6, 4) + DimXml(2, 3, 1e-6, 16) + DimXml(3, 2000000, 2e-6, 48);
    EXPECT_TRUE(fails(WriteLif({strides}), "address"));
    // A truncated memory block.
    Bytes cut = WriteLif({Stack16()});
    cut.resize(cut.size() - 10);
    EXPECT_TRUE(fails(cut, "truncated: memory block MemBlock_1"));
    // A 24-bit sample type.
    LifImageSpec odd = Stack16();
    odd.channels = ChannelXml(24, 0, "Red");
    EXPECT_TRUE(fails(WriteLif({odd}), "samples of 24 bits"));
}

// The shared LAS AF tile scan (MANIFEST.tsv: TileScan_001, X64 Y64 Z3 T2 C2, M=4, uint8;
// the tile dimension stored between Z and T). Its memory block is decoded here by numpy
// from the XML's BytesInc strides, independently of the reader; the tiles are expected
// at their TileScanInfo stage positions over the pixel size (250 um / 63).
TEST(Lif, RealTileScanMatchesNumpyDecoding) {
    const std::string dataDir = testing::DataDir();
    if (dataDir.empty()) FLUORAY_SKIP_WITHOUT_SHARED("FLUORAY_DATA_DIR (shared/data) absent");
    const std::string path = dataDir + "/leica_PR2729_frameOrderCombinedScanTypes.lif";
    Dataset d = ReadDataset(path);
    EXPECT_EQ(d.info.format, "lif");
    ASSERT_EQ(d.info.channels, 2);
    ASSERT_EQ(d.info.frames, 2);
    EXPECT_EQ(d.info.type, VoxelType::U8);
    EXPECT_NEAR(d.info.spacing.x, 250.0 / 63.0, 1e-9);
    EXPECT_NEAR(d.info.spacing.z, 12.45523 / 2.0, 1e-9);
    EXPECT_EQ(d.info.channelInfo[0].color, glm::vec3(0, 1, 0));  // LUTName Green
    EXPECT_EQ(d.info.channelInfo[1].color, glm::vec3(1, 0, 0));  // LUTName Red
    if (!testing::PythonHas("numpy")) GTEST_SKIP() << "python3-numpy absent";
    bool ok = false;
    // Prints, per tile, its stage position (PosX, PosY), then its voxels in (t, c, z, y, x)
    // order, decoded from the memory block with the XML's strides.
    const std::string out = testing::RunPython(
        "import sys, struct, numpy as np, xml.etree.ElementTree as ET\n"
        "b = open(sys.argv[1], \"rb\").read()\n"
        "n = struct.unpack_from(\"<I\", b, 9)[0]\n"
        "root = ET.fromstring(b[13:13 + 2 * n].decode(\"utf-16-le\"))\n"
        "o = 13 + 2 * n\n"
        "blocks = {}\n"
        "while o < len(b):\n"
        "    size = struct.unpack_from(\"<Q\", b, o + 9)[0]\n"
        "    k = struct.unpack_from(\"<I\", b, o + 18)[0]\n"
        "    name = b[o + 22:o + 22 + 2 * k].decode(\"utf-16-le\")\n"
        "    blocks[name] = o + 22 + 2 * k\n"
        "    o = blocks[name] + size\n"
        "el = [e for e in root.iter(\"Element\") if e.get(\"Name\") == \"TileScan_001\"][0]\n"
        "base = blocks[el.find(\"Memory\").get(\"MemoryBlockID\")]\n"
        "dims = {int(d.get(\"DimID\")): (int(d.get(\"NumberOfElements\")), "
        "int(d.get(\"BytesInc\")))"
        " for d in el.iter(\"DimensionDescription\")}\n"
        "chans = [int(c.get(\"BytesInc\")) for c in el.iter(\"ChannelDescription\")]\n"
        "a = np.frombuffer(b, np.uint8)\n"
        "for m, tile in enumerate(el.iter(\"Tile\")):\n"
        "    print(tile.get(\"PosX\"), tile.get(\"PosY\"))\n"
        "    T, C, Z, Y, X = np.meshgrid(*[np.arange(k) for k in (dims[4][0], len(chans),"
        " dims[3][0], dims[2][0], dims[1][0])], indexing=\"ij\")\n"
        "    v = a[base + np.array(chans)[C] + m * dims[10][1] + T * dims[4][1] + Z * dims[3][1]"
        " + Y * dims[2][1] + X * dims[1][1]].ravel().tolist()\n"
        "    print(\" \".join(map(str, v)))\n",
        {path}, &ok);
    ASSERT_TRUE(ok) << out.substr(0, 2000);
    std::vector<double> v = testing::ParseNumbers(out);
    const size_t perTile = 2 + 2 * 2 * 3 * 64 * 64;
    ASSERT_EQ(v.size(), 4 * perTile);
    // Paint the expected canvas tile by tile, later over earlier.
    const double pixelM = 250e-6 / 63.0;
    double minX = 1e9, minY = 1e9;
    for (int m = 0; m < 4; ++m)
        minX = std::min(minX, v[m * perTile]), minY = std::min(minY, v[m * perTile + 1]);
    std::vector<int> expect(size_t(2 * 2 * 3) * size_t(d.info.size.x) * size_t(d.info.size.y), -1);
    int maxX = 0, maxY = 0;
    for (int m = 0; m < 4; ++m) {
        const int ox = int(std::lround((v[m * perTile] - minX) / pixelM));
        const int oy = int(std::lround((v[m * perTile + 1] - minY) / pixelM));
        maxX = std::max(maxX, ox + 64), maxY = std::max(maxY, oy + 64);
        ASSERT_LE(ox + 64, d.info.size.x);
        ASSERT_LE(oy + 64, d.info.size.y);
        size_t i = m * perTile + 2;
        for (int t = 0; t < 2; ++t)
            for (int c = 0; c < 2; ++c)
                for (int z = 0; z < 3; ++z)
                    for (int y = 0; y < 64; ++y)
                        for (int x = 0; x < 64; ++x)
                            expect[(((size_t(t) * 2 + c) * 3 + z) * d.info.size.y + oy + y) *
                                       d.info.size.x +
                                   ox + x] = int(v[i++]);
    }
    EXPECT_EQ(glm::ivec2(maxX, maxY), glm::ivec2(d.info.size.x, d.info.size.y));
    size_t i = 0;
    for (int t = 0; t < 2; ++t)
        for (int c = 0; c < 2; ++c)
            for (int z = 0; z < 3; ++z)
                for (int y = 0; y < d.info.size.y; ++y)
                    for (int x = 0; x < d.info.size.x; ++x, ++i)
                        if (expect[i] >= 0)
                            ASSERT_EQ(d.At(c, t).Value(x, y, z), float(expect[i]))
                                << x << "," << y << "," << z << " c" << c << " t" << t;
}

// A LOF file of one image: the header block ("LMS_Object_File", versions 2.0, memory
// size), the memory, then the XML block. `bareData`: the older form, <Data> as the root.
Bytes WriteLof(const LifImageSpec &im, bool bareData = false,
               const std::string &typeName = "LMS_Object_File") {
    const std::string image = "<Data><Image>" + im.attachment + "<ImageDescription><Channels>" +
                              im.channels + "</Channels><Dimensions>" + im.dims +
                              "</Dimensions></ImageDescription></Image></Data>";
    const std::string xml = bareData ? image
                                     : "<LMSDataContainerHeader Version=\"2\"><Element Name=\"" +
                                           im.name + "\">" + image +
                                           "</Element></LMSDataContainerHeader>";
    Bytes b;
    testing::PutLe(&b, 0x70, 4);
    testing::PutLe(&b, 1 + 4 + 2 * typeName.size() + 5 + 5 + 9, 4);
    b.push_back(0x2A);
    testing::PutLe(&b, typeName.size(), 4);
    PutUtf16(&b, typeName);
    b.push_back(0x2A);
    testing::PutLe(&b, 2, 4);
    b.push_back(0x2A);
    testing::PutLe(&b, 0, 4);
    b.push_back(0x2A);
    testing::PutLe(&b, im.data.size(), 8);
    b.insert(b.end(), im.data.begin(), im.data.end());
    testing::PutLe(&b, 0x70, 4);
    testing::PutLe(&b, 5 + 2 * xml.size(), 4);
    b.push_back(0x2A);
    testing::PutLe(&b, xml.size(), 4);
    PutUtf16(&b, xml);
    return b;
}

TEST(Lof, OneImageReadAsInALif) {
    testing::TempDir dir;
    LifImageSpec s = Stack16();
    s.name = "Stack16";
    for (bool bare : {false, true}) {
        // Named .bin: the header, not the extension, says LOF.
        const std::string p = dir / (bare ? "bare.bin" : "full.bin");
        testing::WriteFile(p, WriteLof(s, bare));
        EXPECT_EQ(DetectFormat(p), "lof");
        Dataset d = ReadDataset(p);
        EXPECT_EQ(d.info.format, "lof");
        ASSERT_EQ(d.info.size, glm::ivec3(4, 3, 2));
        ASSERT_EQ(d.info.channels, 2);
        EXPECT_EQ(d.info.type, VoxelType::U16);
        EXPECT_EQ(d.info.bitsUsed, 12);
        for (int c = 0; c < 2; ++c)
            for (int z = 0; z < 2; ++z)
                for (int y = 0; y < 3; ++y)
                    for (int x = 0; x < 4; ++x)
                        ASSERT_EQ(d.At(c, 0).Value(x, y, z),
                                  float(100 + x + 10 * y + 100 * z + 1000 * c));
        EXPECT_DOUBLE_EQ(d.info.spacing.x, 1.0);
        EXPECT_DOUBLE_EQ(d.info.spacing.y, 0.5);
        EXPECT_DOUBLE_EQ(d.info.spacing.z, 2.0);
        EXPECT_EQ(d.info.channelInfo[0].color, glm::vec3(0, 1, 0));
        EXPECT_EQ(d.info.channelInfo[1].color, glm::vec3(1, 0, 1));
        std::map<std::string, std::string> extra(d.info.extra.begin(), d.info.extra.end());
        EXPECT_EQ(extra["lof version"], "2.0");
        EXPECT_EQ(extra["image"], (bare ? "bare.bin" : "Stack16") + std::string(": 4x3x2, 2c, 1t"));
    }
    // By extension too, and a LIF of the same image reads the same voxels.
    testing::WriteFile(dir / "s.lof", WriteLof(s));
    testing::WriteFile(dir / "s.lif", WriteLif({s}));
    Dataset lof = ReadLof(dir / "s.lof"), lif = ReadLif(dir / "s.lif");
    for (int c = 0; c < 2; ++c) EXPECT_EQ(lof.At(c, 0).bytes, lif.At(c, 0).bytes);
}

TEST(Lof, BadFiles) {
    testing::TempDir dir;
    auto fails = [&](const Bytes &b, const std::string &part) {
        const std::string p = dir / "bad.lof";
        testing::WriteFile(p, b);
        return ThrowsWith([&] { ReadLof(p); }, p + ": ") && ThrowsWith([&] { ReadLof(p); }, part);
    };
    const Bytes good = WriteLof(Stack16());
    EXPECT_TRUE(fails(Bytes(good.begin(), good.begin() + 12), "not a LOF file"));
    EXPECT_TRUE(fails(WriteLof(Stack16(), false, "LMS_Other_File!"), "not LMS_Object_File"));
    // The memory size runs past the end (the size field is at 13 + 30 + 11).
    Bytes big = good;
    big[13 + 30 + 11 + 5] = 1;
    EXPECT_TRUE(fails(big, "truncated: the memory block"));
    // The XML block is cut, or its text is not XML.
    EXPECT_TRUE(fails(Bytes(good.begin(), good.end() - 40), "XML block"));
    LifImageSpec broken = Stack16();
    broken.dims = "<DimensionDescription";
    EXPECT_TRUE(fails(WriteLof(broken), "XML does not parse"));
    // Strides beyond the memory block, and an image fluoray does not render.
    LifImageSpec strides = Stack16();
    strides.dims = DimXml(1, 4, 3e-6, 4) + DimXml(2, 3, 1e-6, 16) + DimXml(3, 3, 2e-6, 48);
    EXPECT_TRUE(fails(WriteLof(strides), "address 144 bytes, its memory holds 96"));
    EXPECT_TRUE(fails(WriteLof(XzScan()), "cannot be read: an XZ scan"));
}

}  // namespace
}  // namespace fluoray
