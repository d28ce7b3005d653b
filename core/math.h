// Small math helpers with their GLSL meanings (the spec is written in GLSL terms).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace fluoray {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInfinity = __builtin_huge_valf();

template <typename T>
constexpr T Clamp(T v, T lo, T hi) {
    return v < lo ? lo : (v > hi ? hi : v);
}
constexpr float Saturate(float v) {
    return Clamp(v, 0.0f, 1.0f);
}

// GLSL mix(a, b, t) = a·(1 − t) + b·t.
constexpr float Mix(float a, float b, float t) {
    return a * (1.0f - t) + b * t;
}

// GLSL smoothstep.
inline float SmoothStep(float e0, float e1, float x) {
    float t = Saturate((x - e0) / (e1 - e0));
    return t * t * (3.0f - 2.0f * t);
}

constexpr double Radians(double deg) {
    return deg * 3.14159265358979323846 / 180.0;
}

// Overflow-checked product of sizes; returns false when a·b·c·d would overflow 64 bits.
inline bool CheckedProduct(uint64_t a, uint64_t b, uint64_t c, uint64_t d, uint64_t *out) {
    uint64_t r;
    if (__builtin_mul_overflow(a, b, &r)) return false;
    if (__builtin_mul_overflow(r, c, &r)) return false;
    if (__builtin_mul_overflow(r, d, &r)) return false;
    *out = r;
    return true;
}

}  // namespace fluoray
