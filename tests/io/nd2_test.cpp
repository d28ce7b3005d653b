// ND2 reader: a minimal version-3 file assembled here (signature chunk, LV attributes,
// LV experiment loops, LV picture metadata, frames with timestamps, chunk map) read back
// voxel-exact, raw and zlib-compressed; and the real Nikon A1 file of the shared data
// (soft-matter/pims_nd2, BSD-3-Clause-style).
#include "io/nd2.h"

#include <cstring>
#include <map>

#include <gtest/gtest.h>

#include "io/io_test_util.h"

namespace fluoray {
namespace {

using testing::Bytes;
using testing::PutLe;
using testing::ThrowsWith;

// LV ("lite variant") encoding: type, name length in UTF-16 units with the NUL, the name.
Bytes LvHead(int type, const std::string &name) {
    Bytes b = {uint8_t(type), uint8_t(name.size() + 1)};
    for (char c : name) b.push_back(uint8_t(c)), b.push_back(0);
    b.push_back(0), b.push_back(0);
    return b;
}
Bytes LvU32(const std::string &name, uint32_t v) {
    Bytes b = LvHead(3, name);
    PutLe(&b, v, 4);
    return b;
}
Bytes LvF64(const std::string &name, double v) {
    Bytes b = LvHead(6, name);
    testing::PutRaw(&b, v);
    return b;
}
Bytes LvString(const std::string &name, const std::string &s) {
    Bytes b = LvHead(8, name);
    for (char c : s) b.push_back(uint8_t(c)), b.push_back(0);
    b.push_back(0), b.push_back(0);
    return b;
}
Bytes LvLevel(const std::string &name, const std::vector<Bytes> &items) {
    Bytes head = LvHead(11, name), body;
    for (const Bytes &i : items) body.insert(body.end(), i.begin(), i.end());
    Bytes b = head;
    PutLe(&b, items.size(), 4);
    PutLe(&b, head.size() + 12 + body.size(), 8);
    b.insert(b.end(), body.begin(), body.end());
    b.insert(b.end(), items.size() * 8, 0);  // offset table
    return b;
}

class Nd2Writer {
  public:
    void Add(const std::string &name, const Bytes &data) { chunks_.emplace_back(name, data); }
    Bytes Finish() {
        Bytes f;
        Bytes sig(64, 0);
        std::memcpy(sig.data(), "Ver3.0", 6);
        Put(&f, "ND2 FILE SIGNATURE CHUNK NAME01!", sig);
        std::vector<std::pair<std::string, uint64_t>> where;
        for (auto &[name, data] : chunks_) {
            where.emplace_back(name, f.size());
            Put(&f, name, data);
        }
        Bytes map;
        for (auto &[name, off] : where) {
            map.insert(map.end(), name.begin(), name.end());
            PutLe(&map, off, 8);
            PutLe(&map, 0, 8);
        }
        std::string end = "ND2 CHUNK MAP SIGNATURE 0000001!";
        map.insert(map.end(), end.begin(), end.end());
        PutLe(&map, 0, 8);
        PutLe(&map, 0, 8);
        uint64_t mapPos = f.size();
        Put(&f, "ND2 FILEMAP SIGNATURE NAME 0001!", map);
        f.insert(f.end(), end.begin(), end.end());
        PutLe(&f, mapPos, 8);
        return f;
    }

  private:
    static void Put(Bytes *f, const std::string &name, const Bytes &data) {
        PutLe(f, 0x0ABECEDA, 4);
        PutLe(f, name.size(), 4);
        PutLe(f, data.size(), 8);
        f->insert(f->end(), name.begin(), name.end());
        f->insert(f->end(), data.begin(), data.end());
    }
    std::vector<std::pair<std::string, Bytes>> chunks_;
};

// T2 × Z3 frames of 3x2 pixels, 2 interleaved components, rows padded to 16 bytes;
// v = 2000·t + 1000·c + 100·z + 10·y + x.
Bytes MakeNd2(bool compressed) {
    const int w = 3, h = 2, comps = 2, widthBytes = 16;
    Nd2Writer nd2;
    nd2.Add(
        "ImageAttributesLV!",
        LvLevel("SLxImageAttributes",
                {LvU32("uiWidth", w), LvU32("uiWidthBytes", widthBytes), LvU32("uiHeight", h),
                 LvU32("uiComp", comps), LvU32("uiBpcInMemory", 16), LvU32("uiBpcSignificant", 12),
                 LvU32("uiSequenceCount", 6), LvU32("eCompression", compressed ? 0 : 2)}));
    // Loops: time (eType 1, 2 points) outside, z (eType 4, 3 planes, 0.75 um) inside.
    Bytes zLoop = LvLevel("", {LvU32("eType", 4),
                               LvLevel("uLoopPars", {LvU32("uiCount", 3), LvF64("dZStep", 0.75)})});
    nd2.Add(
        "ImageMetadataLV!",
        LvLevel("SLxExperiment", {LvU32("eType", 1), LvLevel("uLoopPars", {LvU32("uiCount", 2)}),
                                  LvLevel("ppNextLevelEx", {zLoop})}));
    Bytes plane0 = LvLevel("a0", {LvString("sDescription", "DAPI"), LvU32("uiColor", 0xFF0000)});
    Bytes plane1 = LvLevel("a1", {LvString("sDescription", "GFP"), LvU32("uiColor", 0x00FF00)});
    nd2.Add("ImageMetadataSeqLV|0!",
            LvLevel("SLxPictureMetadata",
                    {LvF64("dCalibration", 0.125),
                     LvLevel("sPicturePlanes", {LvLevel("sPlaneNew", {plane0, plane1})})}));
    for (int t = 0; t < 2; ++t)
        for (int z = 0; z < 3; ++z) {
            Bytes px;
            for (int y = 0; y < h; ++y) {
                for (int x = 0; x < w; ++x)
                    for (int c = 0; c < comps; ++c)
                        PutLe(&px, 2000 * t + 1000 * c + 100 * z + 10 * y + x, 2);
                px.resize(size_t(widthBytes) * size_t(y + 1), 0xEE);  // padding
            }
            Bytes frame;
            testing::PutRaw(&frame, 123.5);  // timestamp
            Bytes payload = compressed ? testing::Zlib(px) : px;
            frame.insert(frame.end(), payload.begin(), payload.end());
            nd2.Add("ImageDataSeq|" + std::to_string(t * 3 + z) + "!", frame);
        }
    return nd2.Finish();
}

TEST(Nd2, LoopsChannelsAndCalibration) {
    testing::TempDir dir;
    for (bool compressed : {false, true}) {
        testing::WriteFile(dir / "a.nd2", MakeNd2(compressed));
        Dataset d = ReadNd2(dir / "a.nd2");
        ASSERT_EQ(d.info.size, glm::ivec3(3, 2, 3));
        ASSERT_EQ(d.info.channels, 2);
        ASSERT_EQ(d.info.frames, 2);
        for (int t = 0; t < 2; ++t)
            for (int c = 0; c < 2; ++c)
                for (int z = 0; z < 3; ++z)
                    for (int y = 0; y < 2; ++y)
                        for (int x = 0; x < 3; ++x)
                            ASSERT_EQ(d.At(c, t).Value(x, y, z),
                                      float(2000 * t + 1000 * c + 100 * z + 10 * y + x));
        EXPECT_EQ(d.info.spacing, glm::dvec3(0.125, 0.125, 0.75));
        EXPECT_EQ(d.info.bitsUsed, 12);
        EXPECT_EQ(d.At(1, 1).headerMax, 4095.0f);
        EXPECT_EQ(d.info.channelInfo[0].name, "DAPI");
        EXPECT_EQ(d.info.channelInfo[1].name, "GFP");
        // uiColor is ABGR: 0xFF0000 is blue.
        EXPECT_EQ(d.info.channelInfo[0].color, glm::vec3(0, 0, 1));
        EXPECT_EQ(d.info.channelInfo[1].color, glm::vec3(0, 1, 0));
    }
}

TEST(Nd2, BadInputSaysWhy) {
    testing::TempDir dir;
    Bytes good = MakeNd2(false);
    testing::WriteFile(dir / "magic.nd2", Bytes(200, 1));
    EXPECT_TRUE(ThrowsWith([&] { ReadNd2(dir / "magic.nd2"); }, "magic.nd2: not an ND2 file"));
    testing::WriteFile(dir / "trunc.nd2", Bytes(good.begin(), good.end() - 300));
    EXPECT_TRUE(ThrowsWith([&] { ReadNd2(dir / "trunc.nd2"); }, "no chunk map signature"));
    // The chunk map offset pointing past the end.
    Bytes bad = good;
    for (int i = 0; i < 8; ++i) bad[bad.size() - 8 + size_t(i)] = 0x7F;
    testing::WriteFile(dir / "off.nd2", bad);
    EXPECT_TRUE(ThrowsWith([&] { ReadNd2(dir / "off.nd2"); }, "lies past the end"));
    // An LV level whose length runs past its chunk.
    EXPECT_TRUE(ThrowsWith(
        [&] {
            Bytes l = LvHead(11, "x");
            PutLe(&l, 1, 4);
            PutLe(&l, 1u << 30, 8);
            ParseNd2Lv("lv", l.data(), l.size());
        },
        "lv: LV level \"x\" has bad length"));
}

}  // namespace
}  // namespace fluoray
