// The Highway kernels of raster_build.h, compiled once per target by foreach_target and
// picked at run time by HWY_DYNAMIC_DISPATCH.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raymarch/raster_build.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "raymarch/raster_build.h"

#include <algorithm>

HWY_BEFORE_NAMESPACE();
namespace fluoray {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

size_t ProjectVerticesImpl(const float *positions, size_t n, const Projection2D &pr, int64_t *out,
                           bool *inRange, bool *small) {
    const hn::ScalableTag<double> d;
    const hn::RebindToSigned<decltype(d)> di;
    const hn::Rebind<float, decltype(d)> df;  // the positions, one per lane
    using V = hn::Vec<decltype(d)>;
    const size_t N = hn::Lanes(d);
    const V px = hn::Set(d, pr.position[0]), py = hn::Set(d, pr.position[1]),
            pz = hn::Set(d, pr.position[2]);
    const V rx = hn::Set(d, pr.right[0]), ry = hn::Set(d, pr.right[1]),
            rz = hn::Set(d, pr.right[2]);
    const V dx = hn::Set(d, pr.down[0]), dy = hn::Set(d, pr.down[1]), dz = hn::Set(d, pr.down[2]);
    const V fx = hn::Set(d, pr.forward[0]), fy = hn::Set(d, pr.forward[1]),
            fz = hn::Set(d, pr.forward[2]);
    const V sx = hn::Set(d, pr.scaleX), sy = hn::Set(d, pr.scaleY);
    const V cx = hn::Set(d, pr.centreX), cy = hn::Set(d, pr.centreY);
    const V one = hn::Set(d, pr.one), limit = hn::Set(d, pr.maxPixels);
    const V halfV = hn::Set(d, 0.5), minusHalf = hn::Set(d, -0.5);
    const auto range = hn::Set(di, pr.int64Range);
    auto inside = hn::Eq(hn::Zero(di), hn::Zero(di)), near = inside;  // all true
    // RoundHalfAway (primary_raster.h): truncated, then a step away from zero where the
    // dropped fraction is at least ½, the same double operations.
    auto round = [&](V x) HWY_ATTR {
        const auto whole = hn::ConvertTo(di, x);
        const V fraction = hn::Sub(x, hn::ConvertTo(d, whole));
        const auto up = hn::RebindMask(di, hn::Ge(fraction, halfV));
        const auto down = hn::RebindMask(di, hn::Le(fraction, minusHalf));
        return hn::Sub(hn::Add(whole, hn::IfThenElseZero(up, hn::Set(di, 1))),
                       hn::IfThenElseZero(down, hn::Set(di, 1)));
    };
    size_t i = 0;
    for (; i + N <= n; i += N) {
        hn::Vec<decltype(df)> a, b, c;
        hn::LoadInterleaved3(df, positions + 3 * i, a, b, c);
        // q = position − camera, then glm::dot's order: (q.x·r.x + q.y·r.y) + q.z·r.z.
        const V qx = hn::Sub(hn::PromoteTo(d, a), px), qy = hn::Sub(hn::PromoteTo(d, b), py),
                qz = hn::Sub(hn::PromoteTo(d, c), pz);
        auto dot = [&](V ux, V uy, V uz) HWY_ATTR {
            return hn::Add(hn::Add(hn::Mul(qx, ux), hn::Mul(qy, uy)), hn::Mul(qz, uz));
        };
        const V x = hn::Add(hn::Mul(dot(rx, ry, rz), sx), cx);
        const V y = hn::Add(hn::Mul(dot(dx, dy, dz), sy), cy);
        const V t = dot(fx, fy, fz);
        inside = hn::And(inside, hn::RebindMask(di, hn::And(hn::Lt(hn::Abs(x), limit),
                                                            hn::Lt(hn::Abs(y), limit))));
        const auto ix = round(hn::Mul(x, one)), iy = round(hn::Mul(y, one));
        near = hn::And(near, hn::And(hn::Lt(hn::Abs(ix), range), hn::Lt(hn::Abs(iy), range)));
        hn::StoreInterleaved3(ix, iy, hn::BitCast(di, t), di, out + 3 * i);
    }
    *inRange = hn::AllTrue(di, inside);
    *small = hn::AllTrue(di, near);
    return i;
}

// One vector of triangles of TriangleCoverage (raster_build.h).
HWY_INLINE void CoverageStep(const uint32_t *triangles, const int64_t *vertices,
                             const BinGrid &grid, uint64_t *bins, uint64_t *masks) {
    const hn::ScalableTag<int64_t> d;
    const hn::RebindToFloat<decltype(d)> df;
    const hn::RebindToUnsigned<decltype(d)> du64;
    const hn::Rebind<uint32_t, decltype(d)> du;  // the triangles' indices, one per lane
    using V = hn::Vec<decltype(d)>;
    using F = hn::Vec<decltype(df)>;
    const V zero = hn::Zero(d), size = hn::Set(d, kMaskSize);
    constexpr int64_t kOne = int64_t(1) << kFractionBits;
    const V half = hn::Set(d, kOne / 2), roundUp = hn::Set(d, kOne - 1 - kOne / 2);
    const V lastX = hn::Set(d, grid.lastX), lastY = hn::Set(d, grid.lastY);
    hn::Vec<decltype(du)> a, b, c;
    hn::LoadInterleaved3(du, triangles, a, b, c);
    // Vertex k's x and y are vertices[3k] and vertices[3k + 1].
    auto at = [&](hn::Vec<decltype(du)> k) HWY_ATTR {
        const V w = hn::BitCast(d, hn::PromoteTo(du64, k));
        return hn::Add(hn::ShiftLeft<1>(w), w);
    };
    const V ia = at(a), ib = at(b), ic = at(c);
    const V xa = hn::GatherIndex(d, vertices, ia), xb = hn::GatherIndex(d, vertices, ib),
            xc = hn::GatherIndex(d, vertices, ic);
    const V ya = hn::GatherIndex(d, vertices + 1, ia), yb = hn::GatherIndex(d, vertices + 1, ib),
            yc = hn::GatherIndex(d, vertices + 1, ic);
    // The first and last pixel centre of the box (CentreRange in primary_raster.cpp: >> is
    // the floor division), then clamped to the image.
    const V ux0 = hn::ShiftRight<kFractionBits>(hn::Add(hn::Min(hn::Min(xa, xb), xc), roundUp));
    const V ux1 = hn::ShiftRight<kFractionBits>(hn::Sub(hn::Max(hn::Max(xa, xb), xc), half));
    const V uy0 = hn::ShiftRight<kFractionBits>(hn::Add(hn::Min(hn::Min(ya, yb), yc), roundUp));
    const V uy1 = hn::ShiftRight<kFractionBits>(hn::Sub(hn::Max(hn::Max(ya, yb), yc), half));
    const V x0 = hn::Max(ux0, zero), x1 = hn::Min(ux1, lastX);
    const V y0 = hn::Max(uy0, zero), y1 = hn::Min(uy1, lastY);
    const auto noCentre = hn::Or(hn::Gt(x0, x1), hn::Gt(y0, y1));
    // A box of at most 4 centres each way: the vertices lie within 5 pixels of each other
    // (2^19 in fixed point), so every difference, product and edge function below is an
    // integer under 2^41, exact in double.
    const auto small = hn::And(hn::Lt(hn::Sub(ux1, ux0), size), hn::Lt(hn::Sub(uy1, uy0), size));

    // Corners relative to a, oriented as the raster orients them: b and c swapped where
    // cross(b − a, c − a) < 0.
    const F bx = hn::ConvertTo(df, hn::Sub(xb, xa)), by = hn::ConvertTo(df, hn::Sub(yb, ya));
    const F cx = hn::ConvertTo(df, hn::Sub(xc, xa)), cy = hn::ConvertTo(df, hn::Sub(yc, ya));
    const F zeroF = hn::Zero(df);
    const F area = hn::Sub(hn::Mul(bx, cy), hn::Mul(by, cx));
    const auto flip = hn::Lt(area, zeroF);
    const F p1x = hn::IfThenElse(flip, cx, bx), p1y = hn::IfThenElse(flip, cy, by);
    const F p2x = hn::IfThenElse(flip, bx, cx), p2y = hn::IfThenElse(flip, by, cy);
    // Edge k runs from corner k + 1 to corner k + 2 (corner 0 at the origin), E_k(P) =
    // d × (P − start); a centre with E_k = 0 is inside only where d.y < 0, or d.y = 0
    // and d.x > 0: inside where E_k ≥ threshold_k.
    const F dx[3] = {hn::Sub(p2x, p1x), hn::Neg(p2x), p1x};
    const F dy[3] = {hn::Sub(p2y, p1y), hn::Neg(p2y), p1y};
    const F sx[3] = {p1x, p2x, zeroF}, sy[3] = {p1y, p2y, zeroF};
    // The first centre relative to a.
    const F ox = hn::ConvertTo(df, hn::Sub(hn::Add(hn::ShiftLeft<kFractionBits>(ux0), half), xa));
    const F oy = hn::ConvertTo(df, hn::Sub(hn::Add(hn::ShiftLeft<kFractionBits>(uy0), half), ya));
    const F one = hn::Set(df, double(kOne)), oneF = hn::Set(df, 1.0);
    F rowE[3], stepX[3], stepY[3], threshold[3];
    for (int k = 0; k < 3; ++k) {
        rowE[k] = hn::Sub(hn::Mul(dx[k], hn::Sub(oy, sy[k])), hn::Mul(dy[k], hn::Sub(ox, sx[k])));
        stepX[k] = hn::Mul(dy[k], one);  // E_k one centre to the right: − d.y·one
        stepY[k] = hn::Mul(dx[k], one);  // one centre down: + d.x·one
        const auto onEdgeInside =
            hn::Or(hn::Lt(dy[k], zeroF), hn::And(hn::Eq(dy[k], zeroF), hn::Gt(dx[k], zeroF)));
        threshold[k] = hn::IfThenZeroElse(onEdgeInside, oneF);
    }
    // Every centre of the 4×4 window from (ux0, uy0) inside the triangle (the window's
    // rows and columns beyond every small lane's box are skipped: no centre outside a box
    // is inside its triangle) ...
    const V columnsUsed = hn::MaxOfLanes(d, hn::IfThenElseZero(small, hn::Sub(ux1, ux0)));
    const V rowsUsed = hn::MaxOfLanes(d, hn::IfThenElseZero(small, hn::Sub(uy1, uy0)));
    const int columnCount = int(hn::GetLane(columnsUsed)) + 1;
    const int rowCount = int(hn::GetLane(rowsUsed)) + 1;
    V mask = zero;
    for (int j = 0; j < rowCount; ++j) {
        F e[3] = {rowE[0], rowE[1], rowE[2]};
        for (int i = 0; i < columnCount; ++i) {
            const auto in = hn::And(hn::And(hn::Ge(e[0], threshold[0]), hn::Ge(e[1], threshold[1])),
                                    hn::Ge(e[2], threshold[2]));
            mask = hn::Or(mask, hn::IfThenElseZero(hn::RebindMask(d, in),
                                                   hn::Set(d, int64_t(1) << (kMaskSize * j + i))));
            for (int k = 0; k < 3; ++k) e[k] = hn::Sub(e[k], stepX[k]);
        }
        for (int k = 0; k < 3; ++k) rowE[k] = hn::Add(rowE[k], stepY[k]);
    }
    // ... and in the image. (Highway has only < and > for integers.)
    auto outside = [&](V at, V last)
                       HWY_ATTR { return hn::Or(hn::Lt(at, zero), hn::Gt(at, last)); };
    V columnsIn = zero, inImage = zero;
    for (int i = 0; i < kMaskSize; ++i)
        columnsIn =
            hn::Or(columnsIn, hn::IfThenZeroElse(outside(hn::Add(ux0, hn::Set(d, i)), lastX),
                                                 hn::Set(d, int64_t(1) << i)));
    for (int j = 0; j < kMaskSize; ++j)
        inImage = hn::Or(inImage, hn::IfThenZeroElse(outside(hn::Add(uy0, hn::Set(d, j)), lastY),
                                                     hn::ShiftLeftSame(columnsIn, kMaskSize * j)));
    mask = hn::And(mask, inImage);
    // Seen edge-on: no crossing, as in the raster. (No centre passes the test above
    // then anyway: the three edge functions sum to 0 and cannot all reach their
    // thresholds; this says so without relying on it.)
    mask = hn::IfThenZeroElse(hn::RebindMask(d, hn::Eq(area, zeroF)), mask);
    mask = hn::IfThenElseZero(small, mask);

    // The bins of a small box's covered centres: its columns (rows) lie in at most two
    // bins, the first one's from (ux0 >> kBinBits).
    auto coveredBins = [&](V first, V lines, V *b0, V *b1) HWY_ATTR {
        const V bin = hn::ShiftRight<kBinBits>(first);
        V inFirst = zero;  // the lines of the window in bin `bin`
        for (int i = 0; i < kMaskSize; ++i)
            inFirst = hn::Or(
                inFirst, hn::IfThenElseZero(
                             hn::Eq(hn::ShiftRight<kBinBits>(hn::Add(first, hn::Set(d, i))), bin),
                             hn::Set(d, int64_t(1) << i)));
        const V one1 = hn::Set(d, 1);
        *b0 = hn::IfThenElse(hn::Eq(hn::And(lines, inFirst), zero), hn::Add(bin, one1), bin);
        *b1 = hn::IfThenElse(hn::Eq(hn::AndNot(inFirst, lines), zero), bin, hn::Add(bin, one1));
    };
    const V nibble = hn::Set(d, (1 << kMaskSize) - 1);
    // (The mask's rows are kMaskSize bits each: its columns are the OR of the rows.)
    const V columns = hn::And(
        hn::Or(hn::Or(mask, hn::ShiftRight<kMaskSize>(mask)),
               hn::Or(hn::ShiftRight<2 * kMaskSize>(mask), hn::ShiftRight<3 * kMaskSize>(mask))),
        nibble);
    V rows = zero;
    for (int j = 0; j < kMaskSize; ++j)
        rows =
            hn::Or(rows, hn::IfThenZeroElse(
                             hn::Eq(hn::And(hn::ShiftRightSame(mask, kMaskSize * j), nibble), zero),
                             hn::Set(d, int64_t(1) << j)));
    V cbx0, cbx1, cby0, cby1;
    coveredBins(ux0, columns, &cbx0, &cbx1);
    coveredBins(uy0, rows, &cby0, &cby1);
    // A larger box: the bins of its centres in the image.
    const V bx0 = hn::IfThenElse(small, cbx0, hn::ShiftRight<kBinBits>(x0));
    const V bx1 = hn::IfThenElse(small, cbx1, hn::ShiftRight<kBinBits>(x1));
    const V by0 = hn::IfThenElse(small, cby0, hn::ShiftRight<kBinBits>(y0));
    const V by1 = hn::IfThenElse(small, cby1, hn::ShiftRight<kBinBits>(y1));
    const auto empty = hn::Or(noCentre, hn::And(small, hn::Eq(mask, zero)));
    // Packed as BinRange's four int16 (x0, x1, y0, y1); every value is ≥ 0 where the
    // triangle is listed.
    const V packed = hn::Or(hn::Or(bx0, hn::ShiftLeft<16>(bx1)),
                            hn::Or(hn::ShiftLeft<32>(by0), hn::ShiftLeft<48>(by1)));
    hn::StoreU(hn::BitCast(du64, hn::IfThenElse(empty, hn::Set(d, int64_t(kEmptyBins)), packed)),
               du64, bins);
    hn::StoreU(hn::BitCast(du64, mask), du64, masks);
}

void TriangleCoverageImpl(const uint32_t *triangles, size_t n, const int64_t *vertices,
                          const BinGrid &grid, uint64_t *bins, uint16_t *masks) {
    const hn::ScalableTag<int64_t> d;
    const size_t N = hn::Lanes(d);
    HWY_ALIGN uint64_t mask[HWY_MAX_BYTES / sizeof(uint64_t)];
    size_t i = 0;
    for (; i + N <= n; i += N) {
        CoverageStep(triangles + 3 * i, vertices, grid, bins + i, mask);
        for (size_t k = 0; k < N; ++k) masks[i + k] = uint16_t(mask[k]);
    }
    if (i == n) return;
    // The last partial vector: its triangles, then copies of the last one.
    uint32_t tail[3 * HWY_MAX_BYTES / sizeof(uint64_t)];
    uint64_t tailBins[HWY_MAX_BYTES / sizeof(uint64_t)];
    for (size_t k = 0; k < N; ++k)
        for (int c = 0; c < 3; ++c) tail[3 * k + c] = triangles[3 * std::min(i + k, n - 1) + c];
    CoverageStep(tail, vertices, grid, tailBins, mask);
    for (size_t k = 0; i + k < n; ++k) bins[i + k] = tailBins[k], masks[i + k] = uint16_t(mask[k]);
}

}  // namespace HWY_NAMESPACE
}  // namespace fluoray
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace fluoray {

HWY_EXPORT(ProjectVerticesImpl);
HWY_EXPORT(TriangleCoverageImpl);

size_t ProjectVertices(const float *positions, size_t n, const Projection2D &projection,
                       int64_t *out, bool *inRange, bool *small) {
    return HWY_DYNAMIC_DISPATCH(ProjectVerticesImpl)(positions, n, projection, out, inRange, small);
}

void TriangleCoverage(const uint32_t *triangles, size_t n, const int64_t *vertices,
                      const BinGrid &grid, uint64_t *bins, uint16_t *masks) {
    HWY_DYNAMIC_DISPATCH(TriangleCoverageImpl)(triangles, n, vertices, grid, bins, masks);
}

}  // namespace fluoray
#endif  // HWY_ONCE
