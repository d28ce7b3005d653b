#include "io/mrc.h"

#include <bit>
#include <cmath>
#include <cstring>

#include "core/text.h"
#include "io/file_bytes.h"
#include "io/samples.h"

namespace fluoray {

namespace {

// MRC2014 header layout: 4-byte words; word i at byte 4·i.
constexpr uint64_t kHeaderBytes = 1024;
constexpr uint64_t kNx = 0, kMode = 12, kMx = 28, kCella = 40, kCellb = 52, kMapc = 64, kDmin = 76,
                   kDmax = 80, kIspg = 88, kNsymbt = 92, kExttyp = 104, kNversion = 108, kMap = 208,
                   kMachst = 212;

// The header's words in the file's byte order.
class Header {
  public:
    Header(const ByteView &v, bool bigEndian) : v_(v), bigEndian_(bigEndian) {}
    uint32_t U32(uint64_t offset) const {
        const uint8_t *p = v_.Bytes(offset, 4, "header");
        uint32_t u = 0;
        for (int i = 0; i < 4; ++i) u |= uint32_t(p[bigEndian_ ? 3 - i : i]) << (8 * i);
        return u;
    }
    int32_t I32(uint64_t offset) const { return int32_t(U32(offset)); }
    float F32(uint64_t offset) const { return std::bit_cast<float>(U32(offset)); }

  private:
    const ByteView &v_;
    bool bigEndian_;
};

bool KnownMode(int32_t mode) {
    return mode == 0 || mode == 1 || mode == 2 || mode == 3 || mode == 4 || mode == 6 ||
           mode == 12 || mode == 101;
}

// MACHST's first byte: 0x44 ('D') little-endian, 0x11 big-endian. Writers that leave it
// zero are told apart by which order makes the mode and the sizes sensible.
bool IsBigEndian(const ByteView &v) {
    const uint8_t stamp = v.U8(kMachst, "header");
    if (stamp == 0x44) return false;
    if (stamp == 0x11) return true;
    auto plausible = [&](bool big) {
        Header h(v, big);
        return KnownMode(h.I32(kMode)) && h.I32(kNx) > 0 && h.I32(kNx + 4) > 0 &&
               h.I32(kNx + 8) > 0;
    };
    return !plausible(false) && plausible(true);
}

// IEEE 754 binary16 → binary32, subnormals, infinities and NaN included.
float HalfToFloat(uint16_t h) {
    const uint32_t sign = uint32_t(h & 0x8000u) << 16;
    const uint32_t exponent = (h >> 10) & 0x1fu, mantissa = h & 0x3ffu;
    uint32_t bits;
    if (exponent == 0x1f) {
        bits = sign | 0x7f800000u | (mantissa << 13);
    } else if (exponent != 0) {
        bits = sign | ((exponent + 112u) << 23) | (mantissa << 13);
    } else if (mantissa == 0) {
        bits = sign;
    } else {
        // Subnormal: mantissa · 2^-24.
        return (sign ? -1.0f : 1.0f) * std::ldexp(float(mantissa), -24);
    }
    return std::bit_cast<float>(bits);
}

}  // namespace

Dataset ReadMrc(const std::string &path, const ReadOptions &options) {
    MappedFile file(path);
    ByteView v(path, file.Data(), file.Size());
    if (v.Size() < kHeaderBytes)
        throw FileError(path, "not an MRC file (" + std::to_string(v.Size()) +
                                  " bytes, shorter than the 1024-byte header)");

    // Step 1: byte order, sizes, mode; the sizes checked before anything is allocated.
    const bool bigEndian = IsBigEndian(v);
    const Header h(v, bigEndian);
    const int32_t n[3] = {h.I32(kNx), h.I32(kNx + 4), h.I32(kNx + 8)};  // columns, rows, sections
    const int32_t mode = h.I32(kMode);
    for (int k = 0; k < 3; ++k)
        if (n[k] <= 0 || n[k] > (1 << 24))
            throw FileError(path, std::string("bad dimension ") + "N" + "XYZ"[k] + " = " +
                                      std::to_string(n[k]));
    SampleType type;
    bool half = false;
    switch (mode) {
        case 0:
            type = SampleType::I8;
            break;
        case 1:
            type = SampleType::I16;
            break;
        case 2:
            type = SampleType::F32;
            break;
        case 6:
            type = SampleType::U16;
            break;
        case 12:
            type = SampleType::U16, half = true;  // read as raw halves, widened below
            break;
        case 3:
        case 4:
            throw FileError(path, "mode " + std::to_string(mode) +
                                      " (complex Fourier-space data) not supported");
        case 101:
            throw FileError(path, "mode 101 (4-bit packed) not supported");
        default:
            throw FileError(path, "unknown mode " + std::to_string(mode));
    }
    const float dmin = h.F32(kDmin), dmax = h.F32(kDmax);
    // Mode 0 is signed in MRC2014; files whose stated range only fits unsigned bytes were
    // written by the older convention.
    if (mode == 0 && std::isfinite(dmin) && std::isfinite(dmax) && dmin >= 0.0f && dmax <= 255.0f &&
        dmax > 127.0f)
        type = SampleType::U8;

    // Step 2: the axis permutation. mapAxis[k] = which of X, Y, Z (0, 1, 2) file axis k
    // (columns, rows, sections) runs along. A header of zeros means the default 1, 2, 3.
    int mapAxis[3];
    int32_t map[3] = {h.I32(kMapc), h.I32(kMapc + 4), h.I32(kMapc + 8)};
    if (map[0] == 0 && map[1] == 0 && map[2] == 0) map[0] = 1, map[1] = 2, map[2] = 3;
    bool seen[3] = {false, false, false};
    for (int k = 0; k < 3; ++k) {
        if (map[k] < 1 || map[k] > 3 || seen[map[k] - 1])
            throw FileError(path, "MAPC/MAPR/MAPS = " + std::to_string(map[0]) + "," +
                                      std::to_string(map[1]) + "," + std::to_string(map[2]) +
                                      " is not a permutation of 1, 2, 3");
        seen[map[k] - 1] = true;
        mapAxis[k] = map[k] - 1;
    }
    glm::ivec3 size{0};
    for (int k = 0; k < 3; ++k) size[mapAxis[k]] = n[k];

    // Step 3: where the voxels are, and that the file holds them.
    const int32_t nsymbt = h.I32(kNsymbt);
    if (nsymbt < 0)
        throw FileError(path, "negative extended header size " + std::to_string(nsymbt));
    const uint64_t dataPos = kHeaderBytes + uint64_t(nsymbt);
    const uint64_t sampleBytes = half ? 2 : SampleBytes(type);
    uint64_t dataBytes = 0;
    if (!CheckedBytes({uint64_t(n[0]), uint64_t(n[1]), uint64_t(n[2]), sampleBytes}, &dataBytes))
        throw FileError(path, "dimensions overflow");
    if (dataPos > v.Size() || dataBytes > v.Size() - dataPos)
        throw FileError(path, "truncated: " + std::to_string(n[0]) + "x" + std::to_string(n[1]) +
                                  "x" + std::to_string(n[2]) + " mode " + std::to_string(mode) +
                                  " data need " + std::to_string(dataBytes) + " bytes at offset " +
                                  std::to_string(dataPos) + ", the file has " +
                                  std::to_string(v.Size()));
    const uint8_t *data = v.Bytes(dataPos, dataBytes, "data");

    // An image stack: sections are MZ-section volumes one after another (time points).
    int frames = 1;
    const int32_t ispg = h.I32(kIspg);
    const int32_t m[3] = {h.I32(kMx), h.I32(kMx + 4), h.I32(kMx + 8)};  // samples along X, Y, Z
    if (ispg == 401 && mapAxis[2] == 2 && m[2] > 0 && m[2] < n[2] && n[2] % m[2] == 0) {
        frames = n[2] / m[2];
        size.z = m[2];
    }

    Dataset dataset;
    DatasetInfo &info = dataset.info;
    info.path = path;
    info.format = "mrc";

    // Step 4: spacing from the cell. CELLA and MX, MY, MZ are given along X, Y, Z.
    glm::dvec3 spacingA(1.0);
    bool calibrated = true;
    for (int a = 0; a < 3; ++a) {
        const float cell = h.F32(kCella + 4 * uint64_t(a));
        if (std::isfinite(cell) && cell > 0.0f && m[a] > 0)
            spacingA[a] = double(cell) / double(m[a]);
        else
            calibrated = false;
    }
    if (calibrated) {
        info.spacing = spacingA * 1e-4;  // angstroms → microns
        info.spacingFromFile = true;
        info.extra.emplace_back("voxel size", FormatDouble(spacingA.x) + " x " +
                                                  FormatDouble(spacingA.y) + " x " +
                                                  FormatDouble(spacingA.z) + " A");
    }

    // Step 5: the voxels, through the permutation: file axis k has stride
    // 1, NX, NX·NY samples; the volume axis it runs along takes that stride.
    AllocateDataset(path, size, 1, frames, half ? SampleType::F32 : type,
                    half ? dataBytes * 2 : dataBytes, &dataset);
    const uint64_t fileStride[3] = {1, uint64_t(n[0]), uint64_t(n[0]) * uint64_t(n[1])};
    SampleStrides strides;
    uint64_t *axisStride[3] = {&strides.x, &strides.y, &strides.z};
    for (int k = 0; k < 3; ++k) *axisStride[mapAxis[k]] = fileStride[k];
    strides.t = uint64_t(size.z) * fileStride[2];
    if (half) {
        const uint64_t count = dataBytes / 2;
        std::vector<float> widened(static_cast<size_t>(count));
        for (uint64_t i = 0; i < count; ++i) {
            const uint8_t *p = data + 2 * i;
            widened[size_t(i)] =
                HalfToFloat(bigEndian ? uint16_t(p[0] << 8 | p[1]) : uint16_t(p[1] << 8 | p[0]));
        }
        ScatterSamples(reinterpret_cast<const uint8_t *>(widened.data()), size_t(count * 4),
                       SampleType::F32, std::endian::native == std::endian::big, strides, &dataset);
    } else {
        ScatterSamples(data, size_t(dataBytes), type, bigEndian, strides, &dataset);
    }

    // Step 6: what `info` shows; float data map through the header's range.
    info.extra.emplace_back("mode", std::to_string(mode) + " (" +
                                        std::string(half ? "float16" : SampleTypeName(type)) + ")");
    info.extra.emplace_back("byte order", bigEndian ? "big-endian" : "little-endian");
    info.extra.emplace_back("axis order", std::string(1, "XYZ"[mapAxis[0]]) + "XYZ"[mapAxis[1]] +
                                              "XYZ"[mapAxis[2]] + " (columns, rows, sections)");
    if (nsymbt > 0) {
        std::string ext = v.String(kExttyp, 4, "header");
        ext.resize(std::strlen(ext.c_str()));
        info.extra.emplace_back("extended header",
                                std::to_string(nsymbt) + " bytes" + (ext.empty() ? "" : " " + ext));
    }
    if (v.String(kMap, 4, "header") == "MAP ")
        info.extra.emplace_back("mrc version", std::to_string(h.I32(kNversion)));
    for (int a = 0; a < 3; ++a) {
        const float angle = h.F32(kCellb + 4 * uint64_t(a));
        if (std::isfinite(angle) && angle != 0.0f && std::fabs(angle - 90.0f) > 1e-3f) {
            info.extra.emplace_back("cell angles", "not orthogonal; shown as a box");
            break;
        }
    }
    if (frames > 1) info.extra.emplace_back("image stack", std::to_string(frames) + " volumes");
    const bool headerRange = std::isfinite(dmin) && std::isfinite(dmax) && dmax > dmin;
    FinishDataset(&dataset, options);
    if (dataset.volumes.front().type == VoxelType::F32 && headerRange &&
        options.rangeMin == options.rangeMax) {
        for (Volume &vol : dataset.volumes) vol.rangeMin = dmin, vol.rangeMax = dmax;
        info.extra.emplace_back(
            "float range", "header DMIN..DMAX " + FormatDouble(dmin) + " .. " + FormatDouble(dmax));
    }
    return dataset;
}

}  // namespace fluoray
