// Voxel loads for the Highway kernels of the packet marcher (raymarch/packet_march.cpp):
// Fetch<T> brings a voxel and its +x neighbour as floats with one 32-bit gather per lane
// (u8, u16) or two (float), and Mix is GLSL mix with the reference's rounding. Include
// from Highway per-target code.
//
// Lanes whose index is in the volume never read outside the data: for u8 and u16 the byte
// offset of a 32-bit load is held back from the end of the data and the word shifted.
//
// Volumes past the 32-bit offsets (over 4 GiB of u8 or u16, over 2^32 floats) are read
// through 64-bit byte offsets (Fetch::wide, WideWords): the same voxels, the same floats,
// so the same samples; only the addressing differs.

// Per-target include guard, Highway's pattern: toggled once per target.
#if defined(FLUORAY_RAYMARCH_VOXEL_FETCH_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef FLUORAY_RAYMARCH_VOXEL_FETCH_INL_H_
#undef FLUORAY_RAYMARCH_VOXEL_FETCH_INL_H_
#else
#define FLUORAY_RAYMARCH_VOXEL_FETCH_INL_H_
#endif

#include <hwy/highway.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include <glm/glm.hpp>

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

// Element indices and byte offsets are computed in 32-bit lanes modulo 2^32 and read as
// unsigned: Unsigned32 flips their top bit so that a gather, which sign-extends its
// 32-bit indices, adds them to a base 2^31 units past the data's start (BiasedBase). One
// gather per lane thus reaches every voxel of a volume of up to 4 GiB (u8, u16) or 2^32
// voxels (float); SimdSampleSupports (simd_sample.h) states the limit.
HWY_INLINE VI Unsigned32(VI v) {
    return hn::Xor(v, hn::Set(DI(), int32_t(0x80000000u)));
}

// data + 2^31 units of `unit` bytes (the gather's scale: 1 for GatherOffset, the lane's
// size for GatherIndex), as an address: the gathers never read it, only data and beyond.
template <typename P>
HWY_INLINE const P *BiasedBase(const void *data, uintptr_t unit) {
    return reinterpret_cast<const P *>(reinterpret_cast<uintptr_t>(data) +
                                       (uintptr_t(1) << 31) * unit);
}

// The 64-bit addressing of a volume past the 32-bit offsets. A voxel's row (iz·ny + iy,
// under 2^32: SimdSampleSupports) times nx, plus ix, is its element index, formed exactly
// in 64-bit lanes by MulEven (even 32-bit lanes and, shifted down, odd ones); each lane
// then loads the 8 bytes at its byte offset, held back from the end of the data and
// shifted like the 32-bit loads.
struct WideAddress {
    const uint8_t *data = nullptr;
    uint64_t lastLoad = 0;  // last byte offset an 8-byte load may start at (bytes − 8)
    uint32_t nx = 0, ny = 0;
    int32_t stepY = 0, stepZ = 0;  // rows to the +y and +z neighbours (0 on an axis of one)
    bool on = false;
};

// The 32-bit words at the byte offsets of elements row·nx + ix (elements of 2^kUnitShift
// bytes): *lo the 4 bytes at the offset, *hi the 4 after them (read only by float
// pairs; past the end of the data they are the bytes before it, never used).
#if HWY_TARGET == HWY_SCALAR
template <int kUnitShift>
HWY_INLINE void WideWords(const WideAddress &w, VI row, VI ix, VI *lo, VI *hi) {
    const DI di;
    const uint64_t e = uint64_t(uint32_t(hn::GetLane(row))) * w.nx + uint32_t(hn::GetLane(ix));
    const uint64_t off = e << kUnitShift, safe = std::min(off, w.lastLoad);
    uint64_t word;
    std::memcpy(&word, w.data + safe, 8);
    word >>= 8 * (off - safe);
    *lo = hn::Set(di, int32_t(uint32_t(word)));
    *hi = hn::Set(di, int32_t(uint32_t(word >> 32)));
}
#else
template <int kUnitShift>
HWY_INLINE void WideWords(const WideAddress &w, VI row, VI ix, VI *lo, VI *hi) {
    const DU du;
    const hn::RepartitionToWide<DU> dw;
    const hn::RebindToSigned<decltype(dw)> dwi;
    const auto low32 = hn::Set(dw, 0xFFFFFFFFull);
    const hn::Vec<DU> r = hn::BitCast(du, row), x = hn::BitCast(du, ix);
    const hn::Vec<DU> nx = hn::Set(du, w.nx);
    const auto last = hn::Set(dw, w.lastLoad);
    // Element indices of the even lanes and of the odd ones.
    const auto even = hn::Add(hn::MulEven(r, nx), hn::And(hn::BitCast(dw, x), low32));
    const auto odd =
        hn::Add(hn::MulEven(hn::BitCast(du, hn::ShiftRight<32>(hn::BitCast(dw, r))), nx),
                hn::ShiftRight<32>(hn::BitCast(dw, x)));
    auto load = [&](decltype(even) e) {
        const auto off = hn::ShiftLeft<kUnitShift>(e);
        const auto safe = hn::Min(off, last);
        const auto word =
            hn::BitCast(dw, hn::GatherOffset(dwi, reinterpret_cast<const int64_t *>(w.data),
                                             hn::BitCast(dwi, safe)));
        return hn::Shr(word, hn::ShiftLeft<3>(hn::Sub(off, safe)));
    };
    const auto we = load(even), wo = load(odd);
    // Back into 32-bit lanes in order: lane 2k from the even word k, 2k + 1 from the odd.
    *lo = hn::BitCast(DI(), hn::Or(hn::And(we, low32), hn::ShiftLeft<32>(wo)));
    *hi = hn::BitCast(DI(), hn::Or(hn::ShiftRight<32>(we), hn::AndNot(low32, wo)));
}
#endif

// The voxel at element index idx and its +x neighbour, as floats. The 32-bit loads read
// at byte offsets; for u8 and u16 the offset is held back from the end of the data and
// the word shifted, so no load reaches past the last voxel. On a volume one voxel wide
// (sameX) the +x neighbour is the voxel itself, as the reference's clamp has it.
template <typename T>
struct Fetch;

template <>
struct Fetch<uint16_t> {
    const int32_t *base;  // BiasedBase: 2^31 bytes past the data
    int32_t lastWord;     // last byte offset a 32-bit load may start at, Unsigned32
    bool sameX;
    WideAddress wide;
    // The voxel of element row·nx + ix and its +x neighbour through 64-bit offsets.
    HWY_INLINE VF WideOne(VI row, VI ix) const {
        const DF df;
        const DI di;
        VI lo, hi;
        WideWords<1>(wide, row, ix, &lo, &hi);
        return hn::ConvertTo(df, hn::And(lo, hn::Set(di, 0xFFFF)));
    }
    HWY_INLINE void WidePair(VI row, VI ix, VF *a, VF *b) const {
        if (sameX) {
            *a = *b = WideOne(row, ix);
            return;
        }
        const DF df;
        const DI di;
        const DU du;
        VI lo, hi;
        WideWords<1>(wide, row, ix, &lo, &hi);
        *a = hn::ConvertTo(df, hn::And(lo, hn::Set(di, 0xFFFF)));
        *b = hn::ConvertTo(df, hn::BitCast(di, hn::ShiftRight<16>(hn::BitCast(du, lo))));
    }
    HWY_INLINE VF One(VI idx) const {
        const DF df;
        const DI di;
        const DU du;
        VI off = Unsigned32(hn::ShiftLeft<1>(idx));
        VI safe = hn::Min(off, hn::Set(di, lastWord));
        VI w = hn::GatherOffset(di, base, safe);
        hn::Vec<DU> sh = hn::BitCast(du, hn::ShiftLeft<3>(hn::Sub(off, safe)));
        hn::Vec<DU> v = hn::And(hn::BitCast(du, w) >> sh, hn::Set(du, 0xFFFFu));
        return hn::ConvertTo(df, hn::BitCast(di, v));
    }
    HWY_INLINE void Pair(VI idx, VF *a, VF *b) const {
        if (sameX) {
            *a = *b = One(idx);
            return;
        }
        // Linear: idx ≤ n − 2 on the row, so the word at 2·idx holds idx and idx + 1.
        const DF df;
        const DI di;
        const DU du;
        VI w = hn::GatherOffset(di, base, Unsigned32(hn::ShiftLeft<1>(idx)));
        *a = hn::ConvertTo(df, hn::And(w, hn::Set(di, 0xFFFF)));
        *b = hn::ConvertTo(df, hn::BitCast(di, hn::ShiftRight<16>(hn::BitCast(du, w))));
    }
};

template <>
struct Fetch<uint8_t> {
    const int32_t *base;
    int32_t lastWord;
    bool sameX;
    WideAddress wide;
    HWY_INLINE VF WideOne(VI row, VI ix) const {
        const DF df;
        const DI di;
        VI lo, hi;
        WideWords<0>(wide, row, ix, &lo, &hi);
        return hn::ConvertTo(df, hn::And(lo, hn::Set(di, 0xFF)));
    }
    HWY_INLINE void WidePair(VI row, VI ix, VF *a, VF *b) const {
        if (sameX) {
            *a = *b = WideOne(row, ix);
            return;
        }
        const DF df;
        const DI di;
        VI lo, hi;
        WideWords<0>(wide, row, ix, &lo, &hi);
        *a = hn::ConvertTo(df, hn::And(lo, hn::Set(di, 0xFF)));
        *b = hn::ConvertTo(df, hn::And(hn::ShiftRight<8>(lo), hn::Set(di, 0xFF)));
    }
    HWY_INLINE hn::Vec<DU> Word(VI idx) const {
        const DI di;
        const DU du;
        VI off = Unsigned32(idx);
        VI safe = hn::Min(off, hn::Set(di, lastWord));
        VI w = hn::GatherOffset(di, base, safe);
        return hn::BitCast(du, w) >> hn::BitCast(du, hn::ShiftLeft<3>(hn::Sub(off, safe)));
    }
    HWY_INLINE VF One(VI idx) const {
        const DF df;
        const DI di;
        const DU du;
        return hn::ConvertTo(df, hn::BitCast(di, hn::And(Word(idx), hn::Set(du, 0xFFu))));
    }
    HWY_INLINE void Pair(VI idx, VF *a, VF *b) const {
        if (sameX) {
            *a = *b = One(idx);
            return;
        }
        const DF df;
        const DI di;
        const DU du;
        hn::Vec<DU> w = Word(idx);
        *a = hn::ConvertTo(df, hn::BitCast(di, hn::And(w, hn::Set(du, 0xFFu))));
        *b = hn::ConvertTo(df, hn::BitCast(di, hn::And(hn::ShiftRight<8>(w), hn::Set(du, 0xFFu))));
    }
};

template <>
struct Fetch<float> {
    const float *base;  // BiasedBase: 2^31 floats past the data
    int32_t lastWord;   // unused: element gathers never pass the end
    bool sameX;
    WideAddress wide;
    HWY_INLINE VF WideOne(VI row, VI ix) const {
        VI lo, hi;
        WideWords<2>(wide, row, ix, &lo, &hi);
        return hn::BitCast(DF(), lo);
    }
    HWY_INLINE void WidePair(VI row, VI ix, VF *a, VF *b) const {
        VI lo, hi;
        WideWords<2>(wide, row, ix, &lo, &hi);
        *a = hn::BitCast(DF(), lo);
        *b = sameX ? *a : hn::BitCast(DF(), hi);  // (idx + 1 ≤ the row's last: in the data)
    }
    HWY_INLINE VF One(VI idx) const { return hn::GatherIndex(DF(), base, Unsigned32(idx)); }
    HWY_INLINE void Pair(VI idx, VF *a, VF *b) const {
        const DI di;
        *a = One(idx);
        *b = sameX ? *a : One(hn::Add(idx, hn::Set(di, 1)));
    }
};

// The Fetch of a volume's voxels (data, size in voxels, bytes in all); `wide`: through
// 64-bit offsets (UseWideOffsets, simd_sample.h).
template <typename T>
HWY_INLINE Fetch<T> MakeFetch(const void *data, glm::ivec3 size, size_t bytes, bool wide) {
    using P = std::remove_const_t<std::remove_pointer_t<decltype(Fetch<T>::base)>>;
    const uint32_t last = bytes >= 4 ? uint32_t(bytes - 4) : 0u;
    const uintptr_t unit = std::is_same_v<T, float> ? sizeof(float) : 1;  // index or offset
    Fetch<T> f{BiasedBase<P>(data, unit), int32_t(last ^ 0x80000000u), size.x == 1, {}};
    if (wide) {
        f.wide.data = static_cast<const uint8_t *>(data);
        f.wide.lastLoad = bytes - 8;
        f.wide.nx = uint32_t(size.x), f.wide.ny = uint32_t(size.y);
        f.wide.stepY = size.y > 1 ? 1 : 0, f.wide.stepZ = size.z > 1 ? size.y : 0;
        f.wide.on = true;
    }
    return f;
}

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
HWY_NOINLINE VF SampleLinearWide(const Fetch<T> &fetch, VF wx, VF wy, VF wz, VI ix, VI iy, VI iz) {
    const DI di;
    const VI r00 = hn::Add(hn::Mul(iz, hn::Set(di, int32_t(fetch.wide.ny))), iy);  // (mod 2^32)
    const VI r10 = hn::Add(r00, hn::Set(di, fetch.wide.stepY));
    const VI stepZ = hn::Set(di, fetch.wide.stepZ);
    VF a, b;
    fetch.WidePair(r00, ix, &a, &b);
    VF c00 = Mix(a, b, wx);
    fetch.WidePair(r10, ix, &a, &b);
    VF c10 = Mix(a, b, wx);
    fetch.WidePair(hn::Add(r00, stepZ), ix, &a, &b);
    VF c01 = Mix(a, b, wx);
    fetch.WidePair(hn::Add(r10, stepZ), ix, &a, &b);
    VF c11 = Mix(a, b, wx);
    return Mix(Mix(c00, c10, wy), Mix(c01, c11, wy), wz);
}

template <typename T>
HWY_INLINE VF SampleLinearVec(const Fetch<T> &fetch, VF px, VF py, VF pz, VI ix, VI iy, VI iz,
                              VI strideY, VI strideZ) {
    const DF df;
    VF wx = hn::Sub(px, hn::ConvertTo(df, ix)), wy = hn::Sub(py, hn::ConvertTo(df, iy)),
       wz = hn::Sub(pz, hn::ConvertTo(df, iz));
    if (HWY_UNLIKELY(fetch.wide.on)) return SampleLinearWide(fetch, wx, wy, wz, ix, iy, iz);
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
    if (HWY_UNLIKELY(fetch.wide.on))
        return fetch.WideOne(hn::Add(hn::Mul(iz, hn::Set(di, int32_t(fetch.wide.ny))), iy), ix);
    return fetch.One(hn::Add(ix, hn::Add(hn::Mul(iy, strideY), hn::Mul(iz, strideZ))));
}

}  // namespace HWY_NAMESPACE
}  // namespace fluoray
HWY_AFTER_NAMESPACE();

#endif  // FLUORAY_RAYMARCH_VOXEL_FETCH_INL_H_
