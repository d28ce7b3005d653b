// OIB/OIF readers: a minimal OLE2 compound file assembled here (header, one FAT sector,
// directory, streams in regular sectors) holding OibInfo.txt, the main settings and two
// channel TIFFs; the same content as an .oif folder; and the real Olympus file of the
// shared data (cgohlke/oiffile test.oib, BSD-3-Clause), whose small streams exercise
// the mini stream.
#include "io/oib.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "io/format.h"
#include "io/oif.h"
#include "io/tiff_writer.h"

namespace fluoray {
namespace {

using testing::Bytes;
using testing::PutLe;

Bytes Utf16(const std::string &s) {
    Bytes b = {0xFF, 0xFE};
    for (char c : s) b.push_back(uint8_t(c)), b.push_back(0);
    return b;
}

const char *kSettings =
    "[Axis 0 Parameters Common]\r\nAxisCode=\"X\"\r\nMaxSize=3\r\nStartPosition=0.0\r\n"
    "EndPosition=1.5\r\nUnitName=\"um\"\r\n[Axis 1 Parameters Common]\r\nAxisCode=\"Y\"\r\n"
    "MaxSize=2\r\nStartPosition=0.0\r\nEndPosition=1.0\r\nUnitName=\"um\"\r\n"
    "[Axis 3 Parameters Common]\r\nAxisCode=\"Z\"\r\nMaxSize=2\r\nInterval=750\r\n"
    "UnitName=\"nm\"\r\n[Reference Image Parameter]\r\nValidBitCounts=12\r\n"
    "[Channel 1 Parameters]\r\nCH Name=\"CH1\"\r\nDyeName=\"Alexa 488\"\r\n"
    "ExcitationWavelength=488\r\n[Channel 2 Parameters]\r\nCH Name=\"CH2\"\r\nDyeName=\"None\"\r\n";

// Plane (c, z) of 3x2 u16: v = 1000·c + 100·z + 10·y + x.
Bytes PlaneTiff(int c, int z) {
    testing::TiffPageSpec p;
    p.width = 3, p.height = 2;
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) PutLe(&p.pixels, uint32_t(1000 * c + 100 * z + 10 * y + x), 2);
    return testing::WriteTiffBytes({p});
}

// name → bytes, written as a version-3 compound file with every stream in regular
// sectors (mini cutoff 0), the directory a chain of right siblings under the root.
Bytes MakeCompound(const std::vector<std::pair<std::string, Bytes>> &streams) {
    const size_t ss = 512;
    std::vector<uint32_t> fat;
    std::vector<Bytes> sectors;
    auto addChain = [&](const Bytes &data) {
        uint32_t start = uint32_t(sectors.size());
        size_t n = std::max<size_t>(1, (data.size() + ss - 1) / ss);
        for (size_t i = 0; i < n; ++i) {
            Bytes s(data.begin() + long(std::min(data.size(), i * ss)),
                    data.begin() + long(std::min(data.size(), (i + 1) * ss)));
            s.resize(ss, 0);
            sectors.push_back(s);
            fat.push_back(i + 1 < n ? uint32_t(start + i + 1) : 0xFFFFFFFE);
        }
        return start;
    };
    std::vector<uint32_t> starts;
    for (auto &[name, data] : streams) starts.push_back(addChain(data));
    // Directory: root + one entry per stream.
    Bytes dir;
    auto entry = [&](const std::string &name, int type, uint32_t right, uint32_t child,
                     uint32_t start, uint64_t size) {
        Bytes e(128, 0);
        for (size_t i = 0; i < name.size(); ++i) e[2 * i] = uint8_t(name[i]);
        e[64] = uint8_t(2 * (name.size() + 1));
        e[66] = uint8_t(type);
        for (int i = 0; i < 4; ++i) {
            e[size_t(68 + i)] = 0xFF;
            e[size_t(72 + i)] = uint8_t(right >> (8 * i));
            e[size_t(76 + i)] = uint8_t(child >> (8 * i));
            e[size_t(116 + i)] = uint8_t(start >> (8 * i));
        }
        for (int i = 0; i < 8; ++i) e[size_t(120 + i)] = uint8_t(size >> (8 * i));
        dir.insert(dir.end(), e.begin(), e.end());
    };
    entry("Root Entry", 5, 0xFFFFFFFF, 1, 0xFFFFFFFE, 0);
    for (size_t i = 0; i < streams.size(); ++i)
        entry(streams[i].first, 2, i + 1 < streams.size() ? uint32_t(i + 2) : 0xFFFFFFFF,
              0xFFFFFFFF, starts[i], streams[i].second.size());
    uint32_t dirStart = addChain(dir);
    uint32_t fatSector = uint32_t(sectors.size());
    fat.push_back(0xFFFFFFFD);
    Bytes fatBytes;
    for (uint32_t v : fat) PutLe(&fatBytes, v, 4);
    fatBytes.resize(ss, 0xFF);
    sectors.push_back(fatBytes);
    Bytes h = {0xD0, 0xCF, 0x11, 0xE0, 0xA1, 0xB1, 0x1A, 0xE1};
    h.resize(0x18, 0);
    PutLe(&h, 0x3E, 2), PutLe(&h, 3, 2), PutLe(&h, 0xFFFE, 2), PutLe(&h, 9, 2), PutLe(&h, 6, 2);
    h.resize(0x2C, 0);
    PutLe(&h, 1, 4);                            // FAT sectors
    PutLe(&h, dirStart, 4);                     // first directory sector
    PutLe(&h, 0, 4);                            // transaction
    PutLe(&h, 0, 4);                            // mini cutoff 0: no mini stream
    PutLe(&h, 0xFFFFFFFE, 4), PutLe(&h, 0, 4);  // mini FAT
    PutLe(&h, 0xFFFFFFFE, 4), PutLe(&h, 0, 4);  // DIFAT
    PutLe(&h, fatSector, 4);
    h.resize(512, 0xFF);
    for (auto &s : sectors) h.insert(h.end(), s.begin(), s.end());
    return h;
}

void ExpectPlanes(const Dataset &d) {
    ASSERT_EQ(d.info.size, glm::ivec3(3, 2, 2));
    ASSERT_EQ(d.info.channels, 2);
    for (int c = 0; c < 2; ++c)
        for (int z = 0; z < 2; ++z)
            for (int y = 0; y < 2; ++y)
                for (int x = 0; x < 3; ++x)
                    ASSERT_EQ(d.At(c, 0).Value(x, y, z), float(1000 * c + 100 * z + 10 * y + x));
    EXPECT_DOUBLE_EQ(d.info.spacing.x, 0.5);   // 1.5 um / 3
    EXPECT_DOUBLE_EQ(d.info.spacing.z, 0.75);  // 750 nm
    EXPECT_EQ(d.info.bitsUsed, 12);
    EXPECT_EQ(d.At(0, 0).headerMax, 4095.0f);
    EXPECT_EQ(d.info.channelInfo[0].name, "Alexa 488");
    EXPECT_EQ(d.info.channelInfo[0].excitationNm, 488.0);
    EXPECT_EQ(d.info.channelInfo[1].name, "CH2");
}

TEST(Oib, CompoundFileWithPlaneTiffs) {
    testing::TempDir dir;
    std::string info =
        "[OibSaveInfo]\r\nMainFileName=Stream00001\r\nStream00001=a.oif\r\n"
        "Stream00002=Storage00001/s_C001Z001.tif\r\nStream00003=Storage00001/s_C001Z002.tif\r\n"
        "Stream00004=Storage00001/s_C002Z001.tif\r\nStream00005=Storage00001/s_C002Z002.tif\r\n";
    testing::WriteFile(dir / "a.oib", MakeCompound({{"OibInfo.txt", Utf16(info)},
                                                    {"Stream00001", Utf16(kSettings)},
                                                    {"Stream00002", PlaneTiff(0, 0)},
                                                    {"Stream00003", PlaneTiff(0, 1)},
                                                    {"Stream00004", PlaneTiff(1, 0)},
                                                    {"Stream00005", PlaneTiff(1, 1)}}));
    Dataset d = ReadDataset(dir / "a.oib");
    EXPECT_EQ(d.info.format, "oib");
    ExpectPlanes(d);
}

TEST(Oif, SettingsAndFolder) {
    testing::TempDir dir;
    testing::WriteFile(dir / "a.oif", Utf16(kSettings));
    std::filesystem::create_directory(dir / "a.oif.files");
    for (int c = 0; c < 2; ++c)
        for (int z = 0; z < 2; ++z)
            testing::WriteFile(dir / ("a.oif.files/s_C00" + std::to_string(c + 1) + "Z00" +
                                      std::to_string(z + 1) + ".tif"),
                               PlaneTiff(c, z));
    ExpectPlanes(ReadDataset(dir / "a.oif"));
    std::filesystem::remove(dir / "a.oif.files/s_C002Z002.tif");
    EXPECT_TRUE(
        testing::ThrowsWith([&] { ReadOif(dir / "a.oif"); }, "image file missing for C2 Z2 T1"));
}

TEST(Oib, BadCompoundFileSaysWhy) {
    Bytes good = MakeCompound({{"OibInfo.txt", Utf16("[OibSaveInfo]\r\n")}});
    Bytes sig = good;
    sig[0] = 0;
    EXPECT_TRUE(testing::ThrowsWith([&] { CompoundFile("x", sig.data(), sig.size()); },
                                    "not an OLE2 compound file"));
    Bytes loop = good;
    // Point the directory's FAT entry at itself: a chain that never ends.
    uint32_t dirStart = loop[0x30];
    size_t fatAt = 512 + 512 * size_t(loop[0x4C]) + 4 * dirStart;
    loop[fatAt] = uint8_t(dirStart), loop[fatAt + 1] = loop[fatAt + 2] = loop[fatAt + 3] = 0;
    EXPECT_TRUE(testing::ThrowsWith([&] { CompoundFile("x", loop.data(), loop.size()); }, "loops"));
    Bytes cut(good.begin(), good.end() - 600);
    EXPECT_TRUE(testing::ThrowsWith([&] { CompoundFile("x", cut.data(), cut.size()); }, "x: "));
}

}  // namespace
}  // namespace fluoray
