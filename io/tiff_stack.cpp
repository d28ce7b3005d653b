// ReadTiffStack: a multipage TIFF as a Dataset. Plain stacks are one z slice per page;
// ImageJ hyperstacks say in their ImageDescription how pages map to channels, slices and
// frames ("ImageJ=1.54f\nimages=180\nchannels=2\nslices=45\nframes=2\n...", pages in
// C-fastest, then Z, then T order).
//
// Calibration, stated once:
// - x/y spacing is 1/XResolution (pixels per unit → unit per pixel). With an ImageJ unit=
//   the spacing is in that unit whatever ResolutionUnit says (ImageJ pairs them itself).
//   Without one, ResolutionUnit CENTIMETER is converted to microns and NONE is taken as
//   microns; INCH (the 72-dpi default of many writers) and a resolution of 1/1 mean "no
//   calibration".
// - z spacing is ImageJ's spacing=.
// - Uncalibrated axes get 1.0. DatasetInfo::spacingFromFile is true only when every axis
//   that matters (z only when there is more than one slice) came from the file; the
//   renderer applies the spec's default (1, 1, 3) otherwise. extra["calibrated"] names
//   the axes that did.
//
// Sample types: 8-bit → u8, 16-bit → u16 (signed data offset by 128 / 32768 so the order
// of values is kept), 32/64-bit float and 32-bit integers → f32. Palette pages are read
// as their raw indices, never through the colour map.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>

#include "core/error.h"
#include "core/math.h"
#include "io/plane_copy.h"
#include "io/samples.h"
#include "io/tiff.h"
#include "io/tiff_calibration.h"

namespace fluoray {

namespace {

// The most decoded voxel bytes one stack may have: beyond this a file is refused rather
// than allowed to exhaust the machine (24 GiB).
constexpr uint64_t kMaxStackBytes = uint64_t(16) << 30;

struct ImageJInfo {
    bool present = false;
    std::string version;
    std::map<std::string, std::string> values;

    bool Has(const std::string &key) const { return values.count(key) != 0; }
    // A number, or `fallback` when missing or not a finite number.
    double Number(const std::string &key, double fallback) const {
        auto it = values.find(key);
        if (it == values.end()) return fallback;
        char *end = nullptr;
        double v = std::strtod(it->second.c_str(), &end);
        if (end == it->second.c_str() || !std::isfinite(v)) return fallback;
        return v;
    }
};

ImageJInfo ParseImageJ(const std::string &description) {
    ImageJInfo info;
    if (description.rfind("ImageJ=", 0) != 0) return info;
    info.present = true;
    size_t start = 0;
    while (start < description.size()) {
        size_t end = description.find('\n', start);
        if (end == std::string::npos) end = description.size();
        std::string line = description.substr(start, end - start);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        size_t eq = line.find('=');
        if (eq != std::string::npos) info.values[line.substr(0, eq)] = line.substr(eq + 1);
        start = end + 1;
    }
    info.version = info.values["ImageJ"];
    return info;
}

VoxelType TypeOf(const TiffPageInfo &p, const std::string &path) {
    const bool isFloat = p.sampleFormat == 3;
    if (p.bitsPerSample == 8 && !isFloat) return VoxelType::U8;
    if (p.bitsPerSample == 16 && !isFloat) return VoxelType::U16;
    if (p.bitsPerSample == 32 || (p.bitsPerSample == 64 && isFloat)) return VoxelType::F32;
    throw FileError(path, "unsupported sample type: " + std::to_string(p.bitsPerSample) + "-bit " +
                              (isFloat ? "float" : "integer"));
}

// Converts one plane of `pixels` samples per channel from the page's sample type to the
// volume's, for sample s of spp interleaved samples.
void ConvertPlane(const uint8_t *src, const TiffPageInfo &p, size_t s, size_t pixels,
                  Volume *volume, size_t z) {
    const size_t spp = size_t(p.samplesPerPixel);
    const size_t plane = pixels;
    const bool isSigned = p.sampleFormat == 2, isFloat = p.sampleFormat == 3;
    auto load = [&](size_t i, auto zero) {
        decltype(zero) v;
        std::memcpy(&v, src + (i * spp + s) * sizeof v, sizeof v);
        return v;
    };
    switch (volume->type) {
        case VoxelType::U8: {
            uint8_t *d = volume->Data<uint8_t>() + z * plane;
            for (size_t i = 0; i < pixels; ++i) {
                uint8_t v = load(i, uint8_t(0));
                d[i] = isSigned ? uint8_t(v ^ 0x80) : v;  // int8 + 128
            }
            break;
        }
        case VoxelType::U16: {
            uint16_t *d = volume->Data<uint16_t>() + z * plane;
            for (size_t i = 0; i < pixels; ++i) {
                uint16_t v = load(i, uint16_t(0));
                d[i] = isSigned ? uint16_t(v ^ 0x8000) : v;  // int16 + 32768
            }
            break;
        }
        case VoxelType::F32: {
            float *d = volume->Data<float>() + z * plane;
            for (size_t i = 0; i < pixels; ++i) {
                if (p.bitsPerSample == 64)
                    d[i] = float(load(i, double(0)));
                else if (isFloat)
                    d[i] = load(i, float(0));
                else if (isSigned)
                    d[i] = float(load(i, int32_t(0)));
                else
                    d[i] = float(load(i, uint32_t(0)));
            }
            break;
        }
    }
}

void SwapSamples(uint8_t *data, size_t bytes, size_t sampleBytes) {
    if (sampleBytes < 2) return;
    for (size_t i = 0; i + sampleBytes <= bytes; i += sampleBytes)
        std::reverse(data + i, data + i + sampleBytes);
}

bool HostBigEndian() {
    const uint16_t one = 1;
    uint8_t b;
    std::memcpy(&b, &one, 1);
    return b == 0;
}

// The fast route (io/span_reader.h): where each image's bytes lie in the file when they
// are stored exactly as the volumes hold them (see AppendPageSpans; ImageJ's contiguous
// images likewise); false otherwise. Image k is plane z of volume (c, t) as in step 5.
bool StackSpans(const TiffFile &file, const std::vector<int> &pages, uint64_t images, uint64_t nc,
                uint64_t nz, int channels, bool contiguous, uint64_t contiguousStart,
                uint64_t pageBytes, std::vector<FileSpan> *spans) {
    const TiffPageInfo &first = file.Page(pages[0]);
    const bool stored = first.sampleFormat == 1
                            ? first.bitsPerSample <= 16
                            : first.sampleFormat == 3 && first.bitsPerSample == 32;
    if (file.InMemory() || first.samplesPerPixel != 1 || !stored ||
        (first.bitsPerSample > 8 && file.BigEndian() != HostBigEndian()))
        return false;
    for (uint64_t k = 0; k < images; ++k) {
        const uint64_t ci = k % nc, z = (k / nc) % nz, t = k / (nc * nz);
        const size_t volume = size_t(t) * size_t(channels) + size_t(ci);
        if (contiguous)
            spans->push_back({contiguousStart + k * pageBytes, pageBytes, volume, z * pageBytes});
        else if (!AppendPageSpans(file, pages[size_t(k)], 0, volume, z * pageBytes, spans))
            return false;
    }
    return true;
}

}  // namespace

Dataset ReadTiffStack(const std::string &path, const ReadOptions &options) {
    TiffFile file(path);
    return ReadTiffStack(file, options);
}

Dataset ReadTiffStack(const TiffFile &file, const ReadOptions &options) {
    const std::string &path = file.Name();
    // 1. The pages that are slices: reduced-resolution copies (thumbnails) are skipped.
    std::vector<int> pages;
    for (int i = 0; i < file.PageCount(); ++i)
        if (!(file.Page(i).subfileType & 1)) pages.push_back(i);
    if (pages.empty()) throw FileError(path, "no full-resolution page");
    const TiffPageInfo &first = file.Page(pages[0]);
    const VoxelType type = TypeOf(first, path);
    for (int i : pages) {
        const TiffPageInfo &p = file.Page(i);
        if (p.width != first.width || p.height != first.height ||
            p.bitsPerSample != first.bitsPerSample || p.samplesPerPixel != first.samplesPerPixel ||
            p.sampleFormat != first.sampleFormat)
            throw FileError(
                path, "page " + std::to_string(i) + " (" + std::to_string(p.width) + "x" +
                          std::to_string(p.height) + ", " + std::to_string(p.bitsPerSample) +
                          "-bit) differs from page " + std::to_string(pages[0]) + " (" +
                          std::to_string(first.width) + "x" + std::to_string(first.height) + ", " +
                          std::to_string(first.bitsPerSample) + "-bit)");
    }

    // 2. The layout: channels, slices, frames.
    const ImageJInfo ij = ParseImageJ(first.imageDescription);
    uint64_t images = pages.size(), nc = 1, nz = pages.size(), nt = 1;
    if (ij.present) {
        auto count = [&](const std::string &key, double fallback) -> uint64_t {
            double v = ij.Number(key, fallback);
            if (!(v >= 1.0 && v <= 1e9) || v != std::floor(v))
                throw FileError(path, "ImageJ description: bad " + key + "=" + ij.values.at(key));
            return uint64_t(v);
        };
        images = count("images", double(pages.size()));
        nc = count("channels", 1);
        nt = count("frames", 1);
        nz = ij.Has("slices") ? count("slices", 1) : std::max<uint64_t>(1, images / (nc * nt));
        if (nc * nz * nt != images)
            throw FileError(path, "ImageJ description: channels=" + std::to_string(nc) +
                                      " × slices=" + std::to_string(nz) +
                                      " × frames=" + std::to_string(nt) +
                                      " is not images=" + std::to_string(images));
    }
    const uint64_t spp = uint64_t(first.samplesPerPixel);
    const uint64_t channels = nc * spp;
    const size_t sampleBytes = size_t(first.bitsPerSample / 8);
    uint64_t pageBytes = 0, stackBytes = 0;
    if (!CheckedProduct(uint64_t(first.width), uint64_t(first.height), spp, sampleBytes,
                        &pageBytes) ||
        !CheckedProduct(uint64_t(first.width), uint64_t(first.height), images,
                        spp * VoxelBytes(type), &stackBytes) ||
        stackBytes > kMaxStackBytes) {
        throw FileError(path, "stack of " + std::to_string(first.width) + "x" +
                                  std::to_string(first.height) + "x" + std::to_string(images) +
                                  " images is larger than the " +
                                  std::to_string(kMaxStackBytes >> 30) + " GiB limit");
    }

    // 3. Where each image's bytes are, checked against the file before allocating: pages,
    //    or (ImageJ files over 4 GB) images stored back to back after the first page's.
    bool contiguous = false;
    uint64_t contiguousStart = 0;
    if (images <= pages.size()) {
        for (uint64_t k = 0; k < images; ++k) file.CheckPageData(pages[size_t(k)]);
    } else {
        std::string claim = "ImageJ description claims images=" + std::to_string(images) +
                            " but the file has " + std::to_string(pages.size()) + " pages";
        const TiffPageInfo &p = first;
        bool layoutOk = ij.present && p.compression == 1 && !p.tiled &&
                        (p.planarConfig == 1 || spp == 1) && !p.chunkOffsets.empty();
        uint64_t run = 0;
        for (size_t i = 0; layoutOk && i < p.chunkOffsets.size(); ++i) {
            if (p.chunkOffsets[i] != p.chunkOffsets[0] + run) layoutOk = false;
            run += p.chunkByteCounts[i];
        }
        if (!layoutOk || run < pageBytes)
            throw FileError(path, claim + " and its data are not stored contiguously");
        contiguousStart = p.chunkOffsets[0];
        uint64_t span = 0;
        if (!CheckedProduct(pageBytes, images, 1, 1, &span) || contiguousStart > file.FileSize() ||
            span > file.FileSize() - contiguousStart)
            throw FileError(path, "truncated: " + claim + ", and " + std::to_string(images) +
                                      " contiguous images of " + std::to_string(pageBytes) +
                                      " bytes would end past the end of the file (" +
                                      std::to_string(file.FileSize()) + " bytes)");
        if (pages.size() > 1 && file.Page(pages[1]).chunkOffsets.size() > 0 &&
            file.Page(pages[1]).chunkOffsets[0] != contiguousStart + pageBytes)
            throw FileError(path, claim + " and page 1 is not where image 1 would be");
        contiguous = true;
    }

    // 4. Calibration (see the file comment).
    DatasetInfo info;
    info.path = path;
    info.format = ij.present ? "imagej-tiff" : "tiff";
    info.size = glm::ivec3(first.width, first.height, int(nz));
    info.channels = int(channels);
    info.frames = int(nt);
    info.type = type;
    info.bitsUsed = 0;
    std::string unit = ij.Has("unit") ? NormalizeUnit(ij.values.at("unit")) : "um";
    bool xyCal = false, zCal = false;
    glm::dvec3 spacing(1.0);
    if (Calibrated(first.xResolution) && Calibrated(first.yResolution)) {
        if (ij.Has("unit") && !(first.resolutionUnit == 2 && first.xResolution == 72.0)) {
            spacing.x = 1.0 / first.xResolution, spacing.y = 1.0 / first.yResolution;
            xyCal = true;
        } else if (!ij.Has("unit") && first.resolutionUnit == 3) {  // CENTIMETER
            spacing.x = 1e4 / first.xResolution, spacing.y = 1e4 / first.yResolution;
            xyCal = true, unit = "um";
        } else if (!ij.Has("unit") && first.resolutionUnit == 1) {  // NONE
            spacing.x = 1.0 / first.xResolution, spacing.y = 1.0 / first.yResolution;
            xyCal = true;
        }
    }
    double dz = ij.Number("spacing", 0.0);
    if (dz > 0.0) spacing.z = dz, zCal = true;
    info.spacing = spacing;
    info.unit = unit;
    info.spacingFromFile = xyCal && (zCal || nz == 1);
    info.channelInfo.assign(size_t(channels), ChannelInfo{});
    info.extra.push_back({"pages", std::to_string(file.PageCount())});
    info.extra.push_back({"calibrated", std::string(xyCal ? "xy" : "") + (zCal ? "z" : "")});
    if (ij.present) info.extra.push_back({"imagej", ij.version});
    if (first.photometric == 3) info.extra.push_back({"photometric", "palette (raw indices)"});
    if (first.sampleFormat == 2)
        info.extra.push_back(
            {"signed", "values offset by " + std::string(sampleBytes == 1 ? "128" : "32768")});
    if (contiguous) info.extra.push_back({"layout", "contiguous images after page 0"});

    // 5. Allocate (every plane is written below, so without the zero fill) and read:
    //    straight from the file when the bytes are stored as the volumes hold them, else
    //    image by image through libtiff.
    Dataset data;
    data.info = info;
    data.volumes.reserve(size_t(channels * nt));
    for (uint64_t t = 0; t < nt; ++t)
        for (uint64_t c = 0; c < channels; ++c)
            data.volumes.push_back(UninitializedVolume(info.size, type, spacing, unit));
    std::vector<FileSpan> spans;
    const bool direct = StackSpans(file, pages, images, nc, nz, int(channels), contiguous,
                                   contiguousStart, pageBytes, &spans);
    if (direct) {
        ReadSpans(path, spans, &data);
    } else {
        const size_t pixels = size_t(first.width) * size_t(first.height);
        std::vector<uint8_t> buffer(static_cast<size_t>(pageBytes));
        const bool swap = contiguous && file.BigEndian() != HostBigEndian();
        for (uint64_t k = 0; k < images; ++k) {
            if (contiguous) {
                if (!file.ReadBytes(contiguousStart + k * pageBytes, buffer.data(), buffer.size()))
                    throw FileError(path, "truncated: image " + std::to_string(k) +
                                              " ends past the end of the file");
                if (swap) SwapSamples(buffer.data(), buffer.size(), sampleBytes);
            } else {
                file.ReadPage(pages[size_t(k)], buffer.data(), buffer.size());
            }
            const uint64_t ci = k % nc, z = (k / nc) % nz, t = k / (nc * nz);
            for (uint64_t s = 0; s < spp; ++s)
                ConvertPlane(buffer.data(), first, size_t(s), pixels,
                             &data.At(int(ci * spp + s), int(t)), size_t(z));
        }
    }

    // 6. Value ranges.
    const ImageJMaximum headerMax = ImageJMaximumOf(ij.values, ij.Number("max", 0.0));
    for (Volume &v : data.volumes) {
        if (!direct || type == VoxelType::F32) v.ComputeRange();  // ReadSpans measured u8/u16
        if (type == VoxelType::U16 && headerMax.value > 0.0f)
            v.headerMax = headerMax.value, v.headerMaxHolds = headerMax.holds;
        if (type == VoxelType::F32) {
            bool given = options.rangeMin != options.rangeMax;
            v.rangeMin = given ? options.rangeMin : v.dataMin;
            v.rangeMax = given ? options.rangeMax : v.dataMax;
        }
    }
    return data;
}

}  // namespace fluoray
