// WriteImage / ReadImage: round trips (bitwise for float formats, exact to quantisation
// for 8/16-bit), the stored integer values checked with libpng/libtiff directly, option
// validation, the temporary-file-then-rename write, and corrupt input.
#include "io/image_io.h"

#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "core/error.h"
#include "io/test_util.h"
#include "io/tiff.h"

namespace fluoray {
namespace {

using test::TempDir;

bool Contains(const std::string &s, const std::string &part) {
    return s.find(part) != std::string::npos;
}

// Colours that exercise clamping (< 0, > 1, NaN, infinity) and rounding (k/255 ± ε, ½).
Image TestImage(int w, int h) {
    Image image(w, h);
    const float special[] = {-0.5f,          0.0f,          0.5f,      1.0f,
                             1.5f,           std::nanf(""), kInfinity, 127.5f / 255.0f,
                             0.25f / 255.0f, 1e-8f,         0.999f};
    for (size_t i = 0; i < image.rgba.size(); ++i) {
        uint32_t h32 = uint32_t(i) * 2654435761u;
        image.rgba[i] = i < 11 ? special[i] : float(h32 >> 8) / float(1 << 24) * 1.2f - 0.1f;
    }
    for (size_t i = 0; i < image.depth.size(); ++i)
        image.depth[i] = i % 3 == 0 ? kInfinity : float(i) * 0.37f;
    return image;
}

bool SameBits(const std::vector<float> &a, const std::vector<float> &b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * 4) == 0;
}

// The value an 8/16-bit file must hold for v, by the header's rule: clamp to [0, 1]
// (NaN → 0), then round(v·max).
uint32_t Expected(float v, uint32_t max) {
    if (std::isnan(v)) return 0;
    double c = std::min(1.0, std::max(0.0, double(v)));
    return uint32_t(std::floor(c * max + 0.5));
}

TEST(ImageIo, ExrRoundTripIsBitwiseIncludingDepth) {
    TempDir dir;
    Image image = TestImage(13, 7);
    std::string path = dir.Path("a.exr");
    WriteImage(path, image);
    Image back = ReadImage(path);
    ASSERT_EQ(back.width, 13);
    ASSERT_EQ(back.height, 7);
    EXPECT_TRUE(SameBits(back.rgba, image.rgba));
    EXPECT_TRUE(SameBits(back.depth, image.depth));
}

TEST(ImageIo, FloatTiffRoundTripIsBitwise) {
    TempDir dir;
    Image image = TestImage(17, 9);
    for (const char *name : {"a.tif", "b.TIFF"}) {
        std::string path = dir.Path(name);
        WriteImage(path, image, WriteOptions{32});
        Image back = ReadImage(path);
        EXPECT_TRUE(SameBits(back.rgba, image.rgba)) << name;
        for (float d : back.depth) EXPECT_EQ(d, kInfinity);  // TIFF keeps no depth
    }
}

TEST(ImageIo, PngStoresRoundedClampedColour) {
    TempDir dir;
    Image image = TestImage(11, 6);
    for (int bits : {8, 16}) {
        std::string path = dir.Path("p" + std::to_string(bits) + ".png");
        WriteImage(path, image, WriteOptions{bits == 8 ? 0 : 16});
        const uint32_t max = bits == 8 ? 255 : 65535;
        // The stored values, read with libpng's simplified API (no conversions: the same
        // channel count and, for 16 bits, big-endian samples swapped to host by it).
        png_image png;
        std::memset(&png, 0, sizeof png);
        png.version = PNG_IMAGE_VERSION;
        ASSERT_TRUE(png_image_begin_read_from_file(&png, path.c_str())) << png.message;
        EXPECT_EQ(png.width, 11u);
        EXPECT_EQ(png.format & PNG_FORMAT_FLAG_ALPHA, 0u);  // RGB
        std::vector<uint8_t> stored;
        std::vector<uint16_t> stored16;
        if (bits == 8) {
            png.format = PNG_FORMAT_RGB;
            stored.resize(PNG_IMAGE_SIZE(png));
            ASSERT_TRUE(png_image_finish_read(&png, nullptr, stored.data(), 0, nullptr));
        } else {
            // 16-bit simplified reads would linearise; read the rows with the full API.
            png_image_free(&png);
            FILE *f = std::fopen(path.c_str(), "rb");
            png_structp p =
                png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
            png_infop info = png_create_info_struct(p);
            png_init_io(p, f);
            png_read_png(p, info, PNG_TRANSFORM_IDENTITY, nullptr);
            ASSERT_EQ(png_get_bit_depth(p, info), 16);
            png_bytepp rows = png_get_rows(p, info);
            for (int y = 0; y < 6; ++y)
                for (int i = 0; i < 11 * 3; ++i)
                    stored16.push_back(uint16_t(rows[y][i * 2] << 8 | rows[y][i * 2 + 1]));
            png_destroy_read_struct(&p, &info, nullptr);
            std::fclose(f);
        }
        for (size_t i = 0; i < image.PixelCount(); ++i)
            for (size_t c = 0; c < 3; ++c) {
                uint32_t want = Expected(image.rgba[i * 4 + c], max);
                uint32_t got = bits == 8 ? stored[i * 3 + c] : stored16[i * 3 + c];
                ASSERT_EQ(got, want) << "pixel " << i << " channel " << c << " bits " << bits;
            }
        // ReadImage gives stored/max, alpha 1.
        Image back = ReadImage(path);
        for (size_t i = 0; i < image.PixelCount(); ++i) {
            for (size_t c = 0; c < 3; ++c)
                ASSERT_EQ(back.rgba[i * 4 + c],
                          float(Expected(image.rgba[i * 4 + c], max)) / float(max));
            ASSERT_EQ(back.rgba[i * 4 + 3], 1.0f);
        }
    }
    // Hand-computed points: ½ → round(127.5) = 128 and round(32767.5) = 32768.
    EXPECT_EQ(Expected(0.5f, 255), 128u);
    EXPECT_EQ(Expected(0.5f, 65535), 32768u);
}

TEST(ImageIo, Tiff16And8QuantiseExactly) {
    TempDir dir;
    Image image = TestImage(10, 5);
    for (int bits : {8, 16}) {
        std::string path = dir.Path("q" + std::to_string(bits) + ".tif");
        WriteImage(path, image, WriteOptions{bits});
        const uint32_t max = bits == 8 ? 255 : 65535;
        TiffFile file(path);
        const TiffPageInfo &p = file.Page(0);
        ASSERT_EQ(p.samplesPerPixel, 4);
        ASSERT_EQ(p.bitsPerSample, bits);
        std::vector<uint8_t> raw(image.PixelCount() * 4 * size_t(bits / 8));
        file.ReadPage(0, raw.data(), raw.size());
        Image back = ReadImage(path);
        for (size_t i = 0; i < image.rgba.size(); ++i) {
            uint32_t want = Expected(image.rgba[i], max), got;
            if (bits == 8) {
                got = raw[i];
            } else {
                uint16_t v;
                std::memcpy(&v, &raw[i * 2], 2);
                got = v;
            }
            ASSERT_EQ(got, want) << i;
            ASSERT_EQ(back.rgba[i], float(want) / float(max)) << i;
        }
    }
}

TEST(ImageIo, OptionsAndExtensionsAreValidated) {
    TempDir dir;
    Image image(2, 2);
    auto message = [&](const std::string &path, int bits) -> std::string {
        try {
            WriteImage(path, image, WriteOptions{bits});
        } catch (const Error &e) {
            return e.what();
        }
        return "";
    };
    std::string exr = dir.Path("x.exr");
    EXPECT_TRUE(Contains(message(exr, 16), exr + ": bits=16")) << message(exr, 16);
    EXPECT_TRUE(Contains(message(dir.Path("x.png"), 32), "bits=32"));
    EXPECT_TRUE(Contains(message(dir.Path("x.tif"), 12), "bits=12"));
    EXPECT_TRUE(Contains(message(dir.Path("x.jpg"), 0), "x.jpg: unknown image extension"));
    EXPECT_THROW(WriteImage(dir.Path("e.png"), Image()), Error);
    EXPECT_THROW(ReadImage(dir.Path("x.bmp")), Error);
    EXPECT_TRUE(IsImageExtension("a/b.EXR"));
    EXPECT_TRUE(IsImageExtension("b.tiff"));
    EXPECT_TRUE(IsImageExtension("b.png"));
    EXPECT_FALSE(IsImageExtension("b.jpg"));
    EXPECT_FALSE(IsImageExtension("png"));
    EXPECT_TRUE(std::filesystem::is_empty(dir.Root()));  // nothing was left behind
}

TEST(ImageIo, WritesGoThroughATemporaryFileAndRename) {
    TempDir dir;
    Image image = TestImage(4, 3);
    std::string path = dir.Path("out.png");
    WriteImage(path, image);
    WriteImage(path, image, WriteOptions{16});  // overwrite in place
    // A target that cannot be replaced (a folder of that name): the write fails, names
    // the file and leaves no temporary behind.
    std::string blocked = dir.Path("blocked.exr");
    std::filesystem::create_directory(blocked);
    try {
        WriteImage(blocked, image);
        FAIL();
    } catch (const Error &e) {
        EXPECT_TRUE(Contains(e.what(), blocked + ": ")) << e.what();
    }
    EXPECT_THROW(WriteImage(dir.Path("no/such/folder/x.tif"), image), Error);
    std::vector<std::string> names;
    for (const auto &entry : std::filesystem::directory_iterator(dir.Root()))
        names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, (std::vector<std::string>{"blocked.exr", "out.png"}));
    EXPECT_EQ(ReadImage(path).width, 4);
}

// A PNG signature and an IHDR chunk for width × height, 8-bit RGB, and nothing else.
std::vector<uint8_t> PngHeaderOnly(uint32_t width, uint32_t height) {
    std::vector<uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    std::vector<uint8_t> chunk = {0, 0, 0, 13, 'I', 'H', 'D', 'R'};
    for (uint32_t v : {width, height})
        for (int s = 24; s >= 0; s -= 8) chunk.push_back(uint8_t(v >> s));
    chunk.insert(chunk.end(), {8, 2, 0, 0, 0});
    uLong crc = crc32(0, chunk.data() + 4, uInt(chunk.size() - 4));
    for (int s = 24; s >= 0; s -= 8) chunk.push_back(uint8_t(crc >> s));
    out.insert(out.end(), chunk.begin(), chunk.end());
    return out;
}

TEST(ImageIo, CorruptFilesThrowNamingTheFile) {
    TempDir dir;
    Image image = TestImage(40, 30);
    std::vector<std::string> bad;
    for (const char *name : {"t.png", "t.exr", "t.tif"}) {
        std::string path = dir.Path(name);
        WriteImage(path, image);
        std::vector<uint8_t> bytes = test::ReadFileBytes(path);
        bytes.resize(bytes.size() / 2);
        std::string cut = dir.Path(std::string("cut_") + name);
        test::WriteFileBytes(cut, bytes);
        bad.push_back(cut);
    }
    std::string huge = dir.Path("huge.png");
    test::WriteFileBytes(huge, PngHeaderOnly(1000000, 1000000));
    bad.push_back(huge);
    std::string junk = dir.Path("junk.exr");
    test::WriteFileBytes(junk, {1, 2, 3, 4, 5});
    bad.push_back(junk);
    bad.push_back(dir.Path("missing.png"));
    for (const std::string &path : bad) {
        try {
            ReadImage(path);
            ADD_FAILURE() << path << " read without error";
        } catch (const Error &e) {
            EXPECT_TRUE(Contains(e.what(), path + ": ")) << e.what();
        }
    }
}

}  // namespace
}  // namespace fluoray
