// PrairieView PVXML: PVScan files written here in the 5.x and 4.x forms, with one TIFF per
// plane and channel written by libtiff, read back against the values written; z spacing
// from the frames' positions, x/y from micronsPerPixel; a timed series as time points;
// missing planes and broken XML give errors that say which; the 5.x scan against
// ElementTree and tifffile (python3-tifffile) at test time.
#include "io/pvxml.h"

#include <gtest/gtest.h>

#include "core/text.h"
#include "io/format.h"
#include "io/io_test_util.h"
#include "io/python_decoder.h"
#include "io/test_util.h"

namespace fluoray {
namespace {

using testing::ThrowsWith;

constexpr int kW = 4, kH = 3;

int Value(int x, int y, int z, int c, int t) {
    return 1 + x + 10 * y + 100 * z + 1000 * c + 3000 * t;
}

std::string PlaneName(int t, int c, int z) {
    return "scan_Cycle0000" + std::to_string(t + 1) + "_Ch" + std::to_string(c + 1) + "_00000" +
           std::to_string(z + 1) + ".ome.tif";
}

void WritePlane(const std::string &path, int t, int c, int z) {
    test::PageSpec p;
    p.width = kW, p.height = kH, p.bits = 16;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const uint16_t v = uint16_t(Value(x, y, z, c, t));
            p.data.push_back(uint8_t(v)), p.data.push_back(uint8_t(v >> 8));
        }
    test::WriteTiff(path, {p});
}

std::string ZShard5(double motor, double piezo) {
    return "<PVStateShard><PVStateValue key=\"positionCurrent\"><SubindexedValues index=\"ZAxis\">"
           "<SubindexedValue subindex=\"0\" value=\"" +
           FormatDouble(motor) + "\"/><SubindexedValue subindex=\"1\" value=\"" +
           FormatDouble(piezo) + "\"/></SubindexedValues></PVStateValue></PVStateShard>";
}

// Two cycles (time points) of three z frames, two channels; z = 100 + 2.5 z (motor 100,
// piezo 2.5 z); 0.4 x 0.5 um pixels.
std::string Write5x(const testing::TempDir &dir, bool dropOne = false) {
    std::string xml =
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<PVScan version=\"5.4.64.100\">"
        "<PVStateShard><PVStateValue key=\"micronsPerPixel\">"
        "<IndexedValue index=\"XAxis\" value=\"0.4\"/><IndexedValue index=\"YAxis\" value=\"0.5\"/>"
        "<IndexedValue index=\"ZAxis\" value=\"9\"/></PVStateValue></PVStateShard>";
    for (int t = 0; t < 2; ++t) {
        xml +=
            "<Sequence type=\"TSeries ZSeries Element\" cycle=\"" + std::to_string(t + 1) + "\">";
        for (int z = 0; z < 3; ++z) {
            xml += "<Frame index=\"" + std::to_string(z + 1) + "\">";
            for (int c = 0; c < 2; ++c) {
                if (dropOne && t == 1 && z == 2 && c == 1) continue;
                xml += "<File channel=\"" + std::to_string(c + 1) + "\" channelName=\"Ch" +
                       std::to_string(c + 1) + "\" filename=\"" + PlaneName(t, c, z) + "\"/>";
                WritePlane(dir / PlaneName(t, c, z), t, c, z);
            }
            xml += ZShard5(100.0, 2.5 * z) + "</Frame>";
        }
        xml += "</Sequence>";
    }
    xml += "</PVScan>";
    testing::WriteFile(dir / "scan.xml", xml);
    return dir / "scan.xml";
}

TEST(Pvxml, Version5ZSeriesOfCycles) {
    testing::TempDir dir;
    const std::string p = Write5x(dir);
    EXPECT_EQ(DetectFormat(p), "pvxml");
    Dataset d = ReadDataset(p);
    EXPECT_EQ(d.info.format, "pvxml");
    ASSERT_EQ(d.info.size, glm::ivec3(kW, kH, 3));
    ASSERT_EQ(d.info.channels, 2);
    ASSERT_EQ(d.info.frames, 2);
    EXPECT_EQ(d.info.type, VoxelType::U16);
    for (int t = 0; t < 2; ++t)
        for (int c = 0; c < 2; ++c)
            for (int z = 0; z < 3; ++z)
                for (int y = 0; y < kH; ++y)
                    for (int x = 0; x < kW; ++x)
                        ASSERT_EQ(d.At(c, t).Value(x, y, z), float(Value(x, y, z, c, t)))
                            << x << "," << y << "," << z << " c" << c << " t" << t;
    // z from the positions (steps of 2.5 um), not micronsPerPixel ZAxis (9).
    EXPECT_DOUBLE_EQ(d.info.spacing.x, 0.4);
    EXPECT_DOUBLE_EQ(d.info.spacing.y, 0.5);
    EXPECT_DOUBLE_EQ(d.info.spacing.z, 2.5);
    EXPECT_TRUE(d.info.spacingFromFile);
    EXPECT_EQ(d.info.channelInfo[1].name, "Ch2");

    // Against an independent reading: Python's ElementTree for the scan's order and
    // tifffile for each plane; it prints, per File, cycle, channel, frame and the pixels.
    if (!testing::PythonHas("tifffile")) GTEST_SKIP() << "python3-tifffile absent";
    bool ok = false;
    const std::string out = testing::RunPython(
        "import sys, os, tifffile, xml.etree.ElementTree as ET\n"
        "root = ET.parse(sys.argv[1]).getroot()\n"
        "for t, seq in enumerate(root.iter(\"Sequence\")):\n"
        "    for z, fr in enumerate(seq.iter(\"Frame\")):\n"
        "        for f in fr.iter(\"File\"):\n"
        "            a = tifffile.imread(os.path.join(os.path.dirname(sys.argv[1]), "
        "f.get(\"filename\")))\n"
        "            print(t, int(f.get(\"channel\")) - 1, z, *a.ravel().tolist())\n",
        {p}, &ok);
    ASSERT_TRUE(ok) << out;
    const std::vector<double> v = testing::ParseNumbers(out);
    const size_t row = 3 + kW * kH;
    ASSERT_EQ(v.size(), row * 2 * 2 * 3);
    for (size_t r = 0; r < v.size(); r += row) {
        const int t = int(v[r]), c = int(v[r + 1]), z = int(v[r + 2]);
        for (int i = 0; i < kW * kH; ++i)
            ASSERT_EQ(d.At(c, t).Value(i % kW, i / kW, z), float(v[r + 3 + size_t(i)]))
                << "t" << t << " c" << c << " z" << z << " pixel " << i;
    }
}

TEST(Pvxml, Version4TimedSeriesIsTimePoints) {
    testing::TempDir dir;
    std::string xml =
        "<PVScan version=\"4.3.2.24\"><PVStateShard>"
        "<Key key=\"micronsPerPixel_XAxis\" permissions=\"Read, Write\" value=\"0.25\"/>"
        "<Key key=\"micronsPerPixel_YAxis\" permissions=\"Read, Write\" value=\"0.25\"/>"
        "<Key key=\"positionCurrent_ZAxis\" value=\"-4\"/></PVStateShard>"
        "<Sequence type=\"TSeries Timed Element\" cycle=\"1\">";
    for (int t = 0; t < 3; ++t) {
        xml += "<Frame index=\"" + std::to_string(t + 1) + "\"><File channel=\"2\" filename=\"" +
               PlaneName(t, 1, 0) + "\"/></Frame>";
        WritePlane(dir / PlaneName(t, 1, 0), t, 1, 0);
    }
    xml += "</Sequence></PVScan>";
    testing::WriteFile(dir / "t.xml", xml);
    Dataset d = ReadDataset(dir / "t.xml");
    ASSERT_EQ(d.info.size, glm::ivec3(kW, kH, 1));
    ASSERT_EQ(d.info.channels, 1);
    ASSERT_EQ(d.info.frames, 3);
    for (int t = 0; t < 3; ++t) EXPECT_EQ(d.At(0, t).Value(3, 2, 0), float(Value(3, 2, 0, 1, t)));
    EXPECT_DOUBLE_EQ(d.info.spacing.x, 0.25);
    EXPECT_EQ(d.info.channelInfo[0].name, "Ch2");
}

TEST(Pvxml, BrokenScans) {
    testing::TempDir dir;
    // A channel missing from one frame.
    const std::string p = Write5x(dir, /*dropOne=*/true);
    EXPECT_TRUE(
        ThrowsWith([&] { ReadPvxml(p); }, p + ": channel 2 has no file in sequence 2, frame 3"));
    // A plane file missing from the folder.
    const std::string q = Write5x(dir);
    std::filesystem::remove(dir / PlaneName(1, 0, 1));
    EXPECT_TRUE(ThrowsWith([&] { ReadPvxml(q); }, PlaneName(1, 0, 1) + " (channel 1) is missing"));
    // XML that does not parse, and XML that is not a PVScan.
    testing::WriteFile(dir / "bad.xml", std::string("<PVScan><Sequence>"));
    EXPECT_TRUE(ThrowsWith([&] { ReadPvxml(dir / "bad.xml"); }, "XML does not parse"));
    testing::WriteFile(dir / "other.xml", std::string("<Other/>"));
    EXPECT_TRUE(ThrowsWith([&] { ReadPvxml(dir / "other.xml"); }, "no PVScan element"));
    // A frame whose plane has another size.
    Write5x(dir);
    test::PageSpec small;
    small.width = 2, small.height = 2, small.data.assign(4, 0);
    test::WriteTiff(dir / PlaneName(0, 1, 1), {small});
    EXPECT_TRUE(ThrowsWith([&] { ReadPvxml(q); }, "is 2x2x1"));
}

}  // namespace
}  // namespace fluoray
