#include "io/slices.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/error.h"
#include "core/text.h"
#include "io/decompress.h"
#include "io/jpeg.h"
#include "io/png.h"
#include "io/samples.h"

namespace fluoray {

namespace {

namespace fs = std::filesystem;

bool IsDigit(char c) {
    return c >= '0' && c <= '9';
}

// The slice extensions, lower case, with the family each belongs to.
const char *SliceFamily(const std::string &fileName) {
    const std::string l = Lower(fileName);
    auto ends = [&](const char *e) {
        const size_t n = std::strlen(e);
        return l.size() > n && l.compare(l.size() - n, n, e) == 0;
    };
    if (ends(".png")) return "png";
    if (ends(".jpg") || ends(".jpeg")) return "jpeg";
    if (ends(".tif") || ends(".tiff")) return "tiff";
    return nullptr;
}

// A printf integer conversion in a pattern: "%d", "%i", "%4d", "%04d".
struct Pattern {
    std::string folder, prefix, suffix;
    int width = 0;  // digits required (0: any count)
};

bool ParsePattern(const std::string &path, Pattern *p) {
    const size_t slash = path.find_last_of('/');
    const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    p->folder = slash == std::string::npos ? "." : path.substr(0, slash + 1);
    const size_t pct = name.find('%');
    if (pct == std::string::npos || name.find('%', pct + 1) != std::string::npos) return false;
    size_t i = pct + 1;
    bool zero = i < name.size() && name[i] == '0';
    int width = 0;
    while (i < name.size() && IsDigit(name[i]) && width < 100)
        width = width * 10 + (name[i++] - '0');
    if (i >= name.size() || (name[i] != 'd' && name[i] != 'i')) return false;
    p->prefix = name.substr(0, pct);
    p->suffix = name.substr(i + 1);
    p->width = zero ? width : 0;
    return true;
}

// The number a file name holds in the pattern's place, or -1.
long MatchPattern(const Pattern &p, const std::string &name) {
    if (name.size() <= p.prefix.size() + p.suffix.size() ||
        name.compare(0, p.prefix.size(), p.prefix))
        return -1;
    if (name.compare(name.size() - p.suffix.size(), p.suffix.size(), p.suffix)) return -1;
    const std::string digits =
        name.substr(p.prefix.size(), name.size() - p.prefix.size() - p.suffix.size());
    if (digits.empty() || digits.size() > 9 || (p.width && int(digits.size()) != p.width))
        return -1;
    for (char c : digits)
        if (!IsDigit(c)) return -1;
    return std::stol(digits);
}

std::vector<std::string> FolderSlices(const std::string &folder) {
    std::map<std::string, std::vector<std::string>> byFamily;
    std::error_code ec;
    for (const fs::directory_entry &e : fs::directory_iterator(folder, ec)) {
        const std::string name = e.path().filename().string();
        if (name.empty() || name[0] == '.' || !e.is_regular_file(ec)) continue;
        if (const char *family = SliceFamily(name)) byFamily[family].push_back(e.path().string());
    }
    if (ec) throw FileError(folder, "cannot list the folder: " + ec.message());
    std::vector<std::string> best;
    for (auto &[family, files] : byFamily)
        if (files.size() > best.size()) best = files;
    std::sort(best.begin(), best.end(),
              [](const std::string &a, const std::string &b) { return NaturalLess(a, b); });
    return best;
}

std::vector<std::string> PatternSlices(const std::string &path, const Pattern &p) {
    std::vector<std::pair<long, std::string>> found;
    std::error_code ec;
    for (const fs::directory_entry &e : fs::directory_iterator(p.folder, ec)) {
        const long n = MatchPattern(p, e.path().filename().string());
        if (n >= 0 && e.is_regular_file(ec)) found.emplace_back(n, e.path().string());
    }
    if (ec) throw FileError(path, "cannot list " + p.folder + ": " + ec.message());
    std::sort(found.begin(), found.end());
    for (size_t i = 1; i < found.size(); ++i)
        if (found[i].first == found[i - 1].first)
            throw FileError(path, found[i - 1].second + " and " + found[i].second +
                                      " hold the same slice number");
    std::vector<std::string> out;
    for (auto &f : found) out.push_back(std::move(f.second));
    return out;
}

std::vector<std::string> ListSlices(const std::string &path) {
    std::ifstream in(path);
    if (!in) throw FileError(path, "cannot open the slice list");
    std::vector<std::string> out;
    std::string line;
    const std::string folder = DirName(path);
    for (int n = 1; std::getline(in, line); ++n) {
        line = Trim(line);
        if (line.empty() || line[0] == '#') continue;
        out.push_back(line[0] == '/' ? line : folder + line);
        if (out.size() > (size_t(1) << 20)) throw FileError(path, "more than 2^20 slices listed");
    }
    return out;
}

bool EndsWithLst(const std::string &path) {
    const std::string l = Lower(path);
    return l.size() > 4 && l.compare(l.size() - 4, 4, ".lst") == 0;
}

}  // namespace

bool IsSliceStackPath(const std::string &path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) return true;
    if (EndsWithLst(path)) return true;
    Pattern p;
    return !fs::exists(path, ec) && ParsePattern(path, &p);
}

std::vector<std::string> FindSlices(const std::string &path) {
    std::error_code ec;
    std::vector<std::string> files;
    Pattern p;
    if (fs::is_directory(path, ec))
        files = FolderSlices(path);
    else if (EndsWithLst(path))
        files = ListSlices(path);
    else if (ParsePattern(path, &p))
        files = PatternSlices(path, p);
    else
        throw FileError(path, "not a folder, slice pattern or .lst list");
    if (files.empty()) throw FileError(path, "no PNG, JPEG or TIFF slices found");
    return files;
}

Dataset ReadPlaneImageFile(const std::string &path, const ReadOptions &options) {
    const std::string format = DetectFormat(path);
    PlaneImage plane;
    if (format == "png")
        plane = ReadPngPlane(path);
    else if (format == "jpeg")
        plane = ReadJpegPlane(path);
    else
        throw FileError(path, "not a PNG or JPEG image");
    Dataset dataset;
    dataset.info.path = path;
    dataset.info.format = format;
    AllocateDataset(path, {plane.width, plane.height, 1}, plane.channels, 1, plane.type,
                    plane.samples.size(), &dataset);
    SampleStrides strides;
    strides.x = uint64_t(plane.channels);
    strides.y = uint64_t(plane.width) * uint64_t(plane.channels);
    strides.c = 1;
    ScatterSamples(plane.samples.data(), plane.samples.size(), plane.type,
                   std::endian::native == std::endian::big, strides, &dataset);
    if (plane.channels == 3) {
        const char *names[3] = {"red", "green", "blue"};
        dataset.info.channelInfo.resize(3);
        for (int c = 0; c < 3; ++c) {
            dataset.info.channelInfo[size_t(c)].name = names[c];
            dataset.info.channelInfo[size_t(c)].color[c] = 1.0f;
            dataset.info.channelInfo[size_t(c)].hasColor = true;
        }
    }
    FinishDataset(&dataset, options);
    return dataset;
}

Dataset ReadSliceStack(const std::string &path, const ReadOptions &options) {
    return ReadSliceFiles(path, FindSlices(path), options);
}

Dataset ReadPlaneGrid(const std::string &name, const std::vector<std::string> &files, int planes,
                      int channels, int frames, const ReadOptions &options, DatasetInfo *first) {
    if (planes < 1 || channels < 1 || frames < 1 ||
        uint64_t(planes) * uint64_t(channels) * uint64_t(frames) != files.size())
        throw FileError(
            name, "a grid of " + std::to_string(planes) + " planes, " + std::to_string(channels) +
                      " channels and " + std::to_string(frames) +
                      " time points needs as many files, not " + std::to_string(files.size()));
    if (files.size() > (size_t(1) << 24)) throw FileError(name, "more than 2^24 plane files");
    ReadOptions one = options;
    one.series = false;
    one.defaultSpacing = false;

    // Step 1: the first file sets the plane; the dataset's size is checked against what
    // the files can hold before it is allocated.
    Dataset head = ReadDataset(files[0], one);
    *first = head.info;
    const DatasetInfo &fi = *first;
    if (fi.size.z != 1 || fi.frames != 1)
        throw FileError(files[0], "a slice must be one 2D plane; this file holds " +
                                      std::to_string(fi.size.z) + " planes and " +
                                      std::to_string(fi.frames) + " time points");
    uint64_t fileBytes = 0;
    for (const std::string &f : files) {
        std::error_code ec;
        const uintmax_t n = fs::file_size(f, ec);
        if (ec) throw FileError(f, "cannot read plane: " + ec.message());
        fileBytes += uint64_t(n);
    }
    Dataset dataset;
    DatasetInfo &info = dataset.info;
    info.path = name;
    info.bitsUsed = fi.bitsUsed;
    const int perFile = fi.channels;
    for (int c = 0; c < channels; ++c)
        info.channelInfo.insert(info.channelInfo.end(), fi.channelInfo.begin(),
                                fi.channelInfo.end());
    const SampleType storage = fi.type == VoxelType::U8    ? SampleType::U8
                               : fi.type == VoxelType::U16 ? SampleType::U16
                                                           : SampleType::F32;
    AllocateDataset(name, {fi.size.x, fi.size.y, planes}, channels * perFile, frames, storage,
                    MaxInflatedBytes(fileBytes), &dataset);

    // Step 2: every file into its plane; each must match the first.
    const size_t planeBytes = size_t(fi.size.x) * size_t(fi.size.y) * VoxelBytes(fi.type);
    for (size_t i = 0; i < files.size(); ++i) {
        Dataset plane = i == 0 ? std::move(head) : ReadDataset(files[i], one);
        const DatasetInfo &si = plane.info;
        if (si.size != glm::ivec3(info.size.x, info.size.y, 1) || si.frames != 1 ||
            si.channels != perFile || si.type != info.type)
            throw FileError(
                files[i], "plane " + std::to_string(i) + " is " + std::to_string(si.size.x) + "x" +
                              std::to_string(si.size.y) + "x" + std::to_string(si.size.z) + ", " +
                              std::to_string(si.channels) + " channel(s) " +
                              VoxelTypeName(si.type) + "; the first is " +
                              std::to_string(info.size.x) + "x" + std::to_string(info.size.y) +
                              "x1, " + std::to_string(perFile) + " channel(s) " +
                              VoxelTypeName(info.type));
        const size_t z = i % size_t(planes), c = (i / size_t(planes)) % size_t(channels),
                     t = i / (size_t(planes) * size_t(channels));
        for (int k = 0; k < perFile; ++k)
            std::memcpy(dataset.At(int(c) * perFile + k, int(t)).bytes.data() + z * planeBytes,
                        plane.At(k, 0).bytes.data(), planeBytes);
    }
    return dataset;
}

Dataset ReadSliceFiles(const std::string &name, const std::vector<std::string> &files,
                       const ReadOptions &options) {
    if (files.empty()) throw FileError(name, "no slices");
    DatasetInfo fi;
    Dataset dataset = ReadPlaneGrid(name, files, int(std::min<size_t>(files.size(), 1 << 24)), 1, 1,
                                    options, &fi);
    DatasetInfo &info = dataset.info;
    info.format = "slices (" + fi.format + ")";

    // Step 3: spacing: the options', else the first slice's x/y calibration.
    bool xy = false;
    for (const auto &[k, v] : fi.extra)
        if (k == "calibrated" && v.find("xy") != std::string::npos) xy = true;
    if (fi.spacingFromFile) xy = true;
    glm::dvec3 s(1.0);
    if (xy) s.x = fi.spacing.x, s.y = fi.spacing.y;
    const bool given[3] = {options.spacing.x > 0.0, options.spacing.y > 0.0,
                           options.spacing.z > 0.0};
    for (int a = 0; a < 3; ++a)
        if (given[a]) s[a] = options.spacing[a];
    info.spacing = s;
    info.unit = xy && !fi.unit.empty() ? fi.unit : "um";
    const bool xyKnown = xy || (given[0] && given[1]);
    info.spacingFromFile = xyKnown && given[2];
    info.extra.emplace_back("calibrated", std::string(xyKnown ? "xy" : "") + (given[2] ? "z" : ""));
    info.extra.emplace_back("slices", std::to_string(files.size()));
    info.extra.emplace_back("first slice", files.front());
    info.extra.emplace_back("last slice", files.back());
    FinishDataset(&dataset, options);
    return dataset;
}

}  // namespace fluoray
