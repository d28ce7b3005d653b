// CZI reader: minimal ZISRAW files assembled here (file header, metadata, subblocks,
// directory) read back voxel-exact, in each compression the reader supports; and the
// real two-scene Zeiss file of the shared data (NEUBIAS training-resources, CC-BY-4.0).
#include "io/czi.h"

#include <zstd.h>
#include <cstring>

#include <map>

#include <cstdio>
#include <cstdlib>

// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>

#include <gtest/gtest.h>

#include "io/io_test_util.h"
#include "io/python_decoder.h"

// jxrlib's header defines min and max as macros: after the standard headers, then dropped.
#include <JXRGlue.h>
#undef min
#undef max

namespace fluoray {
namespace {

using testing::Bytes;
using testing::PutLe;
using testing::ThrowsWith;

struct Dim {
    char name;
    int start, size;
    int stored = -1;  // stored size; -1: size (a pyramid level stores fewer pixels)
};

Bytes Segment(const std::string &id, const Bytes &data) {
    Bytes b(16, 0);
    std::memcpy(b.data(), id.data(), id.size());
    PutLe(&b, data.size(), 8);
    PutLe(&b, data.size(), 8);
    b.insert(b.end(), data.begin(), data.end());
    return b;
}

Bytes Entry(int pixelType, uint64_t filePos, int compression, const std::vector<Dim> &dims) {
    Bytes b = {'D', 'V'};
    PutLe(&b, pixelType, 4);
    PutLe(&b, filePos, 8);
    PutLe(&b, 0, 4);  // file part
    PutLe(&b, compression, 4);
    b.push_back(0);  // pyramid type
    b.insert(b.end(), 5, 0);
    PutLe(&b, dims.size(), 4);
    for (const Dim &d : dims) {
        b.push_back(uint8_t(d.name));
        b.insert(b.end(), 3, 0);
        PutLe(&b, uint32_t(d.start), 4);
        PutLe(&b, d.size, 4);
        PutLe(&b, 0, 4);  // start coordinate (float)
        PutLe(&b, d.stored >= 0 ? d.stored : d.size, 4);
    }
    return b;
}

struct Block {
    std::vector<Dim> dims;
    Bytes data;  // as stored (compressed or not)
    int compression = 0;
};

// Assembles a whole CZI: file header, metadata (if any), subblocks, directory.
Bytes MakeCzi(const std::vector<Block> &blocks, const std::string &xml, int pixelType = 1) {
    Bytes file;
    Bytes header(80, 0);
    PutLe(&header, 0, 0);
    header[0] = 1;  // major version
    file = Segment("ZISRAWFILE", header);
    uint64_t metaPos = 0;
    if (!xml.empty()) {
        metaPos = file.size();
        Bytes m;
        PutLe(&m, xml.size(), 4);
        PutLe(&m, 0, 4);
        m.resize(256, 0);
        m.insert(m.end(), xml.begin(), xml.end());
        Bytes s = Segment("ZISRAWMETADATA", m);
        file.insert(file.end(), s.begin(), s.end());
    }
    Bytes entries;
    for (const Block &bl : blocks) {
        uint64_t pos = file.size();
        Bytes e = Entry(pixelType, pos, bl.compression, bl.dims);
        entries.insert(entries.end(), e.begin(), e.end());
        Bytes d;
        PutLe(&d, 0, 4);  // metadata size
        PutLe(&d, 0, 4);  // attachment size
        PutLe(&d, bl.data.size(), 8);
        d.insert(d.end(), e.begin(), e.end());
        if (d.size() < 256) d.resize(256, 0);
        d.insert(d.end(), bl.data.begin(), bl.data.end());
        Bytes s = Segment("ZISRAWSUBBLOCK", d);
        file.insert(file.end(), s.begin(), s.end());
    }
    uint64_t dirPos = file.size();
    Bytes dir;
    PutLe(&dir, blocks.size(), 4);
    dir.resize(128, 0);
    dir.insert(dir.end(), entries.begin(), entries.end());
    Bytes s = Segment("ZISRAWDIRECTORY", dir);
    file.insert(file.end(), s.begin(), s.end());
    // Patch the directory and metadata positions into the file header.
    for (int i = 0; i < 8; ++i) {
        file[32 + 52 + i] = uint8_t(dirPos >> (8 * i));
        file[32 + 60 + i] = uint8_t(metaPos >> (8 * i));
    }
    return file;
}

// Gray16 plane of 4x3: v = 1000·c + 100·z + 10·y + x + 7·scene.
Bytes Plane16(int c, int z, int scene = 0) {
    Bytes b;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 4; ++x) PutLe(&b, 1000 * c + 100 * z + 10 * y + x + 7 * scene, 2);
    return b;
}

const char *kXml =
    "<ImageDocument><Metadata><Information><Image><PixelType>Gray16</PixelType>"
    "<ComponentBitCount>12</ComponentBitCount><Dimensions><Channels>"
    "<Channel Id=\"a\" Name=\"GFP\"><ExcitationWavelength>488</ExcitationWavelength>"
    "<EmissionWavelength>510.5</EmissionWavelength></Channel>"
    "<Channel Id=\"b\" Name=\"RFP\"><ExcitationWavelength>561</ExcitationWavelength></Channel>"
    "</Channels></Dimensions></Image></Information>"
    "<Scaling><Items><Distance Id=\"X\"><Value>2.5e-007</Value></Distance>"
    "<Distance Id=\"Y\"><Value>2.5e-007</Value></Distance>"
    "<Distance Id=\"Z\"><Value>1.5e-006</Value></Distance></Items></Scaling>"
    "<DisplaySetting><Channels><Channel Id=\"a\"><Color>#FF00FF00</Color></Channel>"
    "<Channel Id=\"b\"><Color>#FFFF0000</Color></Channel></Channels></DisplaySetting>"
    "</Metadata></ImageDocument>";

void ExpectPlanes(const Dataset &d, int channels, int planes, int scene = 0) {
    ASSERT_EQ(d.info.size, glm::ivec3(4, 3, planes));
    ASSERT_EQ(d.info.channels, channels);
    for (int c = 0; c < channels; ++c)
        for (int z = 0; z < planes; ++z)
            for (int y = 0; y < 3; ++y)
                for (int x = 0; x < 4; ++x)
                    ASSERT_EQ(d.At(c, 0).Value(x, y, z),
                              float(1000 * c + 100 * z + 10 * y + x + 7 * scene))
                        << c << " " << z << " " << y << " " << x;
}

TEST(Czi, UncompressedChannelsPlanesAndMetadata) {
    testing::TempDir dir;
    std::vector<Block> blocks;
    // Written out of order (z descending) and with a Z start offset of 5: the reader
    // orders by index and subtracts the minimum.
    for (int z = 2; z >= 0; --z)
        for (int c = 0; c < 2; ++c)
            blocks.push_back(
                {{{'X', 0, 4}, {'Y', 0, 3}, {'C', c, 1}, {'Z', 5 + z, 1}}, Plane16(c, z)});
    testing::WriteFile(dir / "a.czi", MakeCzi(blocks, kXml));
    Dataset d = ReadCzi(dir / "a.czi");
    EXPECT_EQ(d.info.format, "czi");
    ExpectPlanes(d, 2, 3);
    EXPECT_NEAR(d.info.spacing.x, 0.25, 1e-12);
    EXPECT_NEAR(d.info.spacing.z, 1.5, 1e-12);
    EXPECT_TRUE(d.info.spacingFromFile);
    EXPECT_EQ(d.info.bitsUsed, 12);
    EXPECT_EQ(d.At(0, 0).headerMax, 4095.0f);
    EXPECT_EQ(d.info.channelInfo[0].name, "GFP");
    EXPECT_EQ(d.info.channelInfo[0].excitationNm, 488.0);
    EXPECT_EQ(d.info.channelInfo[0].emissionNm, 510.5);
    EXPECT_EQ(d.info.channelInfo[1].name, "RFP");
    EXPECT_TRUE(d.info.channelInfo[1].hasColor);
    EXPECT_EQ(d.info.channelInfo[1].color, glm::vec3(1, 0, 0));
    EXPECT_EQ(d.info.channelInfo[0].color, glm::vec3(0, 1, 0));
}

TEST(Czi, ZstdSchemaZeroAndOneHiLo) {
    testing::TempDir dir;
    auto zstd = [](const Bytes &in) {
        Bytes out(ZSTD_compressBound(in.size()));
        out.resize(ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3));
        return out;
    };
    std::vector<Block> blocks;
    for (int z = 0; z < 2; ++z) {
        Bytes raw = Plane16(0, z);
        if (z == 0) {
            blocks.push_back({{{'X', 0, 4}, {'Y', 0, 3}, {'Z', z, 1}}, zstd(raw), 5});
        } else {
            // Schema 1 with hi/lo packing: all low bytes, then all high bytes.
            Bytes packed(raw.size());
            size_t n = raw.size() / 2;
            for (size_t i = 0; i < n; ++i) packed[i] = raw[2 * i], packed[n + i] = raw[2 * i + 1];
            Bytes data = {3, 1, 1};  // header size 3; chunk 1: hi/lo on
            Bytes z1 = zstd(packed);
            data.insert(data.end(), z1.begin(), z1.end());
            blocks.push_back({{{'X', 0, 4}, {'Y', 0, 3}, {'Z', z, 1}}, data, 6});
        }
    }
    testing::WriteFile(dir / "z.czi", MakeCzi(blocks, ""));
    Dataset d = ReadCzi(dir / "z.czi");
    ExpectPlanes(d, 1, 2);
    EXPECT_FALSE(d.info.spacingFromFile);
}

TEST(Czi, ScenesAndMosaic) {
    testing::TempDir dir;
    std::vector<Block> blocks;
    for (int s = 0; s < 2; ++s)
        blocks.push_back({{{'X', 0, 4}, {'Y', 0, 3}, {'S', s, 1}}, Plane16(0, 0, s)});
    testing::WriteFile(dir / "s.czi", MakeCzi(blocks, ""));
    Dataset d0 = ReadCzi(dir / "s.czi");
    ExpectPlanes(d0, 1, 1, 0);
    ReadOptions o;
    o.seriesIndex = 1;
    ExpectPlanes(ReadCzi(dir / "s.czi", o), 1, 1, 1);
    bool found = false;
    for (auto &[k, val] : d0.info.extra) found |= k == "scenes" && val == "2";
    EXPECT_TRUE(found);
    o.seriesIndex = 2;
    EXPECT_TRUE(ThrowsWith([&] { ReadCzi(dir / "s.czi", o); }, "the file has 2"));

    // Two mosaic tiles side by side at X = 10 and 14: one 8x3 canvas.
    std::vector<Block> tiles = {{{{'X', 10, 4}, {'Y', 0, 3}, {'M', 0, 1}}, Plane16(0, 0)},
                                {{{'X', 14, 4}, {'Y', 0, 3}, {'M', 1, 1}}, Plane16(0, 1)}};
    testing::WriteFile(dir / "m.czi", MakeCzi(tiles, ""));
    Dataset m = ReadCzi(dir / "m.czi");
    ASSERT_EQ(m.info.size, glm::ivec3(8, 3, 1));
    EXPECT_EQ(m.At(0, 0).Value(1, 2, 0), float(10 * 2 + 1));
    EXPECT_EQ(m.At(0, 0).Value(5, 2, 0), float(100 + 10 * 2 + 1));
}

// Scenes are series: listed with their shapes, named by the metadata, picked by name; a
// pyramid subblock (a reduced level over both tiles) is not part of the level-0 canvas.
TEST(Czi, ScenesAsNamedSeriesAndPyramidLevelZero) {
    testing::TempDir dir;
    std::vector<Block> blocks;
    for (int s = 0; s < 2; ++s)
        blocks.push_back({{{'X', 0, 4}, {'Y', 0, 3}, {'S', s, 1}}, Plane16(0, 0, s)});
    blocks.push_back({{{'X', 10, 4}, {'Y', 0, 3}, {'S', 2, 1}, {'M', 0, 1}}, Plane16(0, 0, 2)});
    blocks.push_back({{{'X', 14, 4}, {'Y', 0, 3}, {'S', 2, 1}, {'M', 1, 1}}, Plane16(0, 1, 2)});
    blocks.push_back({{{'X', 10, 8, 4}, {'Y', 0, 6, 3}, {'S', 2, 1}}, Plane16(0, 9, 2)});
    const std::string xml =
        "<ImageDocument><Metadata><Information><Image><Dimensions><S><Scenes>"
        "<Scene Index=\"0\" Name=\"Well A1\"/><Scene Index=\"2\" Name=\"Tiles\"/>"
        "</Scenes></S></Dimensions></Image></Information></Metadata></ImageDocument>";
    testing::WriteFile(dir / "s.czi", MakeCzi(blocks, xml));
    ReadOptions o;
    o.seriesName = "Tiles";
    Dataset d = ReadCzi(dir / "s.czi", o);
    ASSERT_EQ(d.info.size, glm::ivec3(8, 3, 1));
    EXPECT_EQ(d.At(0, 0).Value(1, 2, 0), float(10 * 2 + 1 + 14));
    EXPECT_EQ(d.At(0, 0).Value(5, 2, 0), float(100 + 10 * 2 + 1 + 14));
    std::map<std::string, std::string> extra(d.info.extra.begin(), d.info.extra.end());
    EXPECT_EQ(extra["series"], "3");
    EXPECT_EQ(extra["series 0"], "Well A1: 4x3x1, 1c, 1t");
    EXPECT_EQ(extra["series 1"], "scene 1: 4x3x1, 1c, 1t");
    EXPECT_EQ(extra["series 2"], "Tiles: 8x3x1, 1c, 1t, 2 tiles");
    o.seriesName = "Well A1";
    ExpectPlanes(ReadCzi(dir / "s.czi", o), 1, 1, 0);
    o.seriesName = "B2";
    EXPECT_TRUE(ThrowsWith([&] { ReadCzi(dir / "s.czi", o); }, "no scene named \"B2\""));
}

TEST(Czi, BadInputSaysWhy) {
    testing::TempDir dir;
    std::vector<Block> one = {{{{'X', 0, 4}, {'Y', 0, 3}}, Plane16(0, 0)}};
    Bytes good = MakeCzi(one, "");
    testing::WriteFile(dir / "magic.czi", Bytes(200, 'x'));
    EXPECT_TRUE(ThrowsWith([&] { ReadCzi(dir / "magic.czi"); }, "magic.czi: not a CZI file"));
    Bytes trunc(good.begin(), good.begin() + long(good.size() - 40));
    testing::WriteFile(dir / "trunc.czi", trunc);
    EXPECT_TRUE(ThrowsWith([&] { ReadCzi(dir / "trunc.czi"); }, "truncated"));
    std::vector<Block> lzw = {{{{'X', 0, 4}, {'Y', 0, 3}}, Bytes(10, 0), 2}};
    testing::WriteFile(dir / "lzw.czi", MakeCzi(lzw, ""));
    EXPECT_TRUE(ThrowsWith([&] { ReadCzi(dir / "lzw.czi"); }, "LZW compression (2) not supported"));
    std::vector<Block> jxr = {{{{'X', 0, 4}, {'Y', 0, 3}}, Bytes(10, 0), 4}};
    testing::WriteFile(dir / "jxr.czi", MakeCzi(jxr, ""));
    EXPECT_TRUE(ThrowsWith([&] { ReadCzi(dir / "jxr.czi"); }, "not JPEG XR data"));
    testing::WriteFile(dir / "xml.czi", MakeCzi(one, "<ImageDocument><Metadata>"));
    EXPECT_TRUE(ThrowsWith([&] { ReadCzi(dir / "xml.czi"); }, "metadata XML does not parse"));
    std::vector<Block> shortData = {{{{'X', 0, 4}, {'Y', 0, 3}}, Bytes(5, 0)}};
    testing::WriteFile(dir / "short.czi", MakeCzi(shortData, ""));
    EXPECT_TRUE(ThrowsWith([&] { ReadCzi(dir / "short.czi"); }, "holds 5 bytes, needs 24"));
    std::vector<Block> huge = {{{{'X', 0, 1 << 29}, {'Y', 0, 1 << 29}}, Bytes(5, 0)}};
    testing::WriteFile(dir / "huge.czi", MakeCzi(huge, ""));
    EXPECT_TRUE(ThrowsWith([&] { ReadCzi(dir / "huge.czi"); }, "more than the file holds"));
}

}  // namespace
}  // namespace fluoray

namespace fluoray {
namespace {

// A JPEG XR codestream of `pixels` (w x h, `format`), lossless (quantisation 1), written
// by jxrlib's encoder to a file and read back.
Bytes EncodeJxr(const std::string &path, const Bytes &pixels, int w, int h,
                const PKPixelFormatGUID &format, int bytesPerPixel) {
    WMPStream *stream = nullptr;
    PKImageEncode *enc = nullptr;
    if (CreateWS_File(&stream, path.c_str(), "wb") < 0 || PKImageEncode_Create_WMP(&enc) < 0)
        return {};
    CWMIStrCodecParam p{};
    p.uiDefaultQPIndex = 1;  // lossless
    p.cfColorFormat = bytesPerPixel >= 3 ? YUV_444 : Y_ONLY;
    p.bdBitDepth = BD_LONG;
    p.olOverlap = OL_ONE;
    p.bfBitstreamFormat = SPATIAL;
    p.sbSubband = SB_ALL;
    enc->Initialize(enc, stream, &p, sizeof p);
    enc->SetPixelFormat(enc, format);
    enc->SetSize(enc, w, h);
    enc->SetResolution(enc, 96, 96);
    enc->WritePixels(enc, U32(h), const_cast<uint8_t *>(pixels.data()), U32(w * bytesPerPixel));
    enc->Release(&enc);  // writes the index table and closes the file
    return testing::ReadAll(path);
}

// Subblocks in JPEG XR, encoded by jxrlib: lossless, so the values written come back.
TEST(Czi, JpegXrSubblocksFromJxrlibsEncoder) {
    testing::TempDir dir;
    // Gray16: two z planes of 37 x 21 (not a multiple of the 16-pixel macroblock).
    const int w = 37, h = 21;
    std::vector<Block> blocks;
    for (int z = 0; z < 2; ++z) {
        Bytes px;
        for (int i = 0; i < w * h; ++i) PutLe(&px, uint32_t(i * 61 + 1000 * z + 3) & 0xFFFF, 2);
        blocks.push_back({{{'X', 0, w}, {'Y', 0, h}, {'Z', z, 1}},
                          EncodeJxr(dir / "g.jxr", px, w, h, GUID_PKPixelFormat16bppGray, 2),
                          4});
    }
    testing::WriteFile(dir / "g16.czi", MakeCzi(blocks, "", /*Gray16*/ 1));
    Dataset d = ReadCzi(dir / "g16.czi");
    ASSERT_EQ(d.info.size, glm::ivec3(w, h, 2));
    for (int z = 0; z < 2; ++z)
        for (int i = 0; i < w * h; ++i)
            ASSERT_EQ(d.At(0, 0).Value(i % w, i / w, z),
                      float(uint32_t(i * 61 + 1000 * z + 3) & 0xFFFF));
    // Gray8 and Bgr24 (stored B, G, R; channels come out R, G, B).
    Bytes g8, bgr;
    for (int i = 0; i < w * h; ++i) {
        g8.push_back(uint8_t(i * 7));
        bgr.insert(bgr.end(), {uint8_t(i), uint8_t(2 * i + 1), uint8_t(255 - i % 256)});
    }
    std::vector<Block> b8 = {{{{'X', 0, w}, {'Y', 0, h}},
                              EncodeJxr(dir / "g8.jxr", g8, w, h, GUID_PKPixelFormat8bppGray, 1),
                              4}};
    testing::WriteFile(dir / "g8.czi", MakeCzi(b8, "", /*Gray8*/ 0));
    Dataset e = ReadCzi(dir / "g8.czi");
    for (int i = 0; i < w * h; ++i)
        ASSERT_EQ(e.At(0, 0).Value(i % w, i / w, 0), float(uint8_t(i * 7)));
    std::vector<Block> b24 = {{{{'X', 0, w}, {'Y', 0, h}},
                               EncodeJxr(dir / "bgr.jxr", bgr, w, h, GUID_PKPixelFormat24bppBGR, 3),
                               4}};
    testing::WriteFile(dir / "bgr.czi", MakeCzi(b24, "", /*Bgr24*/ 3));
    Dataset c = ReadCzi(dir / "bgr.czi");
    ASSERT_EQ(c.info.channels, 3);
    for (int i = 0; i < w * h; ++i) {
        ASSERT_EQ(c.At(0, 0).Value(i % w, i / w, 0), float(uint8_t(255 - i % 256))) << i;  // R
        ASSERT_EQ(c.At(1, 0).Value(i % w, i / w, 0), float(uint8_t(2 * i + 1))) << i;      // G
        ASSERT_EQ(c.At(2, 0).Value(i % w, i / w, 0), float(uint8_t(i))) << i;              // B
    }
    // A JPEG XR image of another size than its subblock says.
    std::vector<Block> wrong = {{{{'X', 0, w + 1}, {'Y', 0, h}}, b8[0].data, 4}};
    testing::WriteFile(dir / "wrong.czi", MakeCzi(wrong, "", 0));
    EXPECT_TRUE(ThrowsWith([&] { ReadCzi(dir / "wrong.czi"); }, "JPEG-XR image is 37x21"));
}

// Subblocks in JPEG (lossy): the reader's voxels equal Pillow's decoding of the same
// JPEG bytes, run at test time.
TEST(Czi, JpegSubblocksMatchPillow) {
    testing::TempDir dir;
    const int w = 20, h = 12;
    jpeg_compress_struct cinfo{};
    jpeg_error_mgr err{};
    cinfo.err = jpeg_std_error(&err);
    jpeg_create_compress(&cinfo);
    unsigned char *mem = nullptr;
    unsigned long memSize = 0;
    jpeg_mem_dest(&cinfo, &mem, &memSize);
    cinfo.image_width = w, cinfo.image_height = h, cinfo.input_components = 3;
    cinfo.in_color_space = JCS_RGB;
    jpeg_set_defaults(&cinfo);
    jpeg_set_quality(&cinfo, 85, TRUE);
    jpeg_start_compress(&cinfo, TRUE);
    for (int y = 0; y < h; ++y) {
        std::vector<JSAMPLE> row;
        for (int x = 0; x < w; ++x)
            row.insert(row.end(), {JSAMPLE(10 * x), JSAMPLE(20 * y), JSAMPLE(128)});
        JSAMPROW r = row.data();
        jpeg_write_scanlines(&cinfo, &r, 1);
    }
    jpeg_finish_compress(&cinfo);
    const Bytes jpeg(mem, mem + memSize);
    jpeg_destroy_compress(&cinfo);
    std::free(mem);
    testing::WriteFile(dir / "sub.jpg", jpeg);
    std::vector<Block> blocks = {{{{'X', 0, w}, {'Y', 0, h}}, jpeg, 1}};
    testing::WriteFile(dir / "j.czi", MakeCzi(blocks, "", /*Bgr24*/ 3));
    Dataset d = ReadCzi(dir / "j.czi");
    ASSERT_EQ(d.info.channels, 3);
    EXPECT_NEAR(d.At(0, 0).Value(5, 3, 0), 50, 12);  // red ramp, lossy
    if (!testing::PythonHas("PIL")) GTEST_SKIP() << "python3-pil absent";
    bool ok = false;
    const std::string out = testing::RunPython(
        "import sys\nfrom PIL import Image\n"
        "print(\" \".join(str(v) for p in Image.open(sys.argv[1]).convert(\"RGB\").getdata()"
        " for v in p))\n",
        {dir / "sub.jpg"}, &ok);
    ASSERT_TRUE(ok) << out;
    const std::vector<double> v = testing::ParseNumbers(out);
    ASSERT_EQ(v.size(), size_t(w * h * 3));
    for (int i = 0; i < w * h; ++i)
        for (int c = 0; c < 3; ++c)
            ASSERT_EQ(d.At(c, 0).Value(i % w, i / w, 0), float(v[size_t(3 * i + c)]))
                << i << " " << c;
}

}  // namespace
}  // namespace fluoray
