// LSM reader: a file written here with a CZ_LSMINFO tag, image pages (2 channels as
// samples) alternating with thumbnails, and a channel colours/names block.
#include "io/lsm.h"

#include <gtest/gtest.h>

#include "io/format.h"
#include "io/tiff_writer.h"

namespace fluoray {
namespace {

using testing::Bytes;
using testing::PutLe;

// nx 3, ny 2, nz 2, channels 2, times 2; voxel 0.25 um × 0.25 um × 1.5 um (in metres).
Bytes LsmInfo(uint32_t colorsOffset) {
    Bytes b;
    PutLe(&b, 0x0400494C, 4);
    PutLe(&b, 224, 4);
    for (int v : {3, 2, 2, 2, 2, 2}) PutLe(&b, uint32_t(v), 4);  // X Y Z C T, data type 2
    PutLe(&b, 0, 4), PutLe(&b, 0, 4);                            // thumbnail size
    for (double m : {0.25e-6, 0.25e-6, 1.5e-6}) testing::PutRaw(&b, m);
    b.resize(108, 0);
    PutLe(&b, colorsOffset, 4);
    b.resize(224, 0);
    return b;
}

TEST(Lsm, PagesThumbnailsAndColours) {
    testing::TempDir dir;
    // Channel colours and names block, placed at the end of the file (offset patched).
    Bytes colours;
    PutLe(&colours, 0, 4);  // size (patched)
    PutLe(&colours, 2, 4), PutLe(&colours, 2, 4), PutLe(&colours, 24, 4), PutLe(&colours, 32, 4);
    PutLe(&colours, 0, 4);
    colours.insert(colours.end(), {0, 255, 0, 0, 255, 0, 255, 0});  // green, magenta
    for (std::string n : {"Ch1", "Ch2-T2"}) {
        PutLe(&colours, n.size() + 1, 4);
        colours.insert(colours.end(), n.begin(), n.end());
        colours.push_back(0);
    }
    for (int i = 0; i < 4; ++i) colours[size_t(i)] = uint8_t(colours.size() >> (8 * i));
    std::vector<testing::TiffPageSpec> pages;
    for (int t = 0; t < 2; ++t)
        for (int z = 0; z < 2; ++z) {
            testing::TiffPageSpec p;
            p.width = 3, p.height = 2, p.samples = 2;
            for (int i = 0; i < 6; ++i)
                for (int c = 0; c < 2; ++c)
                    PutLe(&p.pixels, uint32_t(1000 * t + 100 * c + 10 * z + i), 2);
            pages.push_back(p);
            testing::TiffPageSpec thumb;
            thumb.subfileType = 1, thumb.bits = 8, thumb.pixels = {9};
            pages.push_back(thumb);
        }
    // Two passes: the colours block goes after the TIFF, whose size fixes its offset.
    pages[0].byteTags[34412] = LsmInfo(0);
    size_t at = testing::WriteTiffBytes(pages).size();
    pages[0].byteTags[34412] = LsmInfo(uint32_t(at));
    Bytes file = testing::WriteTiffBytes(pages);
    file.insert(file.end(), colours.begin(), colours.end());
    testing::WriteFile(dir / "a.lsm", file);
    Dataset d = ReadDataset(dir / "a.lsm");
    EXPECT_EQ(d.info.format, "lsm");
    ASSERT_EQ(d.info.size, glm::ivec3(3, 2, 2));
    ASSERT_EQ(d.info.channels, 2);
    ASSERT_EQ(d.info.frames, 2);
    for (int t = 0; t < 2; ++t)
        for (int c = 0; c < 2; ++c)
            for (int z = 0; z < 2; ++z)
                EXPECT_EQ(d.At(c, t).Value(2, 1, z), float(1000 * t + 100 * c + 10 * z + 5));
    EXPECT_NEAR(d.info.spacing.x, 0.25, 1e-12);
    EXPECT_NEAR(d.info.spacing.z, 1.5, 1e-12);
    EXPECT_EQ(d.info.channelInfo[0].color, glm::vec3(0, 1, 0));
    EXPECT_EQ(d.info.channelInfo[1].color, glm::vec3(1, 0, 1));
    EXPECT_EQ(d.info.channelInfo[1].name, "Ch2-T2");
}

TEST(Lsm, TooFewPagesSaysWhy) {
    testing::TempDir dir;
    testing::TiffPageSpec p;
    p.width = 3, p.height = 2, p.samples = 2, p.pixels = Bytes(24, 0);
    p.byteTags[34412] = LsmInfo(0);
    testing::WriteFile(dir / "b.lsm", testing::WriteTiffBytes({p}));
    EXPECT_TRUE(testing::ThrowsWith([&] { ReadLsm(dir / "b.lsm"); },
                                    "CZ_LSMINFO says 4 image pages, the file has 1"));
}

}  // namespace
}  // namespace fluoray
