#include "io/samples.h"

#include <sys/mman.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.h"

namespace fluoray {

size_t SampleBytes(SampleType type) {
    switch (type) {
        case SampleType::U8:
        case SampleType::I8:
            return 1;
        case SampleType::U16:
        case SampleType::I16:
            return 2;
        case SampleType::U32:
        case SampleType::I32:
        case SampleType::F32:
            return 4;
        case SampleType::U64:
        case SampleType::I64:
        case SampleType::F64:
            return 8;
    }
    return 1;
}

const char *SampleTypeName(SampleType type) {
    switch (type) {
        case SampleType::U8:
            return "uint8";
        case SampleType::I8:
            return "int8";
        case SampleType::U16:
            return "uint16";
        case SampleType::I16:
            return "int16";
        case SampleType::U32:
            return "uint32";
        case SampleType::I32:
            return "int32";
        case SampleType::U64:
            return "uint64";
        case SampleType::I64:
            return "int64";
        case SampleType::F32:
            return "float32";
        case SampleType::F64:
            return "float64";
    }
    return "?";
}

VoxelType StorageType(SampleType type) {
    switch (type) {
        case SampleType::U8:
        case SampleType::I8:
            return VoxelType::U8;
        case SampleType::U16:
        case SampleType::I16:
            return VoxelType::U16;
        default:
            return VoxelType::F32;
    }
}

namespace {

template <typename T>
inline T LoadSample(const uint8_t *p, bool swap) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    if (swap) {
        uint8_t b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));
        std::reverse(b, b + sizeof(T));
        std::memcpy(&v, b, sizeof(T));
    }
    return v;
}

template <typename S, typename D, typename F>
void ConvertLoop(const uint8_t *src, size_t count, size_t stride, bool swap, D *dst, F f) {
    for (size_t i = 0; i < count; ++i) dst[i] = f(LoadSample<S>(src + i * stride, swap));
}

}  // namespace

void ConvertSamples(const uint8_t *src, SampleType type, bool bigEndian, size_t count,
                    size_t srcStride, Volume *dst, size_t dstIndex) {
    const bool swap = bigEndian != (std::endian::native == std::endian::big);
    const size_t sb = SampleBytes(type);
    const bool swapNeeded = swap && sb > 1;
    // The fast path: the bytes are already what storage holds.
    if ((type == SampleType::U8 || (type == SampleType::U16 && !swapNeeded) ||
         (type == SampleType::F32 && !swapNeeded)) &&
        srcStride == sb) {
        std::memcpy(dst->bytes.data() + dstIndex * sb, src, count * sb);
        return;
    }
    switch (type) {
        case SampleType::U8:
            ConvertLoop<uint8_t>(src, count, srcStride, false, dst->Data<uint8_t>() + dstIndex,
                                 [](uint8_t v) { return v; });
            break;
        case SampleType::I8:
            ConvertLoop<int8_t>(src, count, srcStride, false, dst->Data<uint8_t>() + dstIndex,
                                [](int8_t v) { return uint8_t(int(v) + 128); });
            break;
        case SampleType::U16:
            ConvertLoop<uint16_t>(src, count, srcStride, swapNeeded,
                                  dst->Data<uint16_t>() + dstIndex, [](uint16_t v) { return v; });
            break;
        case SampleType::I16:
            ConvertLoop<int16_t>(src, count, srcStride, swapNeeded,
                                 dst->Data<uint16_t>() + dstIndex,
                                 [](int16_t v) { return uint16_t(int(v) + 32768); });
            break;
        case SampleType::U32:
            ConvertLoop<uint32_t>(src, count, srcStride, swapNeeded, dst->Data<float>() + dstIndex,
                                  [](uint32_t v) { return float(v); });
            break;
        case SampleType::I32:
            ConvertLoop<int32_t>(src, count, srcStride, swapNeeded, dst->Data<float>() + dstIndex,
                                 [](int32_t v) { return float(v); });
            break;
        case SampleType::U64:
            ConvertLoop<uint64_t>(src, count, srcStride, swapNeeded, dst->Data<float>() + dstIndex,
                                  [](uint64_t v) { return float(v); });
            break;
        case SampleType::I64:
            ConvertLoop<int64_t>(src, count, srcStride, swapNeeded, dst->Data<float>() + dstIndex,
                                 [](int64_t v) { return float(v); });
            break;
        case SampleType::F32:
            ConvertLoop<float>(src, count, srcStride, swapNeeded, dst->Data<float>() + dstIndex,
                               [](float v) { return v; });
            break;
        case SampleType::F64:
            ConvertLoop<double>(src, count, srcStride, swapNeeded, dst->Data<float>() + dstIndex,
                                [](double v) { return float(v); });
            break;
    }
}

void ScatterSamples(const uint8_t *src, size_t srcBytes, SampleType type, bool bigEndian,
                    const SampleStrides &s, Dataset *dataset) {
    const DatasetInfo &info = dataset->info;
    const uint64_t sb = SampleBytes(type);
    const glm::ivec3 n = info.size;
    // The last sample touched bounds every access (all strides are non-negative).
    uint64_t last = (uint64_t(n.x) - 1) * s.x + (uint64_t(n.y) - 1) * s.y +
                    (uint64_t(n.z) - 1) * s.z + (uint64_t(info.channels) - 1) * s.c +
                    (uint64_t(info.frames) - 1) * s.t;
    if ((last + 1) * sb > srcBytes)
        throw FileError(info.path, "truncated: data need " + std::to_string((last + 1) * sb) +
                                       " bytes, have " + std::to_string(srcBytes));
    for (int t = 0; t < info.frames; ++t)
        for (int c = 0; c < info.channels; ++c) {
            Volume &v = dataset->At(c, t);
            for (int z = 0; z < n.z; ++z)
                for (int y = 0; y < n.y; ++y) {
                    uint64_t o = uint64_t(t) * s.t + uint64_t(c) * s.c + uint64_t(z) * s.z +
                                 uint64_t(y) * s.y;
                    ConvertSamples(src + o * sb, type, bigEndian, size_t(n.x), size_t(s.x * sb), &v,
                                   v.Index(0, y, z));
                }
        }
}

bool CheckedBytes(std::initializer_list<uint64_t> factors, uint64_t *out) {
    uint64_t p = 1;
    for (uint64_t f : factors) {
        if (f != 0 && p > std::numeric_limits<uint64_t>::max() / f) return false;
        p *= f;
    }
    *out = p;
    return true;
}

void AllocateDataset(const std::string &name, glm::ivec3 size, int channels, int frames,
                     SampleType type, uint64_t maxBytes, Dataset *dataset) {
    if (size.x <= 0 || size.y <= 0 || size.z <= 0 || channels <= 0 || frames <= 0)
        throw FileError(name, "bad dimensions " + std::to_string(size.x) + "x" +
                                  std::to_string(size.y) + "x" + std::to_string(size.z) + ", " +
                                  std::to_string(channels) + " channel(s), " +
                                  std::to_string(frames) + " frame(s)");
    uint64_t fileBytes, storeBytes;
    if (!CheckedBytes({uint64_t(size.x), uint64_t(size.y), uint64_t(size.z), uint64_t(channels),
                       uint64_t(frames), SampleBytes(type)},
                      &fileBytes) ||
        !CheckedBytes({uint64_t(size.x), uint64_t(size.y), uint64_t(size.z), uint64_t(channels),
                       uint64_t(frames), VoxelBytes(StorageType(type))},
                      &storeBytes))
        throw FileError(name, "dimensions overflow");
    if (fileBytes > maxBytes)
        throw FileError(
            name, "dimensions " + std::to_string(size.x) + "x" + std::to_string(size.y) + "x" +
                      std::to_string(size.z) + " x " + std::to_string(channels) + "c x " +
                      std::to_string(frames) + "t need " + std::to_string(fileBytes) +
                      " bytes, more than the file holds (" + std::to_string(maxBytes) + ")");
    if (storeBytes > (uint64_t(1) << 40)) throw FileError(name, "dataset too large");
    DatasetInfo &info = dataset->info;
    info.size = size;
    info.channels = channels;
    info.frames = frames;
    info.type = StorageType(type);
    dataset->volumes.clear();
    dataset->volumes.reserve(size_t(channels) * size_t(frames));
    for (int i = 0; i < channels * frames; ++i)
        dataset->volumes.push_back(UninitializedVolume(size, info.type, info.spacing, info.unit));
}

Volume UninitializedVolume(glm::ivec3 size, VoxelType type, glm::dvec3 spacing, std::string unit) {
    Volume v;
    v.size = size;
    v.type = type;
    v.spacing = spacing;
    v.unit = std::move(unit);
    const size_t bytes = v.VoxelCount() * VoxelBytes(type);
    v.bytes.reserve(bytes);
    const uintptr_t page = 4096, p = reinterpret_cast<uintptr_t>(v.bytes.data());
    const uintptr_t lo = (p + page - 1) & ~(page - 1), hi = (p + bytes) & ~(page - 1);
    if (bytes >= (size_t(8) << 20) && hi > lo)
        ::madvise(reinterpret_cast<void *>(lo), hi - lo, MADV_HUGEPAGE);
    v.bytes.resize(bytes);
    return v;
}

void FinishDataset(Dataset *dataset, const ReadOptions &options, bool computeRanges) {
    DatasetInfo &info = dataset->info;
    info.channelInfo.resize(size_t(info.channels));
    for (Volume &v : dataset->volumes) {
        v.spacing = info.spacing;
        v.unit = info.unit;
        if (computeRanges || v.type == VoxelType::F32) v.ComputeRange();
        if (v.type == VoxelType::U16 && info.bitsUsed > 0 && info.bitsUsed < 16)
            v.headerMax = float((1u << info.bitsUsed) - 1u);
        if (v.type == VoxelType::F32 && options.rangeMin != options.rangeMax) {
            v.rangeMin = options.rangeMin;
            v.rangeMax = options.rangeMax;
        }
    }
}

}  // namespace fluoray
