#include "io/plane_copy.h"
#include "core/error.h"
#include "io/samples.h"

#include <algorithm>
#include <bit>

namespace fluoray {

SampleType TiffSampleType(const TiffFile &file, int page) {
    const TiffPageInfo &p = file.Page(page);
    const int bits = p.bitsPerSample, format = p.sampleFormat;
    if (format == 3 && bits == 32) return SampleType::F32;
    if (format == 3 && bits == 64) return SampleType::F64;
    const bool isSigned = format == 2;
    switch (bits) {
        case 8:
            return isSigned ? SampleType::I8 : SampleType::U8;
        case 16:
            return isSigned ? SampleType::I16 : SampleType::U16;
        case 32:
            return isSigned ? SampleType::I32 : SampleType::U32;
        case 64:
            return isSigned ? SampleType::I64 : SampleType::U64;
        default:
            break;
    }
    throw FileError(file.Name(), "page " + std::to_string(page) + ": " + std::to_string(bits) +
                                     "-bit samples (format " + std::to_string(format) +
                                     ") not supported");
}

void DecodeTiffPage(const TiffFile &file, int page, std::vector<uint8_t> *scratch) {
    const TiffPageInfo &p = file.Page(page);
    file.CheckPageData(page);
    uint64_t bytes;
    if (!CheckedBytes({uint64_t(p.width), uint64_t(p.height), uint64_t(p.samplesPerPixel),
                       uint64_t(p.bitsPerSample / 8)},
                      &bytes))
        throw FileError(file.Name(), "page " + std::to_string(page) + " size overflows");
    scratch->resize(size_t(bytes));
    file.ReadPage(page, scratch->data(), scratch->size());
}

void CopyPageSample(const TiffFile &file, int page, const std::vector<uint8_t> &pixels, int sample,
                    Volume *dst, int z) {
    const TiffPageInfo &p = file.Page(page);
    if (p.width != dst->size.x || p.height != dst->size.y)
        throw FileError(file.Name(), "page " + std::to_string(page) + " is " +
                                         std::to_string(p.width) + "x" + std::to_string(p.height) +
                                         ", the image " + std::to_string(dst->size.x) + "x" +
                                         std::to_string(dst->size.y));
    if (sample < 0 || sample >= p.samplesPerPixel || z < 0 || z >= dst->size.z)
        throw FileError(file.Name(), "page " + std::to_string(page) + ": sample " +
                                         std::to_string(sample) + " / plane " + std::to_string(z) +
                                         " out of range");
    const SampleType type = TiffSampleType(file, page);
    const size_t sb = SampleBytes(type), pixelBytes = sb * size_t(p.samplesPerPixel);
    // ReadPage gives host order; ConvertSamples swaps when told "big endian" on a little
    // endian host, so say "native".
    const bool native = std::endian::native == std::endian::big;
    ConvertSamples(pixels.data() + size_t(sample) * sb, type, native,
                   size_t(p.width) * size_t(p.height), pixelBytes, dst, dst->Index(0, 0, z));
}

bool AppendPageSpans(const TiffFile &file, int page, int sample, size_t volume, uint64_t at,
                     std::vector<FileSpan> *spans) {
    const TiffPageInfo &p = file.Page(page);
    const bool stored = p.sampleFormat == 1 ? (p.bitsPerSample == 8 || p.bitsPerSample == 16)
                                            : p.sampleFormat == 3 && p.bitsPerSample == 32;
    const bool separate = p.samplesPerPixel == 1 || p.planarConfig == 2;
    if (file.InMemory() || !stored || !separate || p.compression != 1 || p.tiled ||
        p.fillOrder != 1 || p.rowsPerStrip <= 0 || sample < 0 || sample >= p.samplesPerPixel ||
        (p.bitsPerSample > 8 && file.BigEndian() != (std::endian::native == std::endian::big)))
        return false;
    const uint64_t rps = uint64_t(p.rowsPerStrip), h = uint64_t(p.height);
    const uint64_t rowBytes = uint64_t(p.width) * uint64_t(p.bitsPerSample / 8);
    const uint64_t strips = (h + rps - 1) / rps, first = uint64_t(sample) * strips;
    if (p.chunkOffsets.size() < first + strips) return false;
    const size_t mark = spans->size();
    for (uint64_t s = 0; s < strips; ++s) {
        const uint64_t rows = std::min(rps, h - s * rps), bytes = rows * rowBytes;
        if (p.chunkByteCounts[size_t(first + s)] < bytes) {
            spans->resize(mark);
            return false;
        }
        spans->push_back(
            {p.chunkOffsets[size_t(first + s)], bytes, volume, at + s * rps * rowBytes});
    }
    return true;
}

}  // namespace fluoray
