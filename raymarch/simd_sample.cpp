// Highway kernels of simd_sample.h, compiled once per target by foreach_target and
// picked at run time by HWY_DYNAMIC_DISPATCH; the scalar version is at the bottom.
//
// One vector holds consecutive samples of one ray (16 on AVX-512). Gathers fetch the
// voxels (raymarch/voxel_fetch-inl.h): trilinear costs 4 gathers, not 8.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raymarch/simd_sample.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cstdint>
#include <limits>

#include "raymarch/simd_sample.h"
#include "raymarch/voxel_fetch-inl.h"

HWY_BEFORE_NAMESPACE();
namespace fluoray {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <typename T>
void SampleRunTyped(const VoxelView &view, const SampleRun &run, float *out, glm::vec2 *range) {
    const DF df;
    const DI di;
    const size_t N = hn::Lanes(df);
    Fetch<T> fetch{static_cast<decltype(Fetch<T>::base)>(view.data), int32_t(view.bytes) - 4};
    const glm::ivec3 n = view.size;
    const VF ox = hn::Set(df, run.oIndex.x), oy = hn::Set(df, run.oIndex.y),
             oz = hn::Set(df, run.oIndex.z);
    const VF dx = hn::Set(df, run.dIndex.x), dy = hn::Set(df, run.dIndex.y),
             dz = hn::Set(df, run.dIndex.z);
    const VF t0 = hn::Set(df, run.t0), dt = hn::Set(df, run.dt), half = hn::Set(df, 0.5f);
    const VF hiX = hn::Set(df, float(n.x - 1)), hiY = hn::Set(df, float(n.y - 1)),
             hiZ = hn::Set(df, float(n.z - 1));
    const VI strideY = hn::Set(di, n.x), strideZ = hn::Set(di, n.x * n.y);
    const VF scale = hn::Set(df, view.normScale), bias = hn::Set(df, view.normBias);
    VF lo = hn::Set(df, std::numeric_limits<float>::infinity());
    VF hi = hn::Neg(lo);
    HWY_ALIGN float tail[hn::MaxLanes(df)];

    for (int k = 0; k < run.count; k += int(N)) {
        // 1. Sample positions on the reference's grid: t = t0 + (j + ½)·Δt, p = o + t·d.
        VF j = hn::ConvertTo(df, hn::Iota(di, run.j0 + k));
        VF t = hn::Add(t0, hn::Mul(hn::Add(j, half), dt));
        VF px = hn::Add(ox, hn::Mul(t, dx)), py = hn::Add(oy, hn::Mul(t, dy)),
           pz = hn::Add(oz, hn::Mul(t, dz));
        // 2. The reference's trilinear or nearest sample (voxel_fetch-inl.h).
        VF raw;
        if (view.interpolation == Interpolation::Linear) {
            VI ix, iy, iz;
            ClampAxisVec(px, hiX, hn::Set(di, n.x - 2), &px, &ix);
            ClampAxisVec(py, hiY, hn::Set(di, n.y - 2), &py, &iy);
            ClampAxisVec(pz, hiZ, hn::Set(di, n.z - 2), &pz, &iz);
            raw = SampleLinearVec(fetch, px, py, pz, ix, iy, iz, strideY, strideZ);
        } else {
            raw = SampleNearestVec(fetch, px, py, pz, hn::Set(di, n.x - 1), hn::Set(di, n.y - 1),
                                   hn::Set(di, n.z - 1), strideY, strideZ);
        }
        VF x = hn::Add(hn::Mul(raw, scale), bias);
        // 3. Store, and fold the valid lanes into the run's range.
        size_t valid = std::min(N, size_t(run.count - k));
        if (valid == N) {
            hn::StoreU(x, df, out + k);
            lo = hn::Min(lo, x), hi = hn::Max(hi, x);
        } else {
            hn::Store(x, df, tail);
            std::copy(tail, tail + valid, out + k);
            auto m = hn::FirstN(df, valid);
            lo = hn::Min(lo, hn::IfThenElse(m, x, lo));
            hi = hn::Max(hi, hn::IfThenElse(m, x, hi));
        }
    }
    *range = glm::vec2(hn::GetLane(hn::MinOfLanes(df, lo)), hn::GetLane(hn::MaxOfLanes(df, hi)));
}

void SampleRunKernel(const VoxelView &view, const SampleRun &run, float *x, glm::vec2 *range) {
    switch (view.type) {
        case VoxelType::U8:
            return SampleRunTyped<uint8_t>(view, run, x, range);
        case VoxelType::U16:
            return SampleRunTyped<uint16_t>(view, run, x, range);
        case VoxelType::F32:
            return SampleRunTyped<float>(view, run, x, range);
    }
}

const char *TargetName() {
    return hwy::TargetName(HWY_TARGET);
}

}  // namespace HWY_NAMESPACE
}  // namespace fluoray
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace fluoray {

HWY_EXPORT(SampleRunKernel);
HWY_EXPORT(TargetName);

glm::vec2 SampleRunSimd(const VoxelView &view, const SampleRun &run, float *x) {
    glm::vec2 range;
    HWY_DYNAMIC_DISPATCH(SampleRunKernel)(view, run, x, &range);
    return range;
}

const char *SimdTargetName() {
    return HWY_DYNAMIC_DISPATCH(TargetName)();
}

bool SimdSampleSupports(const VoxelView &view) {
    return view.size.x >= 2 && view.size.y >= 2 && view.size.z >= 2 && view.bytes >= 4 &&
           view.bytes <= size_t(std::numeric_limits<int32_t>::max());
}

namespace {
template <typename T>
glm::vec2 SampleRunScalarTyped(const VoxelView &view, const SampleRun &run, float *out) {
    Volume shape;  // VoxelGrid reads only data and size
    VoxelGrid<T> g(shape);
    g.data = static_cast<const T *>(view.data);
    g.nx = view.size.x, g.ny = view.size.y, g.nz = view.size.z;
    g.strideY = size_t(g.nx), g.strideZ = size_t(g.nx) * size_t(g.ny);
    glm::vec2 range(std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity());
    for (int k = 0; k < run.count; ++k) {
        float t = run.t0 + (float(run.j0 + k) + 0.5f) * run.dt;
        glm::vec3 p = run.oIndex + t * run.dIndex;
        float x = Sample(g, p, view.interpolation) * view.normScale + view.normBias;
        out[k] = x;
        range.x = std::min(range.x, x), range.y = std::max(range.y, x);
    }
    return range;
}
}  // namespace

glm::vec2 SampleRunScalar(const VoxelView &view, const SampleRun &run, float *x) {
    switch (view.type) {
        case VoxelType::U8:
            return SampleRunScalarTyped<uint8_t>(view, run, x);
        case VoxelType::U16:
            return SampleRunScalarTyped<uint16_t>(view, run, x);
        case VoxelType::F32:
            return SampleRunScalarTyped<float>(view, run, x);
    }
    return glm::vec2(0.0f);
}

}  // namespace fluoray
#endif  // HWY_ONCE
