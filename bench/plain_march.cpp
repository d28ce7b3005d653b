// Highway kernel of bench/plain_march.h (foreach_target: one copy per target, picked at
// run time).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "bench/plain_march.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cstdint>

#include "bench/plain_march.h"
#include "raymarch/voxel_fetch-inl.h"

HWY_BEFORE_NAMESPACE();
namespace fluoray {
namespace HWY_NAMESPACE {

using MF = hn::Mask<DF>;

double PlainMipU16Kernel(const Volume &volume, const PlainRays &rays, size_t begin, size_t end) {
    const DF df;
    const DI di;
    const size_t N = hn::Lanes(df);
    const glm::ivec3 s = volume.size;
    const Fetch<uint16_t> fetch =
        MakeFetch<uint16_t>(volume.bytes.data(), s, volume.bytes.size(), false);
    const VF hiX = hn::Set(df, float(s.x - 1)), hiY = hn::Set(df, float(s.y - 1)),
             hiZ = hn::Set(df, float(s.z - 1));
    const VI maxX = hn::Set(di, s.x - 2), maxY = hn::Set(di, s.y - 2), maxZ = hn::Set(di, s.z - 2);
    const VI strideY = hn::Set(di, s.x), strideZ = hn::Set(di, s.x * s.y);
    const VF half = hn::Set(df, 0.5f);
    double sum = 0.0;
    for (size_t r = begin; r < end; r += N) {
        const VF ox = hn::LoadU(df, &rays.ox[r]), oy = hn::LoadU(df, &rays.oy[r]),
                 oz = hn::LoadU(df, &rays.oz[r]);
        const VF dx = hn::LoadU(df, &rays.dx[r]), dy = hn::LoadU(df, &rays.dy[r]),
                 dz = hn::LoadU(df, &rays.dz[r]);
        const VF t0 = hn::LoadU(df, &rays.t0[r]), dt = hn::LoadU(df, &rays.dt[r]);
        const VI n = hn::LoadU(di, &rays.n[r]);
        int longest = 0;
        for (size_t l = 0; l < N; ++l) longest = std::max(longest, rays.n[r + l]);
        VF best = hn::Zero(df);
        for (int j = 0; j < longest; ++j) {
            const VF t = hn::Add(t0, hn::Mul(hn::Add(hn::Set(df, float(j)), half), dt));
            VF qx, qy, qz;
            VI ix, iy, iz;
            ClampAxisVec(hn::Add(ox, hn::Mul(t, dx)), hiX, maxX, &qx, &ix);
            ClampAxisVec(hn::Add(oy, hn::Mul(t, dy)), hiY, maxY, &qy, &iy);
            ClampAxisVec(hn::Add(oz, hn::Mul(t, dz)), hiZ, maxZ, &qz, &iz);
            const VF v = SampleLinearVec(fetch, qx, qy, qz, ix, iy, iz, strideY, strideZ);
            const MF live = hn::RebindMask(df, hn::Gt(n, hn::Set(di, j)));
            best = hn::IfThenElse(live, hn::Max(best, v), best);
        }
        sum += double(hn::GetLane(hn::SumOfLanes(df, best)));
    }
    return sum;
}

}  // namespace HWY_NAMESPACE
}  // namespace fluoray
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace fluoray {

HWY_EXPORT(PlainMipU16Kernel);

PlainRays SetupPlainRays(const MarchContext &ctx) {
    PlainRays p;
    const Camera &cam = ctx.camera;
    auto push = [&](const RaySetup &r) {
        p.ox.push_back(r.oIndex.x), p.oy.push_back(r.oIndex.y), p.oz.push_back(r.oIndex.z);
        p.dx.push_back(r.dIndex.x), p.dy.push_back(r.dIndex.y), p.dz.push_back(r.dIndex.z);
        p.t0.push_back(r.t0), p.dt.push_back(r.hit ? r.dt : 1.0f);
        p.n.push_back(r.hit ? r.samples : 0);
    };
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const RaySetup r = SetupRay(cam.GenerateRay(x + 0.5, y + 0.5), ctx);
            if (!r.hit) continue;
            push(r);
            p.samples += r.samples;
        }
    while (p.n.size() % 16) push(RaySetup{});
    return p;
}

double PlainMipU16(const Volume &volume, const PlainRays &rays, size_t begin, size_t end) {
    return HWY_DYNAMIC_DISPATCH(PlainMipU16Kernel)(volume, rays, begin, end);
}

}  // namespace fluoray
#endif  // HWY_ONCE
