#include "raymarch/empty_space.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "core/parallel.h"
#include "raymarch/sampler.h"

namespace fluoray {

namespace {

template <typename T>
void BuildTyped(const Volume &volume, MacrocellGrid *grid) {
    const VoxelGrid<T> g(volume);
    const int B = kMacrocellSize;
    const glm::ivec3 n = volume.size, cells = grid->cells;
    // One work item per row of cells along x: it reads the (B + 1)² voxel rows that the
    // row of cells covers, so every voxel is read about (1 + 1/B)² times.
    ParallelFor(int64_t(cells.y) * cells.z, [&](int64_t item) {
        int cy = int(item % cells.y), cz = int(item / cells.y);
        int y0 = cy * B, y1 = std::min(y0 + B, n.y - 1);
        int z0 = cz * B, z1 = std::min(z0 + B, n.z - 1);
        std::vector<T> lo(size_t(cells.x), std::numeric_limits<T>::max());
        std::vector<T> hi(size_t(cells.x), std::numeric_limits<T>::lowest());
        for (int z = z0; z <= z1; ++z)
            for (int y = y0; y <= y1; ++y) {
                const T *row = g.data + g.strideY * size_t(y) + g.strideZ * size_t(z);
                for (int cx = 0; cx < cells.x; ++cx) {
                    int x0 = cx * B, x1 = std::min(x0 + B, n.x - 1);
                    T a = lo[cx], b = hi[cx];
                    for (int x = x0; x <= x1; ++x) a = std::min(a, row[x]), b = std::max(b, row[x]);
                    if constexpr (std::is_floating_point_v<T>) {
                        // std::min ignores NaN; a NaN voxel must keep its cell (see below).
                        for (int x = x0; x <= x1; ++x)
                            if (row[x] != row[x]) a = row[x];
                    }
                    lo[cx] = a, hi[cx] = b;
                }
            }
        for (int cx = 0; cx < cells.x; ++cx)
            grid->range[grid->Index(cx, cy, cz)] = glm::vec2(float(lo[cx]), float(hi[cx]));
    });
}

}  // namespace

MacrocellGrid BuildMacrocellGrid(const Volume &volume) {
    MacrocellGrid grid;
    grid.volumeSize = volume.size;
    grid.cells = {MacrocellCount(volume.size.x), MacrocellCount(volume.size.y),
                  MacrocellCount(volume.size.z)};
    grid.range.assign(size_t(grid.cells.x) * grid.cells.y * grid.cells.z, glm::vec2(0.0f));
    if (volume.VoxelCount() == 0) return grid;
    switch (volume.type) {
        case VoxelType::U8:
            BuildTyped<uint8_t>(volume, &grid);
            break;
        case VoxelType::U16:
            BuildTyped<uint16_t>(volume, &grid);
            break;
        case VoxelType::F32:
            BuildTyped<float>(volume, &grid);
            break;
    }
    return grid;
}

std::vector<float> ClassifyMacrocells(const MacrocellGrid &grid,
                                      const TransferFunctionConstants &tf) {
    std::vector<float> vMax(grid.range.size());
    for (size_t i = 0; i < grid.range.size(); ++i) {
        // Widen by 8 ulps of the larger magnitude: three lerps round by at most a few.
        float lo = grid.range[i].x, hi = grid.range[i].y;
        float margin = 8.0f * 1.1920929e-7f * std::max(std::fabs(lo), std::fabs(hi)) + 1e-30f;
        float va = ScaledValue(tf, lo - margin), vb = ScaledValue(tf, hi + margin);
        float vLo = std::min(va, vb), vHi = std::max(va, vb);
        // NaN voxels (f32) make the range NaN: keep such cells, the reference samples them.
        if (!(vLo == vLo) || !(vHi == vHi))
            vMax[i] = kInfinity;
        else
            vMax[i] = AllRejected(tf, vLo, vHi) ? -kInfinity : vHi;
    }
    return vMax;
}

std::vector<uint8_t> EmptyDistance(const MacrocellGrid &grid, const std::vector<float> &vMax) {
    const glm::ivec3 n = grid.cells;
    const int K = kMaxEmptyDistance;
    std::vector<uint8_t> d(vMax.size()), e(vMax.size());
    for (size_t i = 0; i < vMax.size(); ++i) d[i] = vMax[i] > -kInfinity ? 0 : uint8_t(K);
    // d ← min over |o| < K of max(|o|, d at the offset o along the axis).
    auto pass = [&](const std::vector<uint8_t> &src, std::vector<uint8_t> &dst, int axis) {
        const size_t stride = axis == 0 ? 1 : axis == 1 ? size_t(n.x) : size_t(n.x) * n.y;
        const int len = n[axis];
        for (int z = 0; z < n.z; ++z)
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
