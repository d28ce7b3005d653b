// The Highway kernels of raster_build.h, compiled once per target by foreach_target and
// picked at run time by HWY_DYNAMIC_DISPATCH.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raymarch/raster_build.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "raymarch/raster_build.h"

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

size_t TriangleBinsImpl(const uint32_t *triangles, size_t n, const int64_t *vertices,
                        const BinGrid &grid, uint64_t *out) {
    const hn::ScalableTag<int64_t> d;
    const hn::Rebind<uint32_t, decltype(d)> du;  // the triangles' indices, one per lane
    using V = hn::Vec<decltype(d)>;
    const size_t N = hn::Lanes(d);
    const V half = hn::Set(d, grid.half), roundUp = hn::Set(d, grid.one - 1 - grid.half);
    const V zero = hn::Zero(d), lastX = hn::Set(d, grid.lastX), lastY = hn::Set(d, grid.lastY);
    const V empty = hn::Set(d, int64_t(kEmptyBins));
    size_t i = 0;
    for (; i + N <= n; i += N) {
        hn::Vec<decltype(du)> a, b, c;
        hn::LoadInterleaved3(du, triangles + 3 * i, a, b, c);
        // Vertex k's x and y are vertices[3k] and vertices[3k + 1].
        auto at = [&](hn::Vec<decltype(du)> k) HWY_ATTR {
            const V w = hn::BitCast(d, hn::PromoteTo(hn::RebindToUnsigned<decltype(d)>(), k));
            return hn::Add(hn::ShiftLeft<1>(w), w);
        };
        const V ia = at(a), ib = at(b), ic = at(c);
        const V xa = hn::GatherIndex(d, vertices, ia), xb = hn::GatherIndex(d, vertices, ib),
                xc = hn::GatherIndex(d, vertices, ic);
        const V ya = hn::GatherIndex(d, vertices + 1, ia),
                yb = hn::GatherIndex(d, vertices + 1, ib),
                yc = hn::GatherIndex(d, vertices + 1, ic);
        // The pixel centres of the box (CentreRange in primary_raster.cpp: >> is the floor
        // division), clamped to the image.
        const V x0 =
            hn::Max(hn::ShiftRight<16>(hn::Add(hn::Min(hn::Min(xa, xb), xc), roundUp)), zero);
        const V x1 =
            hn::Min(hn::ShiftRight<16>(hn::Sub(hn::Max(hn::Max(xa, xb), xc), half)), lastX);
        const V y0 =
            hn::Max(hn::ShiftRight<16>(hn::Add(hn::Min(hn::Min(ya, yb), yc), roundUp)), zero);
        const V y1 =
            hn::Min(hn::ShiftRight<16>(hn::Sub(hn::Max(hn::Max(ya, yb), yc), half)), lastY);
        const auto none = hn::Or(hn::Gt(x0, x1), hn::Gt(y0, y1));
        // Bins of 16 pixels, packed as BinRange's four int16 (x0, x1, y0, y1); every value
        // is ≥ 0 where the box is not empty.
        const V packed =
            hn::Or(hn::Or(hn::ShiftRight<4>(x0), hn::ShiftLeft<16>(hn::ShiftRight<4>(x1))),
                   hn::Or(hn::ShiftLeft<32>(hn::ShiftRight<4>(y0)),
                          hn::ShiftLeft<48>(hn::ShiftRight<4>(y1))));
        const hn::RebindToUnsigned<decltype(d)> du64;
        hn::StoreU(hn::BitCast(du64, hn::IfThenElse(none, empty, packed)), du64, out + i);
    }
    return i;
}

}  // namespace HWY_NAMESPACE
}  // namespace fluoray
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace fluoray {

HWY_EXPORT(ProjectVerticesImpl);
HWY_EXPORT(TriangleBinsImpl);

size_t ProjectVertices(const float *positions, size_t n, const Projection2D &projection,
                       int64_t *out, bool *inRange, bool *small) {
    return HWY_DYNAMIC_DISPATCH(ProjectVerticesImpl)(positions, n, projection, out, inRange, small);
}

size_t TriangleBins(const uint32_t *triangles, size_t n, const int64_t *vertices,
                    const BinGrid &grid, uint64_t *out) {
    return HWY_DYNAMIC_DISPATCH(TriangleBinsImpl)(triangles, n, vertices, grid, out);
}

}  // namespace fluoray
#endif  // HWY_ONCE
