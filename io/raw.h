// Shared plumbing of the binary-format readers (NRRD, CZI, ND2, OIB, ...): a read-only
// mapped file, bounds-checked little/big-endian access, decompression with an output
// bound, and the conversion of a file's samples to fluoray's storage types.
//
// Conventions, stated once:
// - Every offset a file states is checked against the bytes that exist before it is
//   used; failures throw fluoray::Error "NAME: what is wrong".
// - Storage types: u8/u16 as they are; i8 → u8 (+128) and i16 → u16 (+32768); every
//   other type (u32, i32, u64, i64, f32, f64) → f32 whose [rangeMin, rangeMax] is the
//   data range or the ReadOptions range.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/error.h"
#include "io/format.h"

namespace fluoray {

enum class SampleType { U8, I8, U16, I16, U32, I32, U64, I64, F32, F64 };

size_t SampleBytes(SampleType type);
const char *SampleTypeName(SampleType type);  // "uint8", "int16", "float32", ...
VoxelType StorageType(SampleType type);

// A whole file mapped read-only (POSIX mmap); an empty file maps to no bytes.
class MappedFile {
  public:
    explicit MappedFile(const std::string &path);
    ~MappedFile();
    MappedFile(const MappedFile &) = delete;
    MappedFile &operator=(const MappedFile &) = delete;

    const uint8_t *Data() const { return data_; }
    size_t Size() const { return size_; }
    const std::string &Path() const { return path_; }

  private:
    std::string path_;
    const uint8_t *data_ = nullptr;
    size_t size_ = 0;
};

// A bounds-checked window onto bytes; every read names what it was reading when the
// bytes run out ("NAME: truncated: directory entry 3 at offset 81920 ...").
class ByteView {
  public:
    ByteView(std::string name, const uint8_t *data, size_t size)
        : name_(std::move(name)), data_(data), size_(size) {}

    const std::string &Name() const { return name_; }
    const uint8_t *Data() const { return data_; }
    size_t Size() const { return size_; }

    // Throws unless [offset, offset + count) lies inside the view.
    void Check(uint64_t offset, uint64_t count, const char *what) const;
    const uint8_t *Bytes(uint64_t offset, uint64_t count, const char *what) const {
        Check(offset, count, what);
        return data_ + offset;
    }
    ByteView Sub(uint64_t offset, uint64_t count, const char *what) const {
        return ByteView(name_, Bytes(offset, count, what), size_t(count));
    }
    uint8_t U8(uint64_t offset, const char *what) const { return *Bytes(offset, 1, what); }
    uint16_t U16(uint64_t offset, const char *what) const { return Le<uint16_t>(offset, what); }
    uint32_t U32(uint64_t offset, const char *what) const { return Le<uint32_t>(offset, what); }
    uint64_t U64(uint64_t offset, const char *what) const { return Le<uint64_t>(offset, what); }
    int32_t I32(uint64_t offset, const char *what) const { return int32_t(U32(offset, what)); }
    int64_t I64(uint64_t offset, const char *what) const { return int64_t(U64(offset, what)); }
    double F64(uint64_t offset, const char *what) const {
        uint64_t u = U64(offset, what);
        double d;
        std::memcpy(&d, &u, 8);
        return d;
    }
    std::string String(uint64_t offset, uint64_t count, const char *what) const {
        const uint8_t *p = Bytes(offset, count, what);
        return std::string(reinterpret_cast<const char *>(p), size_t(count));
    }

  private:
    template <typename T>
    T Le(uint64_t offset, const char *what) const {
        const uint8_t *p = Bytes(offset, sizeof(T), what);
        T v = 0;
        for (size_t i = 0; i < sizeof(T); ++i) v |= T(p[i]) << (8 * i);
        return v;
    }

    std::string name_;
    const uint8_t *data_;
    size_t size_;
};

// Decompresses a zlib or gzip stream (header auto-detected, concatenated gzip members
// accepted) into exactly dstBytes bytes; throws naming `name` when the stream is corrupt
// or its length differs.
void InflateExact(const std::string &name, const uint8_t *src, size_t srcBytes, void *dst,
                  size_t dstBytes);
// Decompresses bzip2 into exactly `expected` bytes; the buffer grows only as the stream
// produces output, so a lying header cannot make it allocate more than the data hold.
void Bunzip2(const std::string &name, const uint8_t *src, size_t srcBytes, size_t expected,
             std::vector<uint8_t> *dst);
// A zstd frame, as stored in CZI subblocks.
void ZstdExact(const std::string &name, const uint8_t *src, size_t srcBytes, void *dst,
               size_t dstBytes);

// The largest decompressed size a compressed input of srcBytes can justify for
// allocation: deflate's own limit is 1032:1; other codecs get the same generous ratio
// plus a megabyte.
uint64_t MaxInflatedBytes(uint64_t srcBytes);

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

// Small text helpers for the header parsers.
std::string Trim(const std::string &s);
std::string Lower(std::string s);
// Parses a whole string as a number; false when it is not one.
bool ParseDouble(const std::string &s, double *out);
bool ParseInt64(const std::string &s, int64_t *out);
std::string FormatDouble(double v);
// Directory part of a path ("a/b/c.nhdr" → "a/b/", "c" → "").
std::string DirName(const std::string &path);
std::string BaseName(const std::string &path);
bool FileExists(const std::string &path);
// Converts a length in `unit` to microns; false when the unit is unknown.
bool ToMicrons(const std::string &unit, double *scale);

}  // namespace fluoray
