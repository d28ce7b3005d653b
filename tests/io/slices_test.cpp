// Slice stacks: folders, printf patterns and lists of PNG, JPEG and TIFF slices written
// here, read back against the values written (PNG, TIFF: lossless) or against Pillow's
// decoding of the same JPEG files at test time; natural order; spacing from the options
// or the slices' own calibration; mismatched or broken slices give errors naming them.
#include "io/slices.h"

#include <jpeglib.h>
#include <png.h>

#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "core/text.h"
#include "io/format.h"
#include "io/io_test_util.h"
#include "io/python_decoder.h"
#include "io/test_util.h"
#include "shared_data.h"

namespace fluoray {
namespace {

using testing::Bytes;
using testing::ThrowsWith;

constexpr int kW = 5, kH = 4;

// Slice z's value at (x, y, sample s): distinct everywhere, fits 8 bits for z < 10.
int Value(int x, int y, int z, int s = 0) {
    return 7 * x + 11 * y + 20 * z + 5 * s;
}

// A PNG of kW x kH with `channels` samples (1 grey, 3 RGB) of `bits` (8, 16).
void WritePngSlice(const std::string &path, int z, int channels, int bits) {
    FILE *f = std::fopen(path.c_str(), "wb");
    ASSERT_TRUE(f);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    png_init_io(png, f);
    png_set_IHDR(png, info, kW, kH, bits, channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    const int scale = bits == 16 ? 257 : 1;
    for (int y = 0; y < kH; ++y) {
        Bytes row;
        for (int x = 0; x < kW; ++x)
            for (int s = 0; s < channels; ++s)
                testing::PutBe(&row, uint64_t(Value(x, y, z, s) * scale), bits / 8);
        png_write_row(png, row.data());
    }
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
}

// A grey JPEG of kW x kH (lossy: compared with an independent decoder, not the values).
void WriteJpegSlice(const std::string &path, int z, int width = kW) {
    FILE *f = std::fopen(path.c_str(), "wb");
    ASSERT_TRUE(f);
    jpeg_compress_struct c{};
    jpeg_error_mgr err{};
    c.err = jpeg_std_error(&err);
    jpeg_create_compress(&c);
    jpeg_stdio_dest(&c, f);
    c.image_width = JDIMENSION(width), c.image_height = kH;
    c.input_components = 1, c.in_color_space = JCS_GRAYSCALE;
    jpeg_set_defaults(&c);
    jpeg_set_quality(&c, 90, TRUE);
    jpeg_start_compress(&c, TRUE);
    for (int y = 0; y < kH; ++y) {
        std::vector<JSAMPLE> row(static_cast<size_t>(width));
        for (int x = 0; x < width; ++x) row[size_t(x)] = JSAMPLE(Value(x, y, z) * 2);
        JSAMPROW r = row.data();
        jpeg_write_scanlines(&c, &r, 1);
    }
    jpeg_finish_compress(&c);
    jpeg_destroy_compress(&c);
    std::fclose(f);
}

void ExpectStack(const Dataset &d, int planes, int channels, int scale) {
    ASSERT_EQ(d.info.size, glm::ivec3(kW, kH, planes));
    ASSERT_EQ(d.info.channels, channels);
    for (int s = 0; s < channels; ++s)
        for (int z = 0; z < planes; ++z)
            for (int y = 0; y < kH; ++y)
                for (int x = 0; x < kW; ++x)
                    ASSERT_EQ(d.At(s, 0).Value(x, y, z), float(Value(x, y, z, s) * scale))
                        << x << "," << y << "," << z << " sample " << s;
}

TEST(Slices, NaturalOrder) {
    EXPECT_TRUE(NaturalLess("s2.png", "s10.png"));
    EXPECT_FALSE(NaturalLess("s10.png", "s2.png"));
    EXPECT_TRUE(NaturalLess("a_9_z", "a_10_a"));
    EXPECT_TRUE(NaturalLess("s2.png", "s02.png"));  // equal numbers: fewer zeros first
    EXPECT_FALSE(NaturalLess("x", "x"));
    EXPECT_TRUE(NaturalLess("img", "img1"));
}

TEST(Slices, PngFolderInNaturalOrderWithSpacing) {
    testing::TempDir dir;
    // slice1 ... slice10, unpadded: byte order would put slice10 second.
    for (int z = 0; z < 10; ++z)
        WritePngSlice(dir / ("slice" + std::to_string(z + 1) + ".png"), z, 1, 8);
    testing::WriteFile(dir / "notes.txt", std::string("not a slice"));
    ReadOptions o;
    o.spacing = {0.5, 0.5, 2.0};
    Dataset d = ReadDataset(dir.Path(), o);
    EXPECT_EQ(d.info.format, "slices (png)");
    EXPECT_EQ(d.info.type, VoxelType::U8);
    ExpectStack(d, 10, 1, 1);
    EXPECT_EQ(d.info.spacing, glm::dvec3(0.5, 0.5, 2.0));
    EXPECT_TRUE(d.info.spacingFromFile);
    // No spacing given: FluoRender's defaults (1, 1, 3).
    Dataset e = ReadDataset(dir.Path());
    EXPECT_FALSE(e.info.spacingFromFile);
    EXPECT_EQ(e.info.spacing, glm::dvec3(1.0, 1.0, 3.0));
}

TEST(Slices, Rgb16PatternSkipsOtherNames) {
    testing::TempDir dir;
    for (int z = 0; z < 3; ++z)
        WritePngSlice(dir / ("s_00" + std::to_string(z) + ".png"), z, 3, 16);
    WritePngSlice(dir / "s_7.png", 9, 3, 16);    // not %03d
    WritePngSlice(dir / "t_003.png", 9, 3, 16);  // another prefix
    Dataset d = ReadDataset(dir / "s_%03d.png");
    EXPECT_EQ(d.info.type, VoxelType::U16);
    ExpectStack(d, 3, 3, 257);
    ASSERT_EQ(d.info.channelInfo.size(), 3u);
    EXPECT_EQ(d.info.channelInfo[1].name, "green");
    EXPECT_EQ(d.info.channelInfo[1].color, glm::vec3(0, 1, 0));
}

TEST(Slices, TiffListKeepsListedOrderAndCalibration) {
    testing::TempDir dir;
    std::string list;
    for (int z = 0; z < 3; ++z) {
        test::PageSpec p;
        p.width = kW, p.height = kH, p.bits = 16;
        p.xResolution = p.yResolution = 4.0f;  // 4 pixels per cm... with RESUNIT_CENTIMETER
        p.resolutionUnit = RESUNIT_CENTIMETER;
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                uint16_t v = uint16_t(Value(x, y, z) * 100);
                p.data.push_back(uint8_t(v)), p.data.push_back(uint8_t(v >> 8));
            }
        const std::string name = "plane" + std::to_string(z) + ".tif";
        test::WriteTiff(dir / name, {p});
        list = name + "\n" + list;  // listed last plane first
    }
    testing::WriteFile(dir / "stack.lst", "# planes, top first\n\n" + list);
    Dataset d = ReadDataset(dir / "stack.lst");
    ASSERT_EQ(d.info.size, glm::ivec3(kW, kH, 3));
    for (int z = 0; z < 3; ++z)
        EXPECT_EQ(d.At(0, 0).Value(2, 1, z), float(Value(2, 1, 2 - z) * 100));
    // 4 pixels per cm = 2500 um per pixel in x and y; z takes the default.
    EXPECT_DOUBLE_EQ(d.info.spacing.x, 2500.0);
    EXPECT_DOUBLE_EQ(d.info.spacing.z, 3.0);
}

TEST(Slices, JpegFolderMatchesPillow) {
    testing::TempDir dir;
    for (int z = 0; z < 4; ++z) WriteJpegSlice(dir / ("j" + std::to_string(z) + ".jpg"), z);
    Dataset d = ReadDataset(dir.Path());
    EXPECT_EQ(d.info.format, "slices (jpeg)");
    ASSERT_EQ(d.info.size, glm::ivec3(kW, kH, 4));
    // Lossy: near the values written.
    for (int z = 0; z < 4; ++z) EXPECT_NEAR(d.At(0, 0).Value(2, 2, z), Value(2, 2, z) * 2, 12);
    if (!testing::PythonHas("PIL")) GTEST_SKIP() << "python3-pil absent";
    bool ok = false;
    std::vector<std::string> files;
    for (int z = 0; z < 4; ++z) files.push_back(dir / ("j" + std::to_string(z) + ".jpg"));
    const std::string out = testing::RunPython(
        "import sys\nfrom PIL import Image\n"
        "for f in sys.argv[1:]:\n"
        "    print(\" \".join(str(v) for v in Image.open(f).getdata()))\n",
        files, &ok);
    ASSERT_TRUE(ok) << out;
    std::vector<double> v = testing::ParseNumbers(out);
    ASSERT_EQ(v.size(), size_t(kW * kH * 4));
    size_t i = 0;
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) ASSERT_EQ(d.At(0, 0).Value(x, y, z), float(v[i++]));
}

TEST(Slices, SingleImagesAreOnePlane) {
    testing::TempDir dir;
    WritePngSlice(dir / "one.png", 0, 1, 16);
    Dataset d = ReadDataset(dir / "one.png");
    EXPECT_EQ(d.info.format, "png");
    ExpectStack(d, 1, 1, 257);
}

// The shared Leica per-plane TIFFs as a folder and as a pattern: the same voxels as the
// file-series reader (io/series.h) gives for one of its files.
TEST(Slices, RealLeicaPlanesMatchTheSeriesReader) {
    const std::string dataDir = testing::DataDir();
    if (dataDir.empty()) FLUORAY_SKIP_WITHOUT_SHARED("FLUORAY_DATA_DIR (shared/data) absent");
    const std::string folder = dataDir + "/scifio_leica_stack";
    Dataset series = ReadDataset(folder + "/leica_stack_Series014_z000_ch00.tif");
    Dataset slices = ReadDataset(folder);
    Dataset pattern = ReadDataset(folder + "/leica_stack_Series014_z%03d_ch00.tif");
    ASSERT_EQ(series.info.size, glm::ivec3(256, 256, 3));  // MANIFEST.tsv: 3x256x256 (ZYX)
    ASSERT_EQ(slices.info.size, series.info.size);
    EXPECT_EQ(slices.At(0, 0).bytes, series.At(0, 0).bytes);
    EXPECT_EQ(pattern.At(0, 0).bytes, series.At(0, 0).bytes);
}

TEST(Slices, BadSlices) {
    testing::TempDir dir;
    // A slice of another width.
    std::filesystem::create_directory(dir / "mixed");
    WriteJpegSlice(dir / "mixed/a1.jpg", 0);
    WriteJpegSlice(dir / "mixed/a2.jpg", 1, kW + 3);
    EXPECT_TRUE(
        ThrowsWith([&] { ReadDataset(dir / "mixed"); }, dir / "mixed/a2.jpg: plane 1 is 8x4"));
    // A multi-page TIFF is not a slice.
    std::filesystem::create_directory(dir / "pages");
    test::PageSpec p;
    p.width = kW, p.height = kH, p.data.assign(kW * kH, 1);
    test::WriteTiff(dir / "pages/a.tif", {p, p});
    EXPECT_TRUE(ThrowsWith([&] { ReadDataset(dir / "pages"); }, "a slice must be one 2D plane"));
    // No slices at all.
    std::filesystem::create_directory(dir / "empty");
    EXPECT_TRUE(ThrowsWith([&] { ReadDataset(dir / "empty"); }, "no PNG, JPEG or TIFF slices"));
    EXPECT_TRUE(ThrowsWith([&] { ReadDataset(dir / "none_%04d.png"); }, "no PNG, JPEG or TIFF"));
    // Truncated JPEG and PNG.
    std::filesystem::create_directory(dir / "cut");
    WriteJpegSlice(dir / "cut/a.jpg", 0);
    Bytes b = testing::ReadAll(dir / "cut/a.jpg");
    b.resize(b.size() / 3);
    testing::WriteFile(dir / "cut/a.jpg", b);
    EXPECT_TRUE(ThrowsWith([&] { ReadDataset(dir / "cut"); }, dir / "cut/a.jpg: "));
    WritePngSlice(dir / "cut.png", 0, 1, 8);
    b = testing::ReadAll(dir / "cut.png");
    b.resize(b.size() - 20);
    testing::WriteFile(dir / "cut.png", b);
    EXPECT_TRUE(
        ThrowsWith([&] { ReadDataset(dir / "cut.png"); }, dir / "cut.png: cannot read PNG"));
    // A list naming a missing file.
    testing::WriteFile(dir / "bad.lst", std::string("missing.png\n"));
    EXPECT_TRUE(ThrowsWith([&] { ReadDataset(dir / "bad.lst"); }, "missing.png"));
}

}  // namespace
}  // namespace fluoray
