#include "io/tiff_frames.h"

#include <cmath>
#include <cstring>
#include <map>

#include "core/error.h"
#include "io/tiff_calibration.h"

namespace fluoray {

namespace {

// ImageJ's "key=value" lines (the same parse as tiff_stack.cpp).
std::map<std::string, std::string> ParseImageJ(const std::string &description, bool *present) {
    std::map<std::string, std::string> values;
    *present = description.rfind("ImageJ=", 0) == 0;
    if (!*present) return values;
    size_t start = 0;
    while (start < description.size()) {
        size_t end = description.find('\n', start);
        if (end == std::string::npos) end = description.size();
        std::string line = description.substr(start, end - start);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        size_t eq = line.find('=');
        if (eq != std::string::npos) values[line.substr(0, eq)] = line.substr(eq + 1);
        start = end + 1;
    }
    return values;
}

double Number(const std::map<std::string, std::string> &values, const std::string &key,
              double fallback) {
    auto it = values.find(key);
    if (it == values.end()) return fallback;
    char *end = nullptr;
    double v = std::strtod(it->second.c_str(), &end);
    if (end == it->second.c_str() || !std::isfinite(v)) return fallback;
    return v;
}

}  // namespace

bool ReadTiffFrameLayout(const TiffFile &file, TiffFrameLayout *out) {
    const std::string &path = file.Name();
    TiffFrameLayout l;
    // 1. Full-resolution pages, all alike, of a sample type this reader converts by copy.
    for (int i = 0; i < file.PageCount(); ++i)
        if (!(file.Page(i).subfileType & 1)) l.pages.push_back(i);
    if (l.pages.empty()) return false;
    const TiffPageInfo &first = file.Page(l.pages[0]);
    VoxelType type;
    if (first.sampleFormat == 1 && first.bitsPerSample == 8)
        type = VoxelType::U8;
    else if (first.sampleFormat == 1 && first.bitsPerSample == 16)
        type = VoxelType::U16;
    else if (first.sampleFormat == 3 && first.bitsPerSample == 32)
        type = VoxelType::F32;
    else
        return false;
    if (first.samplesPerPixel != 1) return false;
    for (int i : l.pages) {
        const TiffPageInfo &p = file.Page(i);
        if (p.width != first.width || p.height != first.height ||
            p.bitsPerSample != first.bitsPerSample || p.samplesPerPixel != 1 ||
            p.sampleFormat != first.sampleFormat)
            return false;  // ReadTiffStack reports the mismatch in its own words
    }

    // 2. Channels, slices, frames.
    bool ij = false;
    const auto values = ParseImageJ(first.imageDescription, &ij);
    uint64_t images = l.pages.size(), nc = 1, nz = l.pages.size(), nt = 1;
    if (ij) {
        auto count = [&](const std::string &key, double fallback) -> uint64_t {
            double v = Number(values, key, fallback);
            if (!(v >= 1.0 && v <= 1e9) || v != std::floor(v)) return 0;
            return uint64_t(v);
        };
        images = count("images", double(l.pages.size()));
        nc = count("channels", 1);
        nt = count("frames", 1);
        nz = values.count("slices") ? count("slices", 1)
                                    : (nc && nt ? std::max<uint64_t>(1, images / (nc * nt)) : 0);
        if (!images || !nc || !nt || !nz || nc * nz * nt != images) return false;
    }
    if (images > l.pages.size()) return false;  // contiguous layout: ReadTiffStack's job
    l.nc = int(nc), l.nz = int(nz), l.nt = int(nt);

    // 3. Calibration, by tiff_stack.cpp's rules (see its file comment).
    DatasetInfo &info = l.info;
    info.path = path;
    info.format = ij ? "imagej-tiff" : "tiff";
    info.size = glm::ivec3(first.width, first.height, int(nz));
    info.channels = int(nc);
    info.frames = int(nt);
    info.type = type;
    const bool hasUnit = values.count("unit") != 0;
    std::string unit = hasUnit ? NormalizeUnit(values.at("unit")) : "um";
    bool xyCal = false, zCal = false;
    glm::dvec3 spacing(1.0);
    if (Calibrated(first.xResolution) && Calibrated(first.yResolution)) {
        if (hasUnit && !(first.resolutionUnit == 2 && first.xResolution == 72.0)) {
            spacing.x = 1.0 / first.xResolution, spacing.y = 1.0 / first.yResolution;
            xyCal = true;
        } else if (!hasUnit && first.resolutionUnit == 3) {
            spacing.x = 1e4 / first.xResolution, spacing.y = 1e4 / first.yResolution;
            xyCal = true, unit = "um";
        } else if (!hasUnit && first.resolutionUnit == 1) {
            spacing.x = 1.0 / first.xResolution, spacing.y = 1.0 / first.yResolution;
            xyCal = true;
        }
    }
    double dz = Number(values, "spacing", 0.0);
    if (dz > 0.0) spacing.z = dz, zCal = true;
    info.spacing = spacing;
    info.unit = unit;
    info.spacingFromFile = xyCal && (zCal || nz == 1);
    info.channelInfo.assign(size_t(nc), ChannelInfo{});
    info.extra.push_back({"pages", std::to_string(file.PageCount())});
    info.extra.push_back({"calibrated", std::string(xyCal ? "xy" : "") + (zCal ? "z" : "")});
    if (ij) info.extra.push_back({"imagej", values.count("ImageJ") ? values.at("ImageJ") : ""});
    if (type == VoxelType::U16) {
        const ImageJMaximum m = ImageJMaximumOf(values, Number(values, "max", 0.0));
        l.headerMax = m.value, l.headerMaxHolds = m.holds;
    }
    *out = std::move(l);
    return true;
}

std::vector<Volume> ReadTiffFrame(const TiffFile &file, const TiffFrameLayout &l, int t,
                                  const ReadOptions &options) {
    const DatasetInfo &info = l.info;
    if (t < 0 || t >= l.nt)
        throw FileError(file.Name(), "time point " + std::to_string(t) + " does not exist (" +
                                         std::to_string(l.nt) + " time points)");
    // Check every page of this time point before allocating (the file must justify it).
    const size_t perFrame = size_t(l.nc) * size_t(l.nz), first = size_t(t) * perFrame;
    for (size_t k = 0; k < perFrame; ++k) file.CheckPageData(l.pages[first + k]);
    std::vector<Volume> volumes;
    volumes.reserve(size_t(l.nc));
    for (int c = 0; c < l.nc; ++c)
        volumes.emplace_back(info.size, info.type, info.spacing, info.unit);
    const size_t planeBytes = size_t(info.size.x) * size_t(info.size.y) * VoxelBytes(info.type);
    for (size_t k = 0; k < perFrame; ++k) {
        const size_t c = k % size_t(l.nc), z = k / size_t(l.nc);
        // ReadPage gives host byte order, and the sample types taken here are stored as
        // they are: the plane goes straight into the volume.
        file.ReadPage(l.pages[first + k], volumes[c].bytes.data() + z * planeBytes, planeBytes);
    }
    for (Volume &v : volumes) {
        v.ComputeRange();
        if (info.type == VoxelType::U16)
            v.headerMax = l.headerMax, v.headerMaxHolds = l.headerMaxHolds;
        if (info.type == VoxelType::F32) {
            bool given = options.rangeMin != options.rangeMax;
            v.rangeMin = given ? options.rangeMin : v.dataMin;
            v.rangeMax = given ? options.rangeMax : v.dataMax;
        }
    }
    return volumes;
}

}  // namespace fluoray
