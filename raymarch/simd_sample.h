// What the Highway kernels of the packet marcher (raymarch/packet_march.h) read of a
// volume, the volumes they take, and the instruction set the run-time dispatch picked
// (AVX-512, AVX2, SSE4 or scalar). Their samples are the reference's (raymarch/sampler.h:
// clamp, trilinear or nearest, x = raw·scale + bias) with the same float operations in
// the same order and no fused multiply-add (-ffp-contract=off), so their images are
// bit-identical to the reference's.
#pragma once

#include <cstddef>

#include <glm/glm.hpp>

#include "core/volume.h"
#include "raymarch/sampler.h"

namespace fluoray {

// What the kernels read of a volume.
struct VoxelView {
    const void *data = nullptr;
    VoxelType type = VoxelType::U8;
    glm::ivec3 size{0};
    size_t bytes = 0;
    float normScale = 1.0f, normBias = 0.0f;
    Interpolation interpolation = Interpolation::Linear;
};

// The kernels take any volume of at least 4 bytes whose rows (ny·nz) number at most 2^32.
// Voxels a 32-bit unsigned offset reaches (up to 4 GiB of u8 or u16, 2^32 floats) are
// read through 32-bit offsets, larger volumes through 64-bit ones
// (raymarch/voxel_fetch-inl.h); the samples are the same.
bool SimdSampleSupports(const VoxelView &view);

// True where the kernels read the volume through 64-bit offsets: past the 32-bit reach, or
// on any volume of at least 8 bytes while ForceWideOffsetsForTest(true) holds.
bool UseWideOffsets(const VoxelView &view);

// Tests: the 64-bit offsets on small volumes too (process-wide; false restores the rule).
void ForceWideOffsetsForTest(bool force);

// The instruction set the dispatcher picked (for benchmark names), e.g. "AVX3".
const char *SimdTargetName();

}  // namespace fluoray
