// Highway kernels of simd_sample.h, compiled once per target by foreach_target and
// picked at run time by HWY_DYNAMIC_DISPATCH; the scalar version is at the bottom.
//
// One vector holds consecutive samples of one ray (16 on AVX-512). Gathers fetch the
// voxels: for u16 and u8 one 32-bit gather at a byte offset brings a voxel and its +x
// neighbour together, so trilinear costs 4 gathers, not 8.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raymarch/simd_sample.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cstdint>
#include <limits>

#include "raymarch/simd_sample.h"

HWY_BEFORE_NAMESPACE();
namespace fluoray {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using DU = hn::RebindToUnsigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;

// GLSL mix with the reference's rounding: a·(1 − t) + b·t.
HWY_INLINE VF Mix(VF a, VF b, VF t) {
    const DF df;
    return hn::Add(hn::Mul(a, hn::Sub(hn::Set(df, 1.0f), t)), hn::Mul(b, t));
}

// The voxel at element index idx and its +x neighbour, as floats. The 32-bit loads read
// at byte offsets; for u8 the offset is held back from the end of the data and the word
// shifted, so no load reaches past the last voxel.
template <typename T>
struct Fetch;

template <>
struct Fetch<uint16_t> {
    const int32_t *base;
    int32_t lastWord;  // last byte offset a 32-bit load may start at
    HWY_INLINE void Pair(VI idx, VF *a, VF *b) const {
        // Linear: idx ≤ n − 2 on the row, so the word at 2·idx holds idx and idx + 1.
        const DF df;
        const DI di;
        const DU du;
        VI w = hn::GatherOffset(di, base, hn::ShiftLeft<1>(idx));
        *a = hn::ConvertTo(df, hn::And(w, hn::Set(di, 0xFFFF)));
        *b = hn::ConvertTo(df, hn::BitCast(di, hn::ShiftRight<16>(hn::BitCast(du, w))));
    }
    HWY_INLINE VF One(VI idx) const {
        const DF df;
        const DI di;
        const DU du;
        VI off = hn::ShiftLeft<1>(idx);
        VI safe = hn::Min(off, hn::Set(di, lastWord));
        VI w = hn::GatherOffset(di, base, safe);
        hn::Vec<DU> sh = hn::BitCast(du, hn::ShiftLeft<3>(hn::Sub(off, safe)));
        hn::Vec<DU> v = hn::And(hn::BitCast(du, w) >> sh, hn::Set(du, 0xFFFFu));
        return hn::ConvertTo(df, hn::BitCast(di, v));
    }
};

template <>
struct Fetch<uint8_t> {
    const int32_t *base;
    int32_t lastWord;
    HWY_INLINE hn::Vec<DU> Word(VI off) const {
        const DI di;
        const DU du;
        VI safe = hn::Min(off, hn::Set(di, lastWord));
        VI w = hn::GatherOffset(di, base, safe);
        return hn::BitCast(du, w) >> hn::BitCast(du, hn::ShiftLeft<3>(hn::Sub(off, safe)));
    }
    HWY_INLINE void Pair(VI idx, VF *a, VF *b) const {
        const DF df;
        const DI di;
        const DU du;
        hn::Vec<DU> w = Word(idx);
        *a = hn::ConvertTo(df, hn::BitCast(di, hn::And(w, hn::Set(du, 0xFFu))));
        *b = hn::ConvertTo(df, hn::BitCast(di, hn::And(hn::ShiftRight<8>(w), hn::Set(du, 0xFFu))));
    }
    HWY_INLINE VF One(VI idx) const {
        const DF df;
        const DI di;
        const DU du;
        return hn::ConvertTo(df, hn::BitCast(di, hn::And(Word(idx), hn::Set(du, 0xFFu))));
    }
};

template <>
struct Fetch<float> {
    const float *base;
    int32_t lastWord;  // unused: element gathers never pass the end
    HWY_INLINE void Pair(VI idx, VF *a, VF *b) const {
        const DF df;
        const DI di;
        *a = hn::GatherIndex(df, base, idx);
        *b = hn::GatherIndex(df, base, hn::Add(idx, hn::Set(di, 1)));
    }
    HWY_INLINE VF One(VI idx) const { return hn::GatherIndex(DF(), base, idx); }
};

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
    const VF zero = hn::Zero(df);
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
        VF raw;
        if (view.interpolation == Interpolation::Linear) {
            // 2. ClampAxis: clamp to [0, n − 1], floor, keep the base voxel ≤ n − 2.
            px = hn::Min(hn::Max(px, zero), hiX);
            py = hn::Min(hn::Max(py, zero), hiY);
            pz = hn::Min(hn::Max(pz, zero), hiZ);
            VI ix = hn::Min(hn::ConvertTo(di, px), hn::Set(di, n.x - 2));
            VI iy = hn::Min(hn::ConvertTo(di, py), hn::Set(di, n.y - 2));
            VI iz = hn::Min(hn::ConvertTo(di, pz), hn::Set(di, n.z - 2));
            VF wx = hn::Sub(px, hn::ConvertTo(df, ix)), wy = hn::Sub(py, hn::ConvertTo(df, iy)),
               wz = hn::Sub(pz, hn::ConvertTo(df, iz));
            // 3. Four rows of two voxels, then the reference's lerp order.
            VI i00 = hn::Add(ix, hn::Add(hn::Mul(iy, strideY), hn::Mul(iz, strideZ)));
            VI i10 = hn::Add(i00, strideY), i01 = hn::Add(i00, strideZ),
               i11 = hn::Add(i10, strideZ);
            VF a, b;
            fetch.Pair(i00, &a, &b);
            VF c00 = Mix(a, b, wx);
            fetch.Pair(i10, &a, &b);
            VF c10 = Mix(a, b, wx);
            fetch.Pair(i01, &a, &b);
            VF c01 = Mix(a, b, wx);
            fetch.Pair(i11, &a, &b);
            VF c11 = Mix(a, b, wx);
            raw = Mix(Mix(c00, c10, wy), Mix(c01, c11, wy), wz);
        } else {
            // Nearest: floor(p + ½), then clamp the integer.
            VI ix = hn::ConvertTo(di, hn::Floor(hn::Add(px, half)));
            VI iy = hn::ConvertTo(di, hn::Floor(hn::Add(py, half)));
            VI iz = hn::ConvertTo(di, hn::Floor(hn::Add(pz, half)));
            ix = hn::Min(hn::Max(ix, hn::Zero(di)), hn::Set(di, n.x - 1));
            iy = hn::Min(hn::Max(iy, hn::Zero(di)), hn::Set(di, n.y - 1));
            iz = hn::Min(hn::Max(iz, hn::Zero(di)), hn::Set(di, n.z - 1));
            raw = fetch.One(hn::Add(ix, hn::Add(hn::Mul(iy, strideY), hn::Mul(iz, strideZ))));
        }
        VF x = hn::Add(hn::Mul(raw, scale), bias);
        // 4. Store, and fold the valid lanes into the run's range.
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
