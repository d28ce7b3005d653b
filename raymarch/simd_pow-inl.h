// PowF of core/pow.h on a vector of floats, operation for operation (the same float
// arithmetic in the same order, no fused multiply-add), so every lane equals the scalar
// function bit for bit (tests/raymarch/packet_march_test.cpp checks it). Include
// from Highway per-target code (after hwy/highway.h, inside HWY_BEFORE_NAMESPACE).

// Per-target include guard, Highway's pattern: toggled once per target.
#if defined(FLUORAY_RAYMARCH_SIMD_POW_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef FLUORAY_RAYMARCH_SIMD_POW_INL_H_
#undef FLUORAY_RAYMARCH_SIMD_POW_INL_H_
#else
#define FLUORAY_RAYMARCH_SIMD_POW_INL_H_
#endif

#include <hwy/highway.h>

#include <limits>

#include "core/pow.h"

HWY_BEFORE_NAMESPACE();
namespace fluoray {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Exp2Clamped(y) per lane.
template <class DF>
HWY_INLINE hn::Vec<DF> Exp2ClampedVec(DF df, hn::Vec<DF> y) {
    using VF = hn::Vec<DF>;
    const hn::RebindToSigned<DF> di;
    const VF one = hn::Set(df, 1.0f);
    const VF magic = hn::Set(df, 12582912.0f);
    const VF t = hn::Add(y, magic);
    const VF n = hn::Sub(t, magic);
    const VF z = hn::Mul(hn::Sub(y, n), hn::Set(df, 0.693147180560f));
    VF q = hn::Set(df, 1.0f / 5040.0f);
    q = hn::Add(hn::Mul(q, z), hn::Set(df, 1.0f / 720.0f));
    q = hn::Add(hn::Mul(q, z), hn::Set(df, 1.0f / 120.0f));
    q = hn::Add(hn::Mul(q, z), hn::Set(df, 1.0f / 24.0f));
    q = hn::Add(hn::Mul(q, z), hn::Set(df, 1.0f / 6.0f));
    q = hn::Add(hn::Mul(q, z), hn::Set(df, 0.5f));
    q = hn::Add(hn::Mul(q, z), one);
    q = hn::Add(hn::Mul(q, z), one);
    const auto ni = hn::ConvertTo(di, n);
    const auto n1 = hn::ShiftRight<1>(ni), n2 = hn::Sub(ni, n1);
    const auto bias = hn::Set(di, 127);
    const VF scale1 = hn::BitCast(df, hn::ShiftLeft<23>(hn::Add(n1, bias)));
    const VF scale2 = hn::BitCast(df, hn::ShiftLeft<23>(hn::Add(n2, bias)));
    return hn::Mul(hn::Mul(q, scale1), scale2);
}

// ExpF(x) per lane.
template <class DF>
HWY_INLINE hn::Vec<DF> ExpVec(DF df, hn::Vec<DF> x) {
    const auto y = hn::Mul(x, hn::Set(df, 1.44269504089f));
    return Exp2ClampedVec(df, hn::Min(hn::Max(y, hn::Set(df, -160.0f)), hn::Set(df, 160.0f)));
}

// PowPositive(x, e) per lane.
template <class DF>
HWY_INLINE hn::Vec<DF> PowPositiveVec(DF df, hn::Vec<DF> x, float e) {
    using VF = hn::Vec<DF>;
    const hn::RebindToSigned<DF> di;
    const hn::RebindToUnsigned<DF> du;
    const VF one = hn::Set(df, 1.0f);
    // Exponent and mantissa in [√½, √2].
    const auto tiny = hn::Lt(x, hn::Set(df, std::numeric_limits<float>::min()));
    const VF xs = hn::Mul(x, hn::IfThenElse(tiny, hn::Set(df, 16777216.0f), one));
    const auto bits = hn::BitCast(du, xs);
    auto k =
        hn::Sub(hn::BitCast(di, hn::ShiftRight<23>(bits)),
                hn::IfThenElse(hn::RebindMask(di, tiny), hn::Set(di, 127 + 24), hn::Set(di, 127)));
    VF m =
        hn::BitCast(df, hn::Or(hn::And(bits, hn::Set(du, 0x007fffffu)), hn::Set(du, 0x3f800000u)));
    const auto high = hn::Gt(m, hn::Set(df, 1.41421356f));
    m = hn::Mul(m, hn::IfThenElse(high, hn::Set(df, 0.5f), one));
    k = hn::Add(k, hn::IfThenElseZero(hn::RebindMask(di, high), hn::Set(di, 1)));
    // ln(1 + f).
    const VF f = hn::Sub(m, one), f2 = hn::Mul(f, f);
    VF p = hn::Set(df, 7.0376836292e-2f);
    p = hn::Add(hn::Mul(p, f), hn::Set(df, -1.1514610310e-1f));
    p = hn::Add(hn::Mul(p, f), hn::Set(df, 1.1676998740e-1f));
    p = hn::Add(hn::Mul(p, f), hn::Set(df, -1.2420140846e-1f));
    p = hn::Add(hn::Mul(p, f), hn::Set(df, 1.4249322787e-1f));
    p = hn::Add(hn::Mul(p, f), hn::Set(df, -1.6668057665e-1f));
    p = hn::Add(hn::Mul(p, f), hn::Set(df, 2.0000714765e-1f));
    p = hn::Add(hn::Mul(p, f), hn::Set(df, -2.4999993993e-1f));
    p = hn::Add(hn::Mul(p, f), hn::Set(df, 3.3333331174e-1f));
    const VF lnm = hn::Add(f, hn::Sub(hn::Mul(hn::Mul(f, f2), p), hn::Mul(hn::Set(df, 0.5f), f2)));
    VF y = hn::Mul(hn::Set(df, e),
                   hn::Add(hn::ConvertTo(df, k), hn::Mul(lnm, hn::Set(df, 1.44269504089f))));
    y = hn::Min(hn::Max(y, hn::Set(df, -160.0f)), hn::Set(df, 160.0f));
    VF r = Exp2ClampedVec(df, y);
    // The special values.
    const VF special = hn::IfThenElse(hn::Eq(x, hn::Zero(df)), hn::Zero(df),
                                      hn::Set(df, std::numeric_limits<float>::quiet_NaN()));
    const VF inf = hn::Set(df, std::numeric_limits<float>::infinity());
    r = hn::IfThenElse(hn::Eq(x, inf), x, r);
    return hn::IfThenElse(hn::Gt(x, hn::Zero(df)), r, special);
}

// PowF of core/pow.h per lane (e is the same for every lane).
template <class DF>
HWY_INLINE hn::Vec<DF> PowVec(DF df, hn::Vec<DF> x, float e) {
    if (e == 1.0f) return x;
    if (!(e > 0.0f)) {
        // Not used by the transfer function (its exponents are positive); kept exact.
        HWY_ALIGN float lanes[hn::MaxLanes(df)];
        hn::Store(x, df, lanes);
        for (size_t i = 0; i < hn::Lanes(df); ++i) lanes[i] = PowF(lanes[i], e);
        return hn::Load(df, lanes);
    }
    return PowPositiveVec(df, x, e);
}

}  // namespace HWY_NAMESPACE
}  // namespace fluoray
HWY_AFTER_NAMESPACE();

#endif  // FLUORAY_RAYMARCH_SIMD_POW_INL_H_
