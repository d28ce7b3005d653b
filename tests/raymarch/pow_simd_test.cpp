// PowFArray (raymarch/pow_simd.h) is PowF (core/pow.h) bit for bit, for every length
// (whole vectors and the padded tail), in place, and for the exponents PowF treats apart.
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/pow.h"
#include "raymarch/pow_simd.h"

using namespace fluoray;

TEST(PowFArray, EqualsScalarPowFBitForBitForEveryLengthAndExponent) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (float e : {30.0f, 5.0f, 0.37f, 1.0f, 0.0f, -2.0f}) {
        for (size_t n : {size_t(0), size_t(1), size_t(3), size_t(15), size_t(16), size_t(17),
                         size_t(64), size_t(100)}) {
            std::vector<float> x(n), out(n, -7.0f);
            for (size_t i = 0; i < n; ++i) x[i] = i % 7 == 0 ? 0.0f : unit(rng);
            if (n > 2) x[1] = 1.0f, x[2] = 1e-30f;  // one, and a denormal-adjacent value
            PowFArray(x.data(), e, out.data(), n);
            for (size_t i = 0; i < n; ++i) {
                const float ref = PowF(x[i], e);
                ASSERT_TRUE(std::memcmp(&ref, &out[i], sizeof ref) == 0)
                    << x[i] << "^" << e << " at " << i << " of " << n << ": " << out[i]
                    << " != " << ref;
            }
            // In place.
            std::vector<float> y = x;
            PowFArray(y.data(), e, y.data(), n);
            for (size_t i = 0; i < n; ++i) {
                const float ref = PowF(x[i], e);
                ASSERT_TRUE(std::memcmp(&ref, &y[i], sizeof ref) == 0);
            }
        }
    }
    // Powers of exact values: λ^30 with λ = ½ is 2^-30.
    const float half[17] = {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f,
                            0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f};
    float p[17];
    PowFArray(half, 30.0f, p, 17);
    for (float v : p) EXPECT_NEAR(v, std::ldexp(1.0f, -30), 1e-6f * std::ldexp(1.0f, -30));
}
