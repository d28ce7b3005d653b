// The sample-run kernel of the fast marcher: the normalised raw value x of consecutive
// samples along one ray, exactly as the reference computes them (raymarch/sampler.h:
// t = t0 + (j + ½)·Δt, p = o + t·d, clamp, trilinear or nearest, x = raw·scale + bias),
// so the fast image is bit-identical. Two versions with one signature: a scalar loop over
// Sample() and a Highway kernel (run-time dispatch over AVX-512, AVX2, SSE4, scalar)
// that does 8 or 16 samples at once with gathers. All float operations are the
// reference's, in its order, with no fused multiply-add (-ffp-contract=off).
#pragma once

#include <cstddef>

#include <glm/glm.hpp>

#include "core/volume.h"
#include "raymarch/sampler.h"

namespace fluoray {

constexpr int kMaxSampleRun = 64;  // samples per kernel call (the caller's buffer size)

// What the kernel reads of a volume.
struct VoxelView {
    const void *data = nullptr;
    VoxelType type = VoxelType::U8;
    glm::ivec3 size{0};
    size_t bytes = 0;
    float normScale = 1.0f, normBias = 0.0f;
    Interpolation interpolation = Interpolation::Linear;
};

// Samples j0 … j0 + count − 1 (count ≤ kMaxSampleRun) of the ray o + t·d in index space.
struct SampleRun {
    glm::vec3 oIndex{0.0f}, dIndex{0.0f};
    float t0 = 0.0f, dt = 0.0f;
    int j0 = 0, count = 0;
};

// Both write x[0 … count) and return (min, max) of those values.
glm::vec2 SampleRunScalar(const VoxelView &view, const SampleRun &run, float *x);
glm::vec2 SampleRunSimd(const VoxelView &view, const SampleRun &run, float *x);

// The SIMD kernel needs every axis ≥ 2 voxels and byte offsets that fit in int32.
bool SimdSampleSupports(const VoxelView &view);

// The instruction set the dispatcher picked (for benchmark names), e.g. "AVX3".
const char *SimdTargetName();

}  // namespace fluoray
