// PowF (core/pow.h) over an array by its SIMD copy (raymarch/simd_pow-inl.h): the same
// float operations lane by lane, so out[i] equals PowF(x[i], e) bit for bit whether a
// value goes through here or through the scalar function. For callers that evaluate
// many powers with one exponent outside a Highway kernel (the mesh headlight's specular
// term of every hit of a tile, embree_scene.cpp).
#pragma once

#include <cstddef>

namespace fluoray {

// out[i] = PowF(x[i], e) for i < n (out may be x).
void PowFArray(const float *x, float e, float *out, size_t n);

}  // namespace fluoray
