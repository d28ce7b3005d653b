// Voxel loads for the Highway kernels (raymarch/simd_sample.cpp, raymarch/packet_march.cpp):
// Fetch<T> brings a voxel and its +x neighbour as floats with one 32-bit gather per lane
// (u8, u16) or two (float), and Mix is GLSL mix with the reference's rounding. Include
// from Highway per-target code.
//
// Lanes whose index is in the volume never read outside the data: for u8 and u16 the byte
// offset of a 32-bit load is held back from the end of the data and the word shifted.

// Per-target include guard, Highway's pattern: toggled once per target.
#if defined(FLUORAY_RAYMARCH_VOXEL_FETCH_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef FLUORAY_RAYMARCH_VOXEL_FETCH_INL_H_
#undef FLUORAY_RAYMARCH_VOXEL_FETCH_INL_H_
#else
#define FLUORAY_RAYMARCH_VOXEL_FETCH_INL_H_
#endif

#include <hwy/highway.h>

#include <cstdint>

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

// ClampAxis of raymarch/sampler.h per lane: p clamped to [0, n − 1] (*pc) and its base
// voxel, at most n − 2 (*i; every axis has n ≥ 2 here). The base voxel also names the
// sample's macrocell (raymarch/empty_space.h).
HWY_INLINE void ClampAxisVec(VF p, VF hi, VI iMax, VF *pc, VI *i) {
    const DF df;
    const DI di;
    *pc = hn::Min(hn::Max(p, hn::Zero(df)), hi);
    *i = hn::Min(hn::ConvertTo(di, *pc), iMax);
}

// SampleLinear of raymarch/sampler.h per lane, from the clamped position and base voxels
// of ClampAxisVec: four rows of two voxels, then the reference's lerp order.
template <typename T>
HWY_INLINE VF SampleLinearVec(const Fetch<T> &fetch, VF px, VF py, VF pz, VI ix, VI iy, VI iz,
                              VI strideY, VI strideZ) {
    const DF df;
    VF wx = hn::Sub(px, hn::ConvertTo(df, ix)), wy = hn::Sub(py, hn::ConvertTo(df, iy)),
       wz = hn::Sub(pz, hn::ConvertTo(df, iz));
    VI i00 = hn::Add(ix, hn::Add(hn::Mul(iy, strideY), hn::Mul(iz, strideZ)));
    VI i10 = hn::Add(i00, strideY), i01 = hn::Add(i00, strideZ), i11 = hn::Add(i10, strideZ);
    VF a, b;
    fetch.Pair(i00, &a, &b);
    VF c00 = Mix(a, b, wx);
    fetch.Pair(i10, &a, &b);
    VF c10 = Mix(a, b, wx);
    fetch.Pair(i01, &a, &b);
    VF c01 = Mix(a, b, wx);
    fetch.Pair(i11, &a, &b);
    VF c11 = Mix(a, b, wx);
    return Mix(Mix(c00, c10, wy), Mix(c01, c11, wy), wz);
}

// SampleNearest of raymarch/sampler.h per lane: floor(p + ½), then clamp the integer.
template <typename T>
HWY_INLINE VF SampleNearestVec(const Fetch<T> &fetch, VF px, VF py, VF pz, VI nMax1X, VI nMax1Y,
                               VI nMax1Z, VI strideY, VI strideZ) {
    const DF df;
    const DI di;
    const VF half = hn::Set(df, 0.5f);
    VI ix = hn::ConvertTo(di, hn::Floor(hn::Add(px, half)));
    VI iy = hn::ConvertTo(di, hn::Floor(hn::Add(py, half)));
    VI iz = hn::ConvertTo(di, hn::Floor(hn::Add(pz, half)));
    ix = hn::Min(hn::Max(ix, hn::Zero(di)), nMax1X);
    iy = hn::Min(hn::Max(iy, hn::Zero(di)), nMax1Y);
    iz = hn::Min(hn::Max(iz, hn::Zero(di)), nMax1Z);
    return fetch.One(hn::Add(ix, hn::Add(hn::Mul(iy, strideY), hn::Mul(iz, strideZ))));
}

}  // namespace HWY_NAMESPACE
}  // namespace fluoray
HWY_AFTER_NAMESPACE();

#endif  // FLUORAY_RAYMARCH_VOXEL_FETCH_INL_H_
