// The per-frame raster build's SIMD kernels (raymarch/raster_build.h) against their
// definitions written out plainly: the projection bit for bit (the double formula, rounding
// half away from zero, the range flags), the bins of each triangle's pixel centres by
// counting the centres one by one.
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "raymarch/raster_build.h"

using namespace fluoray;

namespace {

constexpr int64_t kOne = 1 << 16;

Projection2D MakeProjection(std::mt19937 &rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Projection2D p{};
    for (int k = 0; k < 3; ++k) {
        p.position[k] = 100.0 * u(rng);
        p.right[k] = u(rng), p.down[k] = u(rng), p.forward[k] = u(rng);
    }
    p.scaleX = 3.7 + u(rng), p.scaleY = 2.9 + u(rng);
    p.centreX = 512.0, p.centreY = 384.5;
    p.one = double(kOne);
    p.maxPixels = std::ldexp(1.0, 40);
    p.int64Range = int64_t(1) << 29;
    return p;
}

// std::llround: half away from zero.
int64_t Round(double x) {
    return std::llround(x);
}

}  // namespace

TEST(ProjectVertices, IsTheDoubleFormulaRoundedHalfAwayBitForBit) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> coord(-300.0f, 300.0f);
    for (int trial = 0; trial < 20; ++trial) {
        const Projection2D p = MakeProjection(rng);
        for (size_t n : {size_t(0), size_t(1), size_t(7), size_t(8), size_t(9), size_t(100)}) {
            std::vector<float> pos(3 * n);
            for (float &c : pos) c = coord(rng);
            std::vector<int64_t> out(3 * n, -7);
            bool inRange = false, small = false;
            const size_t done = ProjectVertices(pos.data(), n, p, out.data(), &inRange, &small);
            ASSERT_LE(done, n);
            ASSERT_LT(n - done, 16u);  // all but a partial vector
            EXPECT_TRUE(inRange);
            EXPECT_TRUE(small);
            for (size_t i = 0; i < done; ++i) {
                const double q[3] = {double(pos[3 * i]) - p.position[0],
                                     double(pos[3 * i + 1]) - p.position[1],
                                     double(pos[3 * i + 2]) - p.position[2]};
                auto dot = [&](const double *a) { return q[0] * a[0] + q[1] * a[1] + q[2] * a[2]; };
                const double x = dot(p.right) * p.scaleX + p.centreX;
                const double y = dot(p.down) * p.scaleY + p.centreY;
                const double t = dot(p.forward);
                EXPECT_EQ(out[3 * i], Round(x * p.one)) << i;
                EXPECT_EQ(out[3 * i + 1], Round(y * p.one)) << i;
                double got;
                std::memcpy(&got, &out[3 * i + 2], sizeof got);
                EXPECT_EQ(got, t) << i;
            }
            for (size_t i = 3 * done; i < 3 * n; ++i) EXPECT_EQ(out[i], -7);  // left alone
        }
    }
}

TEST(ProjectVertices, RoundsExactHalvesAwayFromZeroAndFlagsTheRanges) {
    // x = position.x·one: the fixed-point value ±k + ½ exactly.
    Projection2D p{};
    p.right[0] = 1.0, p.down[1] = 1.0, p.forward[2] = 1.0;
    p.scaleX = p.scaleY = 1.0;
    p.one = 1.0;  // one unit per pixel, so x itself is rounded
    p.maxPixels = 1000.0;
    p.int64Range = 100;
    const float xs[16] = {0.5f,  -0.5f,  1.5f, -1.5f, 2.4999998f, -2.4999998f, 99.5f, -99.5f,
                          0.25f, -0.75f, 3.0f, -3.0f, 7.5f,       -7.5f,       0.0f,  -0.0f};
    const int64_t want[16] = {1, -1, 2, -2, 2, -2, 100, -100, 0, -1, 3, -3, 8, -8, 0, 0};
    std::vector<float> pos(3 * 16, 0.0f);
    for (int i = 0; i < 16; ++i) pos[3 * i] = xs[i];
    std::vector<int64_t> out(3 * 16);
    bool inRange = false, small = true;
    const size_t done = ProjectVertices(pos.data(), 16, p, out.data(), &inRange, &small);
    ASSERT_EQ(done, 16u);  // a multiple of every vector length
    for (int i = 0; i < 16; ++i) EXPECT_EQ(out[3 * i], want[i]) << xs[i];
    EXPECT_TRUE(inRange);
    EXPECT_FALSE(small);       // ±100 is not within ±100
    pos[3 * 5 + 1] = 2000.0f;  // one vertex beyond maxPixels in y
    ProjectVertices(pos.data(), 16, p, out.data(), &inRange, &small);
    EXPECT_FALSE(inRange);
}

TEST(TriangleBins, AreTheBinsOfTheCentresInsideEachBoxCountedOneByOne) {
    std::mt19937 rng(5);
    const int width = 100, height = 70;  // bins of 16: 7 × 5, the last ones partial
    const BinGrid grid{kOne, kOne / 2, width - 1, height - 1};
    // Vertices around and beyond the image, some exactly on pixel centres.
    std::uniform_int_distribution<int64_t> pixel(-40 * kOne, 140 * kOne);
    std::uniform_int_distribution<int> pick(0, 3);
    const size_t nv = 64;
    std::vector<int64_t> v(3 * nv);
    for (size_t i = 0; i < nv; ++i) {
        for (int k = 0; k < 2; ++k) {
            int64_t c = pixel(rng);
            if (pick(rng) == 0) c = (c / kOne) * kOne + kOne / 2;  // on a centre
            v[3 * i + k] = c;
        }
        v[3 * i + 2] = 0;
    }
    // Small triangles too (a box that may hold no centre).
    std::uniform_int_distribution<uint32_t> vertex(0, uint32_t(nv - 1));
    std::uniform_int_distribution<int64_t> jitter(-kOne, kOne);
    std::vector<uint32_t> tri;
    for (int i = 0; i < 300; ++i)
        for (int k = 0; k < 3; ++k) tri.push_back(vertex(rng));
    for (int i = 0; i < 97; ++i) {
        const uint32_t a = uint32_t(v.size() / 3);
        const int64_t x = pixel(rng) / 2 + 20 * kOne, y = pixel(rng) / 2 + 10 * kOne;
        for (int k = 0; k < 3; ++k) v.insert(v.end(), {x + jitter(rng), y + jitter(rng), 0});
        tri.insert(tri.end(), {a, a + 1, a + 2});
    }
    const size_t n = tri.size() / 3;
    std::vector<uint64_t> out(n, 0);
    const size_t done = TriangleBins(tri.data(), n, v.data(), grid, out.data());
    ASSERT_LE(done, n);
    ASSERT_LT(n - done, 16u);
    size_t empty = 0;
    for (size_t i = 0; i < done; ++i) {
        int64_t lo[2], hi[2];
        for (int k = 0; k < 2; ++k) {
            lo[k] = hi[k] = v[3 * tri[3 * i] + k];
            for (int j = 1; j < 3; ++j) {
                lo[k] = std::min(lo[k], v[3 * tri[3 * i + j] + k]);
                hi[k] = std::max(hi[k], v[3 * tri[3 * i + j] + k]);
            }
        }
        // Every pixel whose centre lies in the box, one by one.
        int bx0 = 1 << 20, bx1 = -1, by0 = 1 << 20, by1 = -1;
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                const int64_t cx = x * kOne + kOne / 2, cy = y * kOne + kOne / 2;
                if (cx < lo[0] || cx > hi[0] || cy < lo[1] || cy > hi[1]) continue;
                bx0 = std::min(bx0, x / 16), bx1 = std::max(bx1, x / 16);
                by0 = std::min(by0, y / 16), by1 = std::max(by1, y / 16);
            }
        uint64_t want = kEmptyBins;
        if (bx1 >= 0)
            want = uint64_t(bx0) | uint64_t(bx1) << 16 | uint64_t(by0) << 32 | uint64_t(by1) << 48;
        else
            ++empty;
        EXPECT_EQ(out[i], want) << "triangle " << i;
    }
    EXPECT_GT(empty, 10u);        // boxes with no centre were tried ...
    EXPECT_LT(empty, done - 50);  // ... and many with some
}
