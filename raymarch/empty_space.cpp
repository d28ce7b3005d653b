#include "raymarch/empty_space.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "core/parallel.h"
#include "raymarch/sampler.h"

namespace fluoray {

namespace {

// The raw (min, max) of every block of B voxels per axis (plus the apron) of a grid of
// `count` blocks, handed to store(index, lo, hi) (x fastest).
template <typename T, typename Store>
void BlockRanges(const Volume &volume, int B, glm::ivec3 count, const Store &store) {
    const VoxelGrid<T> g(volume);
    const glm::ivec3 n = volume.size;
    // One work item per row of blocks along x: it reads the (B + 1)² voxel rows that the
    // row covers, so every voxel is read about (1 + 1/B)² times.
    ParallelFor(int64_t(count.y) * count.z, [&](int64_t item) {
        int by = int(item % count.y), bz = int(item / count.y);
        int y0 = by * B, y1 = std::min(y0 + B, n.y - 1);
        int z0 = bz * B, z1 = std::min(z0 + B, n.z - 1);
        std::vector<T> lo(size_t(count.x), std::numeric_limits<T>::max());
        std::vector<T> hi(size_t(count.x), std::numeric_limits<T>::lowest());
        for (int z = z0; z <= z1; ++z)
            for (int y = y0; y <= y1; ++y) {
                const T *row = g.data + g.strideY * size_t(y) + g.strideZ * size_t(z);
                for (int bx = 0; bx < count.x; ++bx) {
                    int x0 = bx * B, x1 = std::min(x0 + B, n.x - 1);
                    T a = lo[bx], b = hi[bx];
                    for (int x = x0; x <= x1; ++x) a = std::min(a, row[x]), b = std::max(b, row[x]);
                    if constexpr (std::is_floating_point_v<T>) {
                        // std::min ignores NaN; a NaN voxel must keep its cell (see below).
                        for (int x = x0; x <= x1; ++x)
                            if (row[x] != row[x]) a = row[x];
                    }
                    lo[bx] = a, hi[bx] = b;
                }
            }
        const size_t base = size_t(count.x) * (size_t(by) + size_t(count.y) * size_t(bz));
        for (int bx = 0; bx < count.x; ++bx) store(base + size_t(bx), lo[bx], hi[bx]);
    });
}

// BlockRanges for sub-cells (B = 4) of integer voxels, about twice as fast (30 against
// 63 ms for 512×512×128 u16 on two threads, both loaded): one work
// item per slab of sub-cells along z reads each of its voxel rows once, reduces the row
// along x (pairs of neighbours first, a contiguous loop the compiler vectorises, then
// three pairs per block), and folds it into the one or two rows of blocks along y that
// hold it. Every voxel is read about 1 + 1/B times.
template <typename T, typename Store>
void SubcellRanges(const Volume &volume, glm::ivec3 count, const Store &store) {
    static_assert(std::is_integral_v<T>);
    constexpr int B = kSubcellSize;
    static_assert(B == 4, "the x reduction below takes three pairs per block");
    const VoxelGrid<T> g(volume);
    const glm::ivec3 n = volume.size;
    ParallelFor(count.z, [&](int64_t item) {
        const int bz = int(item);
        const int z0 = bz * B, z1 = std::min(z0 + B, n.z - 1);
        const size_t plane = size_t(count.x) * size_t(count.y);
        std::vector<T> lo(plane, std::numeric_limits<T>::max());
        std::vector<T> hi(plane, std::numeric_limits<T>::lowest());
        std::vector<T> pairLo(size_t(n.x)), pairHi(size_t(n.x)), rowLo(size_t(count.x)),
            rowHi(size_t(count.x));
        for (int z = z0; z <= z1; ++z)
            for (int y = 0; y < n.y; ++y) {
                const T *v = g.data + g.strideY * size_t(y) + g.strideZ * size_t(z);
                for (int x = 0; x + 1 < n.x; ++x) {
                    pairLo[x] = std::min(v[x], v[x + 1]);
                    pairHi[x] = std::max(v[x], v[x + 1]);
                }
                for (int bx = 0; bx < count.x; ++bx) {
                    const int x0 = bx * B;
                    if (x0 + B <= n.x - 1) {  // [x0, x0 + 4] = pairs at x0, x0 + 2, x0 + 3
                        rowLo[bx] = std::min(std::min(pairLo[x0], pairLo[x0 + 2]), pairLo[x0 + 3]);
                        rowHi[bx] = std::max(std::max(pairHi[x0], pairHi[x0 + 2]), pairHi[x0 + 3]);
                    } else {  // the last block, cut at the end of the row
                        T a = v[x0], b = v[x0];
                        for (int x = x0 + 1; x < n.x; ++x)
                            a = std::min(a, v[x]), b = std::max(b, v[x]);
                        rowLo[bx] = a, rowHi[bx] = b;
                    }
                }
                // Row y belongs to block y/B (the last one at most) and, on a block
                // boundary, to the block before as its apron.
                auto fold = [&](int by) {
                    T *l = lo.data() + size_t(by) * size_t(count.x);
                    T *h = hi.data() + size_t(by) * size_t(count.x);
                    for (int bx = 0; bx < count.x; ++bx)
                        l[bx] = std::min(l[bx], rowLo[bx]), h[bx] = std::max(h[bx], rowHi[bx]);
                };
                const int by = std::min(y / B, count.y - 1);
                fold(by);
                if (y % B == 0 && y > 0 && y / B - 1 != by) fold(y / B - 1);
            }
        const size_t base = plane * size_t(bz);
        for (size_t i = 0; i < plane; ++i) store(base + i, lo[i], hi[i]);
    });
}

template <typename T>
void BuildTyped(const Volume &volume, bool subcells, MacrocellGrid *grid) {
    auto cellsOnly = [&] {
        BlockRanges<T>(volume, kMacrocellSize, grid->cells, [&](size_t i, T lo, T hi) {
            grid->range[i] = glm::vec2(float(lo), float(hi));
        });
    };
    if constexpr (std::is_floating_point_v<T>) {
        cellsOnly();
    } else if (!subcells) {
        cellsOnly();
    } else {
        // The sub-cells first; a cell's range is the union of its sub-cells' (their
        // voxels and aprons together are exactly the cell's voxels and apron).
        const glm::ivec3 sc = grid->subcells;
        grid->subRange.resize(size_t(sc.x) * sc.y * sc.z);
        SubcellRanges<T>(volume, sc, [&](size_t i, T lo, T hi) {
            grid->subRange[i] = {uint16_t(lo), uint16_t(hi)};
        });
        const glm::ivec3 c = grid->cells;
        ParallelFor(int64_t(c.y) * c.z, [&](int64_t item) {
            const int cy = int(item % c.y), cz = int(item / c.y);
            for (int cx = 0; cx < c.x; ++cx) {
                uint16_t lo = std::numeric_limits<uint16_t>::max(), hi = 0;
                for (int z = 2 * cz; z < std::min(2 * cz + 2, sc.z); ++z)
                    for (int y = 2 * cy; y < std::min(2 * cy + 2, sc.y); ++y)
                        for (int x = 2 * cx; x < std::min(2 * cx + 2, sc.x); ++x) {
                            const SubcellRange r = grid->subRange[grid->SubIndex(x, y, z)];
                            lo = std::min(lo, r.lo), hi = std::max(hi, r.hi);
                        }
                grid->range[grid->Index(cx, cy, cz)] = glm::vec2(float(lo), float(hi));
            }
        });
    }
}

}  // namespace

MacrocellGrid BuildMacrocellGrid(const Volume &volume, bool subcells) {
    MacrocellGrid grid;
    grid.volumeSize = volume.size;
    grid.cells = {MacrocellCount(volume.size.x), MacrocellCount(volume.size.y),
                  MacrocellCount(volume.size.z)};
    grid.subcells = {SubcellCount(volume.size.x), SubcellCount(volume.size.y),
                     SubcellCount(volume.size.z)};
    grid.range.assign(size_t(grid.cells.x) * grid.cells.y * grid.cells.z, glm::vec2(0.0f));
    if (volume.VoxelCount() == 0) return grid;
    switch (volume.type) {
        case VoxelType::U8:
            BuildTyped<uint8_t>(volume, subcells, &grid);
            break;
        case VoxelType::U16:
            BuildTyped<uint16_t>(volume, subcells, &grid);
            break;
        case VoxelType::F32:
            BuildTyped<float>(volume, subcells, &grid);
            break;
    }
    return grid;
}

namespace {

// vMax of a raw range [lo, hi] (the header's conventions).
float RangeVMax(const TransferFunctionConstants &tf, float lo, float hi) {
    // Widen by 8 ulps of the larger magnitude: three lerps round by at most a few.
    float margin = 8.0f * 1.1920929e-7f * std::max(std::fabs(lo), std::fabs(hi)) + 1e-30f;
    float va = ScaledValue(tf, lo - margin), vb = ScaledValue(tf, hi + margin);
    float vLo = std::min(va, vb), vHi = std::max(va, vb);
    // NaN voxels (f32) make the range NaN: keep such cells, the reference samples them.
    if (!(vLo == vLo) || !(vHi == vHi)) return kInfinity;
    return AllRejected(tf, vLo, vHi) ? -kInfinity : vHi;
}

}  // namespace

std::vector<float> ClassifyMacrocells(const MacrocellGrid &grid,
                                      const TransferFunctionConstants &tf) {
    std::vector<float> vMax(grid.range.size());
    for (size_t i = 0; i < grid.range.size(); ++i)
        vMax[i] = RangeVMax(tf, grid.range[i].x, grid.range[i].y);
    return vMax;
}

std::vector<float> ClassifySubcells(const MacrocellGrid &grid,
                                    const TransferFunctionConstants &tf) {
    const glm::ivec3 sc = grid.subcells;
    std::vector<float> vMax(size_t(sc.x) * sc.y * sc.z);
    // (Per frame: in parallel over slices, each sub-cell on its own.)
    ParallelFor(sc.z, [&](int64_t item) {
        const int z = int(item);
        for (int y = 0; y < sc.y; ++y)
            for (int x = 0; x < sc.x; ++x) {
                const size_t i = grid.SubIndex(x, y, z);
                if (grid.subRange.empty()) {  // f32, or built without: the cell's range
                    const glm::vec2 r = grid.range[grid.Index(x / 2, y / 2, z / 2)];
                    vMax[i] = RangeVMax(tf, r.x, r.y);
                } else {
                    vMax[i] = RangeVMax(tf, float(grid.subRange[i].lo), float(grid.subRange[i].hi));
                }
            }
    });
    return vMax;
}

std::vector<uint8_t> SubcellEmptyDistance(glm::ivec3 subcells, const std::vector<float> &vMax) {
    MacrocellGrid shape;  // EmptyDistance reads only the dimensions
    shape.cells = subcells;
    return EmptyDistance(shape, vMax);
}

std::vector<uint8_t> EmptyDistance(const MacrocellGrid &grid, const std::vector<float> &vMax) {
    const glm::ivec3 n = grid.cells;
    const int K = kMaxEmptyDistance;
    std::vector<uint8_t> d(vMax.size()), e(vMax.size());
    for (size_t i = 0; i < vMax.size(); ++i) d[i] = vMax[i] > -kInfinity ? 0 : uint8_t(K);
    // d ← min over |o| < K of max(|o|, d at the offset o along the axis). Each pass reads
    // one array and writes the other, so its slices run in parallel (per frame, the
    // sub-cells' pass took 12 ms on one thread).
    auto pass = [&](const std::vector<uint8_t> &src, std::vector<uint8_t> &dst, int axis) {
        const size_t stride = axis == 0 ? 1 : axis == 1 ? size_t(n.x) : size_t(n.x) * n.y;
        const int len = n[axis];
        ParallelFor(n.z, [&](int64_t item) {
            const int z = int(item);
            for (int y = 0; y < n.y; ++y)
                for (int x = 0; x < n.x; ++x) {
                    size_t i = grid.Index(x, y, z);
                    int c = axis == 0 ? x : axis == 1 ? y : z;
                    int best = src[i];
                    for (int o = 1; o < std::min(best, K); ++o) {
                        if (c - o >= 0)
                            best = std::min(best, std::max(o, int(src[i - o * stride])));
                        if (c + o < len)
                            best = std::min(best, std::max(o, int(src[i + o * stride])));
                    }
                    dst[i] = uint8_t(best);
                }
        });
    };
    pass(d, e, 0);
    pass(e, d, 1);
    pass(d, e, 2);
    e.resize((e.size() + 3) / 4 * 4, uint8_t(K));  // the pad: see the header
    return e;
}

std::vector<float> MipCellBound(const std::vector<float> &vMax,
                                const TransferFunctionConstants &tf) {
    std::vector<float> bound(vMax.size(), kInfinity);
    if (tf.w > 0.0f || tf.boundary > 0.0f || !(tf.offset > 0.0f)) return bound;
    const float cap = MipCurveMaximum(tf);
    for (size_t i = 0; i < vMax.size(); ++i) {
        float v = vMax[i];
        if (v == -kInfinity) {
            bound[i] = -kInfinity;
            continue;
        }
        if (!(v < kInfinity)) continue;  // NaN voxels: no bound
        float t = PowF(Clamp(v / tf.offset, tf.tMin, tf.tMax), tf.e);
        bound[i] = std::min(t * (1.0f + kPowMonotoneMargin) + 1e-30f, cap);
    }
    return bound;
}

float MipCurveMaximum(const TransferFunctionConstants &tf) {
    float m = PowF(tf.tMax, tf.e);
    if (tf.e == 1.0f || !(tf.tMax > 0.0f) || !(tf.tMax < kInfinity)) return m;
    const float lo = tf.tMax * (1.0f - kPowMonotoneMargin);
    for (float x = tf.tMax; x >= lo && x >= tf.tMin; x = std::nextafter(x, 0.0f))
        m = std::max(m, PowF(x, tf.e));
    return m;
}

}  // namespace fluoray
