// Highway kernel of pow_simd.h, compiled once per target by foreach_target and picked at
// run time by HWY_DYNAMIC_DISPATCH.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raymarch/pow_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>

#include "raymarch/pow_simd.h"
#include "raymarch/simd_pow-inl.h"

HWY_BEFORE_NAMESPACE();
namespace fluoray {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void PowFArrayImpl(const float *x, float e, float *out, size_t n) {
    const hn::ScalableTag<float> df;
    const size_t N = hn::Lanes(df);
    size_t i = 0;
    for (; i + N <= n; i += N) hn::StoreU(PowVec(df, hn::LoadU(df, x + i), e), df, out + i);
    if (i == n) return;
    // The last partial vector, padded with ones (a harmless power).
    HWY_ALIGN float buf[hn::MaxLanes(df)];
    std::fill(buf, buf + N, 1.0f);
    std::copy(x + i, x + n, buf);
    hn::Store(PowVec(df, hn::Load(df, buf), e), df, buf);
    std::copy(buf, buf + (n - i), out + i);
}

}  // namespace HWY_NAMESPACE
}  // namespace fluoray
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace fluoray {

HWY_EXPORT(PowFArrayImpl);

void PowFArray(const float *x, float e, float *out, size_t n) {
    HWY_DYNAMIC_DISPATCH(PowFArrayImpl)(x, e, out, n);
}

}  // namespace fluoray
#endif  // HWY_ONCE
