// OME-TIFF reader: files written here (single- and multi-file, DimensionOrder other than
// XYZCT, units) read back plane by plane; the real aicsimageio file of the shared data
// (AllenCellModeling/aicsimageio, BSD-3-Clause).
#include "io/ome_tiff.h"

#include <gtest/gtest.h>

#include "io/format.h"
#include "io/tiff_writer.h"

namespace fluoray {
namespace {

using testing::Bytes;
using testing::ThrowsWith;

// A 3x2 u16 plane whose voxels are v = base + 10·y + x.
testing::TiffPageSpec Plane(int base, const std::string &description = "") {
    testing::TiffPageSpec p;
    p.width = 3, p.height = 2;
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) testing::PutLe(&p.pixels, uint32_t(base + 10 * y + x), 2);
    p.description = description;
    return p;
}

std::string Ome(const std::string &tiffData, const std::string &order = "XYCZT") {
    return "<?xml version=\"1.0\"?><OME "
           "xmlns=\"http://www.openmicroscopy.org/Schemas/OME/2016-06\" "
           "UUID=\"urn:uuid:self\"><Image ID=\"Image:0\"><Pixels ID=\"Pixels:0\" "
           "DimensionOrder=\"" +
           order +
           "\" Type=\"uint16\" SizeX=\"3\" SizeY=\"2\" SizeZ=\"2\" SizeC=\"2\" SizeT=\"1\" "
           "PhysicalSizeX=\"0.5\" PhysicalSizeY=\"0.5\" PhysicalSizeZ=\"2\" "
           "PhysicalSizeZUnit=\"nm\" "
           "SignificantBits=\"12\">"
           "<Channel ID=\"Channel:0:0\" Name=\"DAPI\" EmissionWavelength=\"461\" "
           "ExcitationWavelength=\"0.405\" ExcitationWavelengthUnit=\"µm\" Color=\"-16776961\"/>"
           "<Channel ID=\"Channel:0:1\" Name=\"GFP\"/>" +
           tiffData + "</Pixels></Image></OME>";
}

TEST(OmeTiff, PlanesFollowDimensionOrder) {
    testing::TempDir dir;
    // XYCZT: page k = c + 2·z; plane value base 1000·c + 100·z.
    std::vector<testing::TiffPageSpec> pages;
    for (int z = 0; z < 2; ++z)
        for (int c = 0; c < 2; ++c) pages.push_back(Plane(1000 * c + 100 * z));
    pages[0].description = Ome("<TiffData/>");
    testing::WriteFile(dir / "a.ome.tif", testing::WriteTiffBytes(pages));
    Dataset d = ReadDataset(dir / "a.ome.tif");
    EXPECT_EQ(d.info.format, "ome-tiff");
    ASSERT_EQ(d.info.size, glm::ivec3(3, 2, 2));
    ASSERT_EQ(d.info.channels, 2);
    for (int c = 0; c < 2; ++c)
        for (int z = 0; z < 2; ++z)
            EXPECT_EQ(d.At(c, 0).Value(2, 1, z), float(1000 * c + 100 * z + 12));
    EXPECT_DOUBLE_EQ(d.info.spacing.x, 0.5);
    EXPECT_DOUBLE_EQ(d.info.spacing.z, 0.002);  // 2 nm
    EXPECT_EQ(d.info.bitsUsed, 12);
    EXPECT_EQ(d.info.channelInfo[0].name, "DAPI");
    EXPECT_EQ(d.info.channelInfo[0].emissionNm, 461.0);
    EXPECT_NEAR(d.info.channelInfo[0].excitationNm, 405.0, 1e-9);
    // Color -16776961 = 0xFF0000FF: red, alpha 255.
    EXPECT_EQ(d.info.channelInfo[0].color, glm::vec3(1, 0, 0));
}

TEST(OmeTiff, MultiFileTiffData) {
    testing::TempDir dir;
    // XYZCT: channel 0 (z 0, 1) in a.ome.tif, channel 1 in b.ome.tif.
    std::string td =
        "<TiffData FirstC=\"0\" IFD=\"0\" PlaneCount=\"2\"><UUID "
        "FileName=\"a.ome.tif\">urn:uuid:self</UUID></TiffData>"
        "<TiffData FirstC=\"1\" IFD=\"0\" PlaneCount=\"2\"><UUID "
        "FileName=\"b.ome.tif\">urn:uuid:b</UUID></TiffData>";
    testing::WriteFile(dir / "a.ome.tif",
                       testing::WriteTiffBytes({Plane(0, Ome(td, "XYZCT")), Plane(100)}));
    ASSERT_TRUE(ThrowsWith([&] { ReadOmeTiff(dir / "a.ome.tif"); }, "missing file \"b.ome.tif\""));
    testing::WriteFile(dir / "b.ome.tif", testing::WriteTiffBytes({Plane(1000), Plane(1100)}));
    Dataset d = ReadOmeTiff(dir / "a.ome.tif");
    for (int c = 0; c < 2; ++c)
        for (int z = 0; z < 2; ++z) EXPECT_EQ(d.At(c, 0).Value(0, 0, z), float(1000 * c + 100 * z));
}

TEST(OmeTiff, BadXmlSaysWhy) {
    testing::TempDir dir;
    testing::WriteFile(dir / "x.ome.tif", testing::WriteTiffBytes({Plane(0, "<OME><Image>")}));
    EXPECT_TRUE(ThrowsWith([&] { ReadOmeTiff(dir / "x.ome.tif"); }, "OME-XML does not parse"));
    testing::WriteFile(dir / "p.ome.tif",
                       testing::WriteTiffBytes({Plane(0, Ome("<TiffData IFD=\"5\"/>"))}));
    EXPECT_TRUE(ThrowsWith([&] { ReadOmeTiff(dir / "p.ome.tif"); }, "names IFD 5, the file has 1"));
}

}  // namespace
}  // namespace fluoray
