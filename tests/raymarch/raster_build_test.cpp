// The per-frame raster build's SIMD kernels (raymarch/raster_build.h) against their
// definitions written out plainly: the projection bit for bit (the double formula, rounding
// half away from zero, the range flags), the coverage of each triangle and its bins by
// testing every pixel centre of the image with the raster's inside test written out; each
// on every SIMD target the machine can run.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include "raymarch/for_each_target.h"
#include "raymarch/raster_build.h"

using namespace fluoray;

namespace {

constexpr int64_t kOne = int64_t(1) << kFractionBits;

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

using fluoray::testing::ForEachTarget;

// std::llround: half away from zero.
int64_t Round(double x) {
    return std::llround(x);
}

}  // namespace

TEST(ProjectVertices, IsTheDoubleFormulaRoundedHalfAwayBitForBit) {
    ForEachTarget([] {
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
                    auto dot = [&](const double *a) {
                        return q[0] * a[0] + q[1] * a[1] + q[2] * a[2];
                    };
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
    });
}

TEST(ProjectVertices, RoundsExactHalvesAwayFromZeroAndFlagsTheRanges) {
    ForEachTarget([] {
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
    });
}

namespace {

// PrimaryRaster's inside test written out (primary_raster.cpp): the corners ordered so that
// cross(b − a, c − a) > 0, then every edge function E = d × (P − start) positive, or zero
// on a top or left edge (d.y < 0, or d.y = 0 and d.x > 0); nothing for a triangle seen
// edge-on.
bool Inside(const int64_t *a, const int64_t *b, const int64_t *c, int64_t px, int64_t py) {
    const int64_t *p[3] = {a, b, c};
    const __int128 area =
        __int128(b[0] - a[0]) * (c[1] - a[1]) - __int128(b[1] - a[1]) * (c[0] - a[0]);
    if (area == 0) return false;
    if (area < 0) std::swap(p[1], p[2]);
    for (int k = 0; k < 3; ++k) {
        const int64_t *s = p[(k + 1) % 3], *e = p[(k + 2) % 3];
        const int64_t dx = e[0] - s[0], dy = e[1] - s[1];
        const __int128 edge = __int128(dx) * (py - s[1]) - __int128(dy) * (px - s[0]);
        const bool topLeft = dy < 0 || (dy == 0 && dx > 0);
        if (topLeft ? edge < 0 : edge <= 0) return false;
    }
    return true;
}

uint64_t Packed(int bx0, int bx1, int by0, int by1) {
    return uint64_t(bx0) | uint64_t(bx1) << 16 | uint64_t(by0) << 32 | uint64_t(by1) << 48;
}

}  // namespace

TEST(TriangleCoverage, IsTheRastersInsideTestCentreByCentre) {
    ForEachTarget([] {
        std::mt19937 rng(5);
        const int width = 100, height = 70;  // bins of 16: 7 × 5, the last ones partial
        const BinGrid grid{width - 1, height - 1};
        std::vector<int64_t> v;
        std::vector<uint32_t> tri;
        auto vertex = [&](int64_t x, int64_t y) {
            v.insert(v.end(), {x, y, 0});
            return uint32_t(v.size() / 3 - 1);
        };
        // Small triangles all over the image and across its borders, with corners anywhere
        // or on a half-pixel grid (so that edges run exactly through centres: the fill rule),
        // some with two corners alike (seen edge-on), a few larger ones.
        std::uniform_int_distribution<int64_t> where(-6 * kOne, 106 * kOne);
        std::uniform_int_distribution<int64_t> jitter(-2 * kOne, 2 * kOne), halves(-4, 4);
        std::uniform_int_distribution<int> kind(0, 9);
        for (int i = 0; i < 3000; ++i) {
            const int64_t x = where(rng), y = where(rng) * 7 / 10;
            const int k = kind(rng);
            uint32_t c[3];
            for (uint32_t &ci : c) {
                if (k < 4) {
                    ci = vertex(x + jitter(rng), y + jitter(rng));
                } else if (k < 8) {  // corners on pixel centres and half-way between them
                    const int64_t cx = (x / kOne) * kOne + kOne / 2,
                                  cy = (y / kOne) * kOne + kOne / 2;
                    ci = vertex(cx + halves(rng) * kOne / 2, cy + halves(rng) * kOne / 2);
                } else {
                    ci = vertex(x + 8 * jitter(rng), y + 8 * jitter(rng));
                }
            }
            if (kind(rng) == 0) c[2] = c[1];  // edge-on
            tri.insert(tri.end(), {c[0], c[1], c[2]});
        }
        const size_t n = tri.size() / 3 - 1;  // not a multiple of a vector: the tail is padded
        std::vector<uint64_t> bins(n + 1, 7);
        std::vector<uint16_t> masks(n + 1, 7);
        TriangleCoverage(tri.data(), n, v.data(), grid, bins.data(), masks.data());
        EXPECT_EQ(bins[n], 7u);  // one past the end: left alone
        EXPECT_EQ(masks[n], 7u);
        size_t covered = 0, noneCovered = 0, larger = 0;
        for (size_t i = 0; i < n; ++i) {
            const int64_t *a = &v[3 * tri[3 * i]], *b = &v[3 * tri[3 * i + 1]],
                          *c = &v[3 * tri[3 * i + 2]];
            int64_t lo[2], hi[2], first[2], last[2];
            for (int k = 0; k < 2; ++k) {
                lo[k] = std::min({a[k], b[k], c[k]}), hi[k] = std::max({a[k], b[k], c[k]});
                // The first and last pixel whose centre i·one + ½ lies in [lo, hi].
                first[k] = int64_t(std::ceil(double(lo[k] - kOne / 2) / double(kOne)));
                last[k] = int64_t(std::floor(double(hi[k] - kOne / 2) / double(kOne)));
            }
            const bool small = last[0] - first[0] < 4 && last[1] - first[1] < 4;
            uint16_t wantMask = 0;
            int bx0 = 1 << 20, bx1 = -1, by0 = 1 << 20, by1 = -1;
            for (int y = 0; y < height; ++y)
                for (int x = 0; x < width; ++x) {
                    const int64_t px = x * kOne + kOne / 2, py = y * kOne + kOne / 2;
                    const bool inBox = px >= lo[0] && px <= hi[0] && py >= lo[1] && py <= hi[1];
                    if (small ? !Inside(a, b, c, px, py) : !inBox) continue;
                    if (small) wantMask |= uint16_t(1u << (4 * (y - first[1]) + (x - first[0])));
                    bx0 = std::min(bx0, x / 16), bx1 = std::max(bx1, x / 16);
                    by0 = std::min(by0, y / 16), by1 = std::max(by1, y / 16);
                }
            const uint64_t wantBins = bx1 >= 0 ? Packed(bx0, bx1, by0, by1) : kEmptyBins;
            EXPECT_EQ(masks[i], wantMask) << "triangle " << i;
            EXPECT_EQ(bins[i], wantBins) << "triangle " << i;
            if (!small)
                ++larger;
            else if (wantMask)
                ++covered;
            else
                ++noneCovered;
        }
        // Every case was tried, many times.
        EXPECT_GT(covered, 1000u);
        EXPECT_GT(noneCovered, 300u);
        EXPECT_GT(larger, 200u);
    });
}

TEST(TriangleCoverage, ListsATriangleOnlyInTheBinsOfItsCoveredCentres) {
    ForEachTarget([] {
        // A sliver across the corner of four bins whose only covered centre is in bin (1, 1),
        // and one whose box reaches into bin (1, 0) but covers a centre in bin (0, 0) only.
        const BinGrid grid{63, 63};
        auto px = [](double x) { return int64_t(x * kOne); };
        const std::vector<int64_t> v = {px(15.2), px(14.6), 0, px(16.6), px(16.7), 0,
                                        px(16.8), px(16.5), 0, px(13.2), px(3.2),  0,
                                        px(16.9), px(3.4),  0, px(13.3), px(3.9),  0};
        const std::vector<uint32_t> tri = {0, 1, 2, 3, 4, 5};
        uint64_t bins[2];
        uint16_t masks[2];
        TriangleCoverage(tri.data(), 2, v.data(), grid, bins, masks);
        // Triangle 0: box centres 15–16 in x and y; only (16, 16) is inside.
        EXPECT_EQ(masks[0], 1u << (4 * 1 + 1));
        EXPECT_EQ(bins[0], Packed(1, 1, 1, 1));
        // Triangle 1: box centres 13–16 in x, row 3; (13, 3) is inside, (16, 3) is not.
        EXPECT_EQ(masks[1] & 1u, 1u);
        EXPECT_EQ(masks[1] & (1u << 3), 0u);
        EXPECT_EQ(bins[1], Packed(0, 0, 0, 0));
    });
}
