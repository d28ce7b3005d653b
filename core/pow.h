// x^e for the transfer function's curves (spec section 1 steps 5–6): the reference
// marcher, the fast marchers and the MIP cell bounds call this one function, and
// raymarch/simd_pow-inl.h repeats its float operations lane by lane, so all of them agree
// bit for bit. It is a GPU's pow: exp2(e·log2 x) in float, as GLSL evaluates it.
//
// Method, for e > 0 and x > 0 finite: x = 2^k·m with m in [√½, √2]; ln m = ln(1 + f),
// f = m − 1 (exact), by Cephes' degree-9 polynomial (logf); y = e·(k + ln m/ln 2);
// 2^y = 2^n·e^(r·ln 2), n = round(y), r ∈ [−½, ½], by the Taylor series of degree 7
// (truncation ≤ 6e-9 relative). Error: a few ulps from the polynomials plus the
// rounding of y, so relative error ≤ (|y| + 4)·2^-23·ln 2 — 1e-6 for results down to
// 1e-6, far below an 8-bit or even a 16-bit output step. Because of that rounding it is
// not exactly monotone: callers that skip work by comparing values must leave a margin
// (kPowMonotoneMargin). x = 0 gives 0, x = +∞ gives +∞, x < 0 or NaN give NaN (as
// std::pow for non-integer exponents); results past the float range saturate to +∞ or 0.
// e = 1 returns x itself; e ≤ 0 falls back to std::pow. Branch-free (selects between
// computed values only).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace fluoray {

// For v ≤ w·(1 − kPowMonotoneMargin) (v, w ≥ 0), PowF(v, e) ≤ PowF(w, e) for every e in
// (0, 100]: the relative gap e·margin of the exact powers exceeds twice the error bound.
constexpr float kPowMonotoneMargin = 1e-4f;

// x = 2^k·m with m in [√½, √2], for x > 0 finite (a denormal x is scaled by 2^24 into
// the normal range first); for other x, k and m mean nothing and callers select their
// special values. Branch-free (selects between computed values only), so loops over it
// vectorise. Also the first step of the tone map's double-precision GammaPow.
inline float SplitMantissa(float x, int32_t *k) {
    const bool tiny = x < std::numeric_limits<float>::min();
    const uint32_t bits = std::bit_cast<uint32_t>(x * (tiny ? 16777216.0f : 1.0f));
    const int32_t e = int32_t(bits >> 23) - (tiny ? 127 + 24 : 127);
    const float m = std::bit_cast<float>((bits & 0x007fffffu) | 0x3f800000u);  // [1, 2)
    const bool high = m > 1.41421356f;
    *k = e + (high ? 1 : 0);
    return m * (high ? 0.5f : 1.0f);  // exact
}

// 2^y for y already clamped to [−160, 160] (past float's range either way): PowPositive's
// second half.
inline float Exp2Clamped(float y) {
    // 2^y = 2^n·e^(r ln 2), n = round(y) by the 1.5·2^23 trick.
    constexpr float kMagic = 12582912.0f;
    const float t = y + kMagic;
    const float n = t - kMagic;
    const float z = (y - n) * 0.693147180560f;
    float q = 1.0f / 5040.0f;
    q = q * z + 1.0f / 720.0f;
    q = q * z + 1.0f / 120.0f;
    q = q * z + 1.0f / 24.0f;
    q = q * z + 1.0f / 6.0f;
    q = q * z + 0.5f;
    q = q * z + 1.0f;
    q = q * z + 1.0f;
    const int32_t ni = int32_t(n);
    // 2^n in two factors so that n ∈ [−160, 160] stays a normal float in each.
    const int32_t n1 = ni >> 1, n2 = ni - n1;
    const float scale1 = std::bit_cast<float>(uint32_t(n1 + 127) << 23);
    const float scale2 = std::bit_cast<float>(uint32_t(n2 + 127) << 23);
    return (q * scale1) * scale2;
}

// The method above for e > 0 (no e = 1 shortcut).
inline float PowPositive(float x, float e) {
    int32_t k;
    const float m = SplitMantissa(x, &k);
    // ln(1 + f), f ∈ [−0.293, 0.415]: f − f²/2 + f³·P(f).
    const float f = m - 1.0f, f2 = f * f;
    float p = 7.0376836292e-2f;
    p = p * f + -1.1514610310e-1f;
    p = p * f + 1.1676998740e-1f;
    p = p * f + -1.2420140846e-1f;
    p = p * f + 1.4249322787e-1f;
    p = p * f + -1.6668057665e-1f;
    p = p * f + 2.0000714765e-1f;
    p = p * f + -2.4999993993e-1f;
    p = p * f + 3.3333331174e-1f;
    const float lnm = f + (f * f2 * p - 0.5f * f2);
    float y = e * (float(k) + lnm * 1.44269504089f);
    y = std::min(std::max(y, -160.0f), 160.0f);  // past float's range either way
    float r = Exp2Clamped(y);
    const float special = x == 0.0f ? 0.0f : std::numeric_limits<float>::quiet_NaN();
    r = x == std::numeric_limits<float>::infinity() ? x : r;
    return x > 0.0f ? r : special;
}

// e^x as a GPU evaluates it, exp2(x·log2 e), for x in [−110, 110] (the fog's range is
// [−6.25, 0]); relative error a few float ulps.
inline float ExpF(float x) {
    return Exp2Clamped(std::min(std::max(x * 1.44269504089f, -160.0f), 160.0f));
}

// x^e, exact (and free) for e = 1.
inline float PowF(float x, float e) {
    if (e == 1.0f) return x;
    if (!(e > 0.0f)) return std::pow(x, e);
    return PowPositive(x, e);
}

}  // namespace fluoray
