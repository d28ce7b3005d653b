#include "io/raw.h"

#include <bzlib.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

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

// MappedFile ---------------------------------------------------------------------------

MappedFile::MappedFile(const std::string &path) : path_(path) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st;
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd);
        throw FileError(path, "not a regular file");
    }
    size_ = size_t(st.st_size);
    if (size_ > 0) {
        void *p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
        if (p == MAP_FAILED) {
            ::close(fd);
            throw FileError(path, std::string("cannot map: ") + std::strerror(errno));
        }
        data_ = static_cast<const uint8_t *>(p);
    }
    ::close(fd);
}

MappedFile::~MappedFile() {
    if (data_) ::munmap(const_cast<uint8_t *>(data_), size_);
}

void ByteView::Check(uint64_t offset, uint64_t count, const char *what) const {
    if (offset > size_ || count > size_ - offset)
        throw FileError(name_, std::string("truncated: ") + what + " at offset " +
                                   std::to_string(offset) + " (+" + std::to_string(count) +
                                   " bytes) lies past the end (" + std::to_string(size_) +
                                   " bytes)");
}

// Decompression ------------------------------------------------------------------------

uint64_t MaxInflatedBytes(uint64_t srcBytes) {
    uint64_t m = (uint64_t(1) << 40);
    if (srcBytes > m / 1032) return m;
    return srcBytes * 1032 + (1u << 20);
}

void InflateExact(const std::string &name, const uint8_t *src, size_t srcBytes, void *dst,
                  size_t dstBytes) {
    z_stream zs{};
    if (inflateInit2(&zs, 15 + 32) != Z_OK) throw FileError(name, "zlib: cannot initialise");
    uint8_t *out = static_cast<uint8_t *>(dst);
    // zlib counts in uInt: feed and drain in pieces of at most 1 GiB. Once the output is
    // full, a one-byte probe tells a stream that ends from one that holds more.
    const size_t kStep = size_t(1) << 30;
    size_t inPos = 0, outPos = 0;
    uint8_t probe;
    bool probing = false;
    int ret = Z_OK;
    while (true) {
        if (zs.avail_in == 0 && inPos < srcBytes) {
            zs.next_in = const_cast<Bytef *>(src + inPos);
            zs.avail_in = uInt(std::min(srcBytes - inPos, kStep));
            inPos += zs.avail_in;
        }
        if (zs.avail_out == 0) {
            probing = outPos == dstBytes;
            size_t n = probing ? 1 : std::min(dstBytes - outPos, kStep);
            zs.next_out = probing ? &probe : out + outPos;
            zs.avail_out = uInt(n);
            if (!probing) outPos += n;
        }
        ret = inflate(&zs, Z_NO_FLUSH);
        if (probing && zs.avail_out == 0) {
            inflateEnd(&zs);
            throw FileError(name, "compressed data hold more than the expected " +
                                      std::to_string(dstBytes) + " bytes");
        }
        if (ret == Z_STREAM_END) {
            // Concatenated gzip members: go on when another member header follows.
            size_t left = zs.avail_in + (srcBytes - inPos);
            const uint8_t *next = zs.next_in;
            if (left >= 2 && zs.avail_in >= 2 && next[0] == 0x1f && next[1] == 0x8b &&
                !(outPos == dstBytes && zs.avail_out == 0) && inflateReset(&zs) == Z_OK)
                continue;
            break;
        }
        if (ret != Z_OK) break;
    }
    size_t produced = probing ? dstBytes : outPos - zs.avail_out;
    std::string msg = zs.msg ? zs.msg : "";
    inflateEnd(&zs);
    if (ret != Z_STREAM_END && ret != Z_BUF_ERROR)
        throw FileError(name, "corrupt zlib/gzip data" + (msg.empty() ? "" : ": " + msg));
    if (produced != dstBytes)
        throw FileError(name, "truncated: compressed data hold " + std::to_string(produced) +
                                  " bytes, expected " + std::to_string(dstBytes));
}

void Bunzip2(const std::string &name, const uint8_t *src, size_t srcBytes, size_t expected,
             std::vector<uint8_t> *dst) {
    bz_stream bs{};
    if (BZ2_bzDecompressInit(&bs, 0, 0) != BZ_OK) throw FileError(name, "bzip2: cannot initialise");
    // The output grows only as the stream produces bytes (bzip2's ratio has no useful
    // bound), up to `expected`; one byte of slack tells "more than expected".
    const size_t kStep = size_t(1) << 30;
    dst->assign(std::min<size_t>(expected + 1, size_t(16) << 20), 0);
    size_t inPos = 0, outPos = 0;
    int ret = BZ_OK;
    while (true) {
        if (outPos == dst->size()) {
            if (dst->size() > expected) break;
            dst->resize(std::min<size_t>(expected + 1, std::max<size_t>(dst->size() * 2, 1)));
        }
        size_t inChunk = std::min(srcBytes - inPos, kStep);
        size_t outChunk = std::min(dst->size() - outPos, kStep);
        bs.next_in = reinterpret_cast<char *>(const_cast<uint8_t *>(src + inPos));
        bs.avail_in = unsigned(inChunk);
        bs.next_out = reinterpret_cast<char *>(dst->data() + outPos);
        bs.avail_out = unsigned(outChunk);
        ret = BZ2_bzDecompress(&bs);
        size_t produced = outChunk - bs.avail_out, consumed = inChunk - bs.avail_in;
        inPos += consumed;
        outPos += produced;
        if (ret == BZ_STREAM_END) {
            // Concatenated bzip2 streams (as pbzip2 writes them).
            if (srcBytes - inPos >= 3 && std::memcmp(src + inPos, "BZh", 3) == 0) {
                BZ2_bzDecompressEnd(&bs);
                bs = bz_stream{};
                if (BZ2_bzDecompressInit(&bs, 0, 0) != BZ_OK) break;
                continue;
            }
            break;
        }
        if (ret != BZ_OK) break;
        if (produced == 0 && consumed == 0) break;  // the input ended mid-stream
    }
    BZ2_bzDecompressEnd(&bs);
    if (outPos > expected)
        throw FileError(name, "compressed data hold more than the expected " +
                                  std::to_string(expected) + " bytes");
    if (ret != BZ_STREAM_END && ret != BZ_OK)
        throw FileError(name, "corrupt bzip2 data (code " + std::to_string(ret) + ")");
    if (outPos != expected)
        throw FileError(name, "truncated: compressed data hold " + std::to_string(outPos) +
                                  " bytes, expected " + std::to_string(expected));
    dst->resize(expected);
}

void ZstdExact(const std::string &name, const uint8_t *src, size_t srcBytes, void *dst,
               size_t dstBytes) {
    size_t r = ZSTD_decompress(dst, dstBytes, src, srcBytes);
    if (ZSTD_isError(r))
        throw FileError(name, std::string("corrupt zstd data: ") + ZSTD_getErrorName(r));
    if (r != dstBytes)
        throw FileError(name, "truncated: zstd data hold " + std::to_string(r) +
                                  " bytes, expected " + std::to_string(dstBytes));
}

// Sample conversion --------------------------------------------------------------------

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

// Text helpers -------------------------------------------------------------------------

std::string Trim(const std::string &s) {
    size_t a = 0, b = s.size();
    while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
    while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
    return s.substr(a, b - a);
}

std::string Lower(std::string s) {
    for (char &c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool ParseDouble(const std::string &str, double *out) {
    std::string s = Trim(str);
    if (s.empty()) return false;
    std::string l = Lower(s);
    if (l == "nan") {
        *out = std::numeric_limits<double>::quiet_NaN();
        return true;
    }
    const char *b = s.data(), *e = s.data() + s.size();
    if (*b == '+') ++b;
    auto r = std::from_chars(b, e, *out);
    return r.ec == std::errc() && r.ptr == e;
}

bool ParseInt64(const std::string &str, int64_t *out) {
    std::string s = Trim(str);
    if (s.empty()) return false;
    const char *b = s.data(), *e = s.data() + s.size();
    if (*b == '+') ++b;
    auto r = std::from_chars(b, e, *out);
    return r.ec == std::errc() && r.ptr == e;
}

std::string FormatDouble(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

std::string DirName(const std::string &path) {
    size_t p = path.find_last_of('/');
    return p == std::string::npos ? std::string() : path.substr(0, p + 1);
}

std::string BaseName(const std::string &path) {
    size_t p = path.find_last_of('/');
    return p == std::string::npos ? path : path.substr(p + 1);
}

bool FileExists(const std::string &path) {
    struct stat st;
    return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool ToMicrons(const std::string &unitIn, double *scale) {
    std::string u = Lower(Trim(unitIn));
    if (u.size() >= 2 && u.front() == '"' && u.back() == '"') u = u.substr(1, u.size() - 2);
    if (u == "um" || u == "micron" || u == "microns" || u == "micrometer" || u == "micrometre" ||
        u == "\xc2\xb5m" || u == "\xce\xbcm" || u == "\xb5m")
        *scale = 1.0;
    else if (u == "nm" || u == "nanometer" || u == "nanometre")
        *scale = 1e-3;
    else if (u == "mm" || u == "millimeter" || u == "millimetre")
        *scale = 1e3;
    else if (u == "cm")
        *scale = 1e4;
    else if (u == "m" || u == "meter" || u == "metre")
        *scale = 1e6;
    else if (u == "pm")
        *scale = 1e-6;
    else if (u == "a" || u == "\xc3\x85" || u == "angstrom")
        *scale = 1e-4;
    else
        return false;
    return true;
}

}  // namespace fluoray
