// A file's samples as fluoray's volumes: the sample types files store, their conversion to
// the storage types, and the allocation and final pass of a reader's dataset.
//
// Storage types, stated once: u8/u16 as they are; i8 → u8 (+128) and i16 → u16 (+32768);
// every other type (u32, i32, u64, i64, f32, f64) → f32 whose [rangeMin, rangeMax] is the
// data range or the ReadOptions range.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

enum class SampleType { U8, I8, U16, I16, U32, I32, U64, I64, F32, F64 };

size_t SampleBytes(SampleType type);
const char *SampleTypeName(SampleType type);  // "uint8", "int16", "float32", ...
VoxelType StorageType(SampleType type);

// Converts `count` samples, `srcStride` bytes apart, into volume voxels starting at
// voxel index `dstIndex` (contiguous). Big-endian sources are swapped.
void ConvertSamples(const uint8_t *src, SampleType type, bool bigEndian, size_t count,
                    size_t srcStride, Volume *dst, size_t dstIndex);

// Source layout for ScatterSamples: the stride in samples of each of x, y, z, channel
// and frame within one buffer.
struct SampleStrides {
    uint64_t x = 1, y = 0, z = 0, c = 0, t = 0;
};
// Copies a whole buffer holding every volume of `dataset` (already allocated).
void ScatterSamples(const uint8_t *src, size_t srcBytes, SampleType type, bool bigEndian,
                    const SampleStrides &strides, Dataset *dataset);

// Allocates channels × frames volumes of size `size` and storage type for `type`, after
// checking the product of the dimensions: throws naming `name` when it overflows or
// exceeds `maxBytes` (what the file can justify).
void AllocateDataset(const std::string &name, glm::ivec3 size, int channels, int frames,
                     SampleType type, uint64_t maxBytes, Dataset *dataset);

// A volume whose storage is allocated but not initialised (a reader fills it), with
// transparent huge pages asked for when it is large: on a VM, 4 KiB page faults of a
// fresh 1 GiB buffer cost more than reading it from disk (bench/read_bench.cpp).
Volume UninitializedVolume(glm::ivec3 size, VoxelType type, glm::dvec3 spacing, std::string unit);

// Final pass every reader makes: ranges, headerMax from bitsUsed (u16 only), the f32
// mapping range from options, info fields derived from the volumes, channel infos
// sized to the channel count, spacing copied into each volume. computeRanges = false
// when the reader measured the u8/u16 dataMin/dataMax itself.
void FinishDataset(Dataset *dataset, const ReadOptions &options, bool computeRanges = true);

// Checked size arithmetic: false on overflow.
bool CheckedBytes(std::initializer_list<uint64_t> factors, uint64_t *out);

}  // namespace fluoray
