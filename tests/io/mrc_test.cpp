// MRC reader: maps written here from the MRC2014 header layout (every mode read, both byte
// orders, permuted axes, an extended header, an image stack), read back against the
// analytic values written; the real EMD-3197 map against python3-mrcfile at test time;
// broken headers give errors that say why.
#include "io/mrc.h"

#include <bit>
#include <cmath>

#include <gtest/gtest.h>

#include "io/format.h"
#include "io/io_test_util.h"
#include "io/python_decoder.h"
#include "shared_data.h"

namespace fluoray {
namespace {

using testing::Bytes;
using testing::ThrowsWith;

// The analytic volume: a value per (x, y, z) that differs at every voxel.
double Ramp(int x, int y, int z) {
    return 3 * x + 20 * y + 100 * z - 50;
}

struct MrcSpec {
    int nx = 4, ny = 3, nz = 2;  // columns, rows, sections
    int mode = 2;
    int mapc = 1, mapr = 2, maps = 3;
    float cell[3] = {8.0f, 9.0f, 10.0f};  // along X, Y, Z (angstroms)
    int m[3] = {0, 0, 0};                 // samples along X, Y, Z; 0 = the volume's size
    float dmin = 0.0f, dmax = 0.0f;
    int nsymbt = 0;
    int ispg = 1;
    bool bigEndian = false;
    bool stamp = true;  // MACHST set; false leaves it zero
};

// Writes a map whose voxel (x, y, z) holds Ramp(x, y, z), stored in the order MAPC, MAPR,
// MAPS give: file axis k runs along volume axis map[k] - 1.
Bytes WriteMrc(const MrcSpec &s, double (*value)(int, int, int) = Ramp) {
    Bytes b;
    auto i32 = [&](int64_t v) {
        s.bigEndian ? testing::PutBe(&b, uint32_t(v), 4) : testing::PutLe(&b, uint32_t(v), 4);
    };
    auto f32 = [&](float v) { i32(int64_t(std::bit_cast<uint32_t>(v))); };
    const int n[3] = {s.nx, s.ny, s.nz};
    const int map[3] = {s.mapc, s.mapr, s.maps};
    int size[3] = {0, 0, 0};  // along X, Y, Z
    for (int k = 0; k < 3; ++k)
        if (map[k] >= 1 && map[k] <= 3) size[map[k] - 1] = n[k];
    i32(s.nx), i32(s.ny), i32(s.nz), i32(s.mode);
    i32(0), i32(0), i32(0);  // NXSTART...
    for (int a = 0; a < 3; ++a) i32(s.m[a] ? s.m[a] : size[a]);
    for (float c : s.cell) f32(c);
    f32(90), f32(90), f32(90);
    i32(s.mapc), i32(s.mapr), i32(s.maps);
    f32(s.dmin), f32(s.dmax), f32(0);
    i32(s.ispg), i32(s.nsymbt);
    while (b.size() < 104) b.push_back(0);
    b.insert(b.end(), {'F', 'E', 'I', '1'});  // EXTTYP
    i32(20140);                               // NVERSION
    while (b.size() < 208) b.push_back(0);
    b.insert(b.end(), {'M', 'A', 'P', ' '});
    if (s.stamp)
        b.insert(b.end(), s.bigEndian ? std::initializer_list<uint8_t>{0x11, 0x11, 0, 0}
                                      : std::initializer_list<uint8_t>{0x44, 0x44, 0, 0});
    while (b.size() < 1024) b.push_back(0);
    for (int i = 0; i < s.nsymbt; ++i) b.push_back(uint8_t(0xA5));
    for (int k2 = 0; k2 < s.nz; ++k2)
        for (int k1 = 0; k1 < s.ny; ++k1)
            for (int k0 = 0; k0 < s.nx; ++k0) {
                int xyz[3];
                xyz[map[0] - 1] = k0, xyz[map[1] - 1] = k1, xyz[map[2] - 1] = k2;
                const double v = value(xyz[0], xyz[1], xyz[2]);
                auto put = [&](uint64_t u, int bytes) {
                    s.bigEndian ? testing::PutBe(&b, u, bytes) : testing::PutLe(&b, u, bytes);
                };
                switch (s.mode) {
                    case 0:
                        put(uint8_t(int8_t(v)), 1);
                        break;
                    case 1:
                        put(uint16_t(int16_t(v)), 2);
                        break;
                    case 2:
                        put(std::bit_cast<uint32_t>(float(v)), 4);
                        break;
                    case 6:
                        put(uint16_t(v), 2);
                        break;
                    case 12:  // binary16 of small integers: exact
                        put(std::bit_cast<uint16_t>(static_cast<_Float16>(v)), 2);
                        break;
                }
            }
    return b;
}

std::string Write(const testing::TempDir &dir, const std::string &name, const Bytes &b) {
    testing::WriteFile(dir / name, b);
    return dir / name;
}

// Expects volume values Ramp(x, y, z) + offset over a grid of `size`.
void ExpectRamp(const Volume &v, glm::ivec3 size, double offset,
                double (*value)(int, int, int) = Ramp) {
    ASSERT_EQ(v.size, size);
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x)
                ASSERT_EQ(v.Value(x, y, z), float(value(x, y, z) + offset))
                    << x << "," << y << "," << z;
}

TEST(Mrc, Float32SpacingFromCell) {
    testing::TempDir dir;
    MrcSpec s;
    std::string p = Write(dir, "a.mrc", WriteMrc(s));
    EXPECT_EQ(DetectFormat(p), "mrc");
    Dataset d = ReadMrc(p);
    EXPECT_EQ(d.info.format, "mrc");
    EXPECT_EQ(d.info.type, VoxelType::F32);
    EXPECT_EQ(d.info.channels, 1);
    EXPECT_EQ(d.info.frames, 1);
    ExpectRamp(d.At(0, 0), {4, 3, 2}, 0);
    // 8 A / 4, 9 A / 3, 10 A / 2, in microns.
    EXPECT_DOUBLE_EQ(d.info.spacing.x, 2e-4);
    EXPECT_DOUBLE_EQ(d.info.spacing.y, 3e-4);
    EXPECT_DOUBLE_EQ(d.info.spacing.z, 5e-4);
    EXPECT_TRUE(d.info.spacingFromFile);
    // No header range (DMIN = DMAX = 0): the data's range maps to [0, 1].
    EXPECT_EQ(d.At(0, 0).rangeMin, float(Ramp(0, 0, 0)));
    EXPECT_EQ(d.At(0, 0).rangeMax, float(Ramp(3, 2, 1)));
}

TEST(Mrc, EveryAxisPermutation) {
    const int perms[6][3] = {{1, 2, 3}, {1, 3, 2}, {2, 1, 3}, {2, 3, 1}, {3, 1, 2}, {3, 2, 1}};
    testing::TempDir dir;
    for (const auto &perm : perms) {
        // The volume is 4 x 3 x 2 along X, Y, Z; the file's N follow its axis order.
        const int size[3] = {4, 3, 2};
        MrcSpec s;
        s.mapc = perm[0], s.mapr = perm[1], s.maps = perm[2];
        s.nx = size[perm[0] - 1], s.ny = size[perm[1] - 1], s.nz = size[perm[2] - 1];
        s.mode = 1;
        std::string name = "p" + std::to_string(perm[0]) + std::to_string(perm[1]) +
                           std::to_string(perm[2]) + ".mrc";
        Dataset d = ReadMrc(Write(dir, name, WriteMrc(s)));
        SCOPED_TRACE(name);
        ExpectRamp(d.At(0, 0), {4, 3, 2}, 32768);  // int16 stored +32768
        // The cell is along X, Y, Z whatever the file order: 8/4, 9/3, 10/2 A.
        EXPECT_DOUBLE_EQ(d.info.spacing.x, 2e-4);
        EXPECT_DOUBLE_EQ(d.info.spacing.z, 5e-4);
    }
}

TEST(Mrc, ModesAndByteOrders) {
    testing::TempDir dir;
    auto small = [](int x, int y, int z) { return double(x + 4 * y + 12 * z); };  // 0..23
    struct Case {
        int mode;
        bool bigEndian, stamp;
        VoxelType type;
        double offset;
    };
    const Case cases[] = {
        {0, false, true, VoxelType::U8, 128}, {1, true, true, VoxelType::U16, 32768},
        {2, true, false, VoxelType::F32, 0},  {6, false, true, VoxelType::U16, 0},
        {6, true, false, VoxelType::U16, 0},  {12, false, true, VoxelType::F32, 0},
        {12, true, true, VoxelType::F32, 0},
    };
    for (const Case &c : cases) {
        MrcSpec s;
        s.mode = c.mode, s.bigEndian = c.bigEndian, s.stamp = c.stamp;
        std::string name = "m" + std::to_string(c.mode) + (c.bigEndian ? "be" : "le") +
                           (c.stamp ? "" : "nostamp") + ".mrc";
        SCOPED_TRACE(name);
        Dataset d = ReadMrc(Write(dir, name, WriteMrc(s, small)));
        EXPECT_EQ(d.info.type, c.type);
        ExpectRamp(d.At(0, 0), {4, 3, 2}, c.offset, small);
    }
}

TEST(Mrc, UnsignedMode0ByStatedRange) {
    // Older writers stored unsigned bytes in mode 0; a stated range of 0..255 says so.
    testing::TempDir dir;
    auto bytes = [](int x, int y, int z) { return double(x * 60 + y + z); };  // up to 182
    MrcSpec s;
    s.mode = 0, s.dmin = 0, s.dmax = 182;
    Bytes b =
        WriteMrc(s, [](int x, int y, int z) { return double(int8_t(uint8_t(x * 60 + y + z))); });
    Dataset d = ReadMrc(Write(dir, "u8.mrc", b));
    EXPECT_EQ(d.info.type, VoxelType::U8);
    ExpectRamp(d.At(0, 0), {4, 3, 2}, 0, bytes);
}

TEST(Mrc, FloatRangeFromHeaderAndExtendedHeaderSkipped) {
    testing::TempDir dir;
    MrcSpec s;
    s.dmin = -1000, s.dmax = 2000, s.nsymbt = 1280;
    std::string p = Write(dir, "ext.mrc", WriteMrc(s));
    Dataset d = ReadMrc(p);
    ExpectRamp(d.At(0, 0), {4, 3, 2}, 0);
    EXPECT_EQ(d.At(0, 0).rangeMin, -1000.0f);
    EXPECT_EQ(d.At(0, 0).rangeMax, 2000.0f);
    // The data's own range is still measured.
    EXPECT_EQ(d.At(0, 0).dataMin, float(Ramp(0, 0, 0)));
    // A range in the options wins.
    ReadOptions o;
    o.rangeMin = 5, o.rangeMax = 6;
    Dataset e = ReadMrc(p, o);
    EXPECT_EQ(e.At(0, 0).rangeMin, 5.0f);
    EXPECT_EQ(e.At(0, 0).rangeMax, 6.0f);
}

TEST(Mrc, ImageStackAsTimePoints) {
    testing::TempDir dir;
    MrcSpec s;
    s.nz = 6, s.ispg = 401, s.m[2] = 2;  // three volumes of two sections
    Dataset d = ReadMrc(Write(dir, "stack.mrcs", WriteMrc(s)));
    ASSERT_EQ(d.info.frames, 3);
    for (int t = 0; t < 3; ++t) {
        ASSERT_EQ(d.At(0, t).size, glm::ivec3(4, 3, 2));
        for (int z = 0; z < 2; ++z)
            EXPECT_EQ(d.At(0, t).Value(1, 2, z), float(Ramp(1, 2, z + 2 * t)));
    }
}

TEST(Mrc, BadHeaders) {
    testing::TempDir dir;
    auto fails = [&](const MrcSpec &s, const std::string &part, size_t cut = 0) {
        Bytes b = WriteMrc(s);
        if (cut) b.resize(b.size() - cut);
        std::string p = Write(dir, "bad.mrc", b);
        return ThrowsWith([&] { ReadMrc(p); }, p + ": ") && ThrowsWith([&] { ReadMrc(p); }, part);
    };
    MrcSpec s;
    EXPECT_TRUE(fails(s, "truncated", 1));
    MrcSpec complex = s;
    complex.mode = 4;
    EXPECT_TRUE(fails(complex, "complex"));
    MrcSpec unknown = s;
    unknown.mode = 7;
    EXPECT_TRUE(fails(unknown, "unknown mode 7"));
    MrcSpec perm = s;
    perm.mapr = 1;
    EXPECT_TRUE(fails(perm, "not a permutation"));
    // An extended header longer than the file (NSYMBT, word 24, says 1 GiB).
    Bytes ext = WriteMrc(s);
    ext[92] = 0, ext[93] = 0, ext[94] = 0, ext[95] = 0x40;
    std::string pe = Write(dir, "ext.mrc", ext);
    EXPECT_TRUE(ThrowsWith([&] { ReadMrc(pe); }, "truncated"));
    // Absurd sizes fail before any allocation: the file is a header and 24 floats.
    Bytes b = WriteMrc(s);
    b[2] = 0x10;  // NX = 1 M
    b[6] = 0x10;  // NY = 1 M
    std::string p = Write(dir, "huge.mrc", b);
    EXPECT_TRUE(ThrowsWith([&] { ReadMrc(p); }, "truncated"));
    for (int i = 0; i < 3; ++i) b[4 * i + 2] = 0xf0;  // 15.7 M each: the product overflows
    p = Write(dir, "overflow.mrc", b);
    EXPECT_TRUE(ThrowsWith([&] { ReadMrc(p); }, "dimensions overflow"));
    testing::WriteFile(dir / "short.mrc", Bytes(100, 0));
    EXPECT_TRUE(ThrowsWith([&] { ReadMrc(dir / "short.mrc"); }, "not an MRC file"));
}

// A map written by python3-mrcfile at test time with permuted axes (MAPC 3, MAPR 1,
// MAPS 2: columns along Z, rows along X, sections along Y) holding 0, 1, 2, ... in file
// order: voxel (x, y, z) is file element [section y][row x][column z].
TEST(Mrc, PermutedAxesWrittenByMrcfile) {
    if (!testing::PythonHas("mrcfile")) GTEST_SKIP() << "python3-mrcfile absent";
    testing::TempDir dir;
    const std::string path = dir / "perm.mrc";
    bool ok = false;
    const std::string out = testing::RunPython(
        "import sys, mrcfile, numpy as np\n"
        "with mrcfile.new(sys.argv[1]) as m:\n"
        "    m.set_data(np.arange(60, dtype=np.float32).reshape(4, 5, 3))\n"
        "    m.header.mapc, m.header.mapr, m.header.maps = 3, 1, 2\n"
        "    m.voxel_size = (2.0, 3.0, 4.0)\n",
        {path}, &ok);
    ASSERT_TRUE(ok) << out;
    Dataset d = ReadMrc(path);
    ASSERT_EQ(d.info.size, glm::ivec3(5, 4, 3));
    for (int z = 0; z < 3; ++z)
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 5; ++x)
                ASSERT_EQ(d.At(0, 0).Value(x, y, z), float((y * 5 + x) * 3 + z)) << x << y << z;
    // mrcfile's voxel_size is CELLA / (MX, MY, MZ), as the reader's.
    EXPECT_DOUBLE_EQ(d.info.spacing.x, 2e-4);
    EXPECT_DOUBLE_EQ(d.info.spacing.y, 3e-4);
    EXPECT_DOUBLE_EQ(d.info.spacing.z, 4e-4);
}

// The real map against python3-mrcfile, decoded when the test runs: mrcfile's array is
// (section, row, column); EMD-3197 has MAPC/R/S 1, 2, 3, so that is (z, y, x).
TEST(Mrc, RealMapMatchesMrcfile) {
    const std::string dataDir = testing::DataDir();
    if (dataDir.empty()) FLUORAY_SKIP_WITHOUT_SHARED("FLUORAY_DATA_DIR (shared/data) absent");
    const std::string path = dataDir + "/ccpem_EMD-3197.map";
    Dataset d = ReadDataset(path);
    EXPECT_EQ(d.info.format, "mrc");
    ASSERT_EQ(d.info.size, glm::ivec3(20, 20, 20));
    EXPECT_EQ(d.info.type, VoxelType::F32);
    // MANIFEST.tsv: voxel 11.4 A.
    EXPECT_NEAR(d.info.spacing.x, 11.4e-4, 1e-12);
    EXPECT_NEAR(d.info.spacing.z, 11.4e-4, 1e-12);
    if (!testing::PythonHas("mrcfile")) GTEST_SKIP() << "python3-mrcfile absent";
    bool ok = false;
    const std::string out = testing::RunPython(
        "import sys, mrcfile\n"
        "m = mrcfile.open(sys.argv[1], permissive=True)\n"
        "h = m.header\n"
        "print(float(h.dmin), float(h.dmax), *m.voxel_size.tolist())\n"
        "print(\" \".join(\"%.9g\" % v for v in m.data.ravel()))\n",
        {path}, &ok);
    ASSERT_TRUE(ok) << out;
    std::vector<double> v = testing::ParseNumbers(out);
    ASSERT_EQ(v.size(), 5u + 8000u);
    EXPECT_EQ(d.At(0, 0).rangeMin, float(v[0]));
    EXPECT_EQ(d.At(0, 0).rangeMax, float(v[1]));
    EXPECT_NEAR(d.info.spacing.x, v[2] * 1e-4, 1e-9);
    const Volume &vol = d.At(0, 0);
    size_t i = 5;
    for (int z = 0; z < 20; ++z)
        for (int y = 0; y < 20; ++y)
            for (int x = 0; x < 20; ++x) ASSERT_EQ(vol.Value(x, y, z), float(v[i++]));
}

}  // namespace
}  // namespace fluoray
