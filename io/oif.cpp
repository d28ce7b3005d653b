#include "io/oif.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/error.h"
#include "core/text.h"
#include "io/decompress.h"
#include "io/file_bytes.h"
#include "io/plane_copy.h"
#include "io/samples.h"

namespace fluoray {

OifTiff::~OifTiff() = default;

IniSections ParseOlympusIni(const std::vector<uint8_t> &bytes) {
    // Step 1: text as UTF-8 (UTF-16LE when a BOM or a zero second byte says so; the
    // settings are ASCII in practice, others become '?').
    std::string text;
    size_t start = 0;
    bool utf16 = bytes.size() >= 2 && ((bytes[0] == 0xFF && bytes[1] == 0xFE) || bytes[1] == 0);
    if (utf16) {
        if (bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xFE) start = 2;
        for (size_t i = start; i + 1 < bytes.size(); i += 2) {
            uint32_t c = uint32_t(bytes[i]) | uint32_t(bytes[i + 1]) << 8;
            if (c < 0x80)
                text += char(c);
            else if (c == 0xB5 || c == 0x3BC)
                text += "\xc2\xb5";
            else
                text += '?';
        }
    } else {
        if (bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF)
            start = 3;
        text.assign(bytes.begin() + long(start), bytes.end());
    }
    // Step 2: [section] and key=value lines.
    IniSections ini;
    std::string section;
    size_t pos = 0;
    while (pos < text.size()) {
        size_t eol = text.find('\n', pos);
        if (eol == std::string::npos) eol = text.size();
        std::string line = Trim(text.substr(pos, eol - pos));
        pos = eol + 1;
        if (line.empty()) continue;
        if (line.front() == '[' && line.back() == ']') {
            section = line.substr(1, line.size() - 2);
            continue;
        }
        size_t eq = line.find('=');
        if (eq == std::string::npos) continue;
        std::string value = Trim(line.substr(eq + 1));
        if (value.size() >= 2 && value.front() == '"' && value.back() == '"')
            value = value.substr(1, value.size() - 2);
        ini[section][Trim(line.substr(0, eq))] = value;
    }
    return ini;
}

namespace {

std::string Get(const IniSections &ini, const std::string &section, const std::string &key) {
    auto s = ini.find(section);
    if (s == ini.end()) return "";
    auto k = s->second.find(key);
    return k == s->second.end() ? "" : k->second;
}

double GetDouble(const IniSections &ini, const std::string &section, const std::string &key) {
    double d;
    return ParseDouble(Get(ini, section, key), &d) ? d : 0.0;
}

// "s_C001Z002T003.tif" → {C:1, Z:2, T:3}; false for other names (LUTs, thumbnails).
bool ParsePlaneName(const std::string &name, std::map<char, long> *axes) {
    std::string base = BaseName(name);
    std::string lower = Lower(base);
    if (lower.size() < 7 || lower.compare(0, 2, "s_") != 0 ||
        lower.compare(lower.size() - 4, 4, ".tif") != 0)
        return false;
    std::string mid = base.substr(2, base.size() - 6);
    for (size_t i = 0; i < mid.size();) {
        char a = mid[i++];
        if (!std::isalpha(static_cast<unsigned char>(a))) return false;
        size_t j = i;
        while (j < mid.size() && std::isdigit(static_cast<unsigned char>(mid[j])) && j - i < 9) ++j;
        if (j == i) return false;
        (*axes)[char(std::toupper(a))] = std::stol(mid.substr(i, j - i));
        i = j;
    }
    return !axes->empty();
}

}  // namespace

Dataset ReadOifContent(const std::string &path, const std::string &format, const IniSections &ini,
                       const std::vector<std::string> &tiffNames,
                       const std::function<std::unique_ptr<OifTiff>(const std::string &)> &open,
                       const ReadOptions &options) {
    // Step 1: the plane files and their C, Z, T indices.
    struct PlaneFile {
        std::string name;
        long c = 1, z = 1, t = 1;
    };
    std::vector<PlaneFile> files;
    std::set<long> cs, zs, ts;
    for (const std::string &n : tiffNames) {
        std::map<char, long> axes;
        if (!ParsePlaneName(n, &axes)) continue;
        PlaneFile f{n};
        for (auto &[a, v] : axes) {
            if (a == 'C')
                f.c = v;
            else if (a == 'Z')
                f.z = v;
            else if (a == 'T')
                f.t = v;
            else if (v != 1)
                goto skip;  // other axes (lambda, ...): first index only
        }
        files.push_back(f);
        cs.insert(f.c), zs.insert(f.z), ts.insert(f.t);
    skip:;
    }
    if (files.empty()) throw FileError(path, "no s_C###.tif image files");
    std::map<std::tuple<long, long, long>, std::string> grid;
    for (const PlaneFile &f : files) grid[{f.c, f.z, f.t}] = f.name;
    for (long c : cs)
        for (long z : zs)
            for (long t : ts)
                if (!grid.count({c, z, t}))
                    throw FileError(path, "image file missing for C" + std::to_string(c) + " Z" +
                                              std::to_string(z) + " T" + std::to_string(t));

    // Step 2: calibration from the axis sections.
    Dataset dataset;
    DatasetInfo &info = dataset.info;
    info.path = path;
    info.format = format;
    for (int i = 0; i < 16; ++i) {
        std::string s = "Axis " + std::to_string(i) + " Parameters Common";
        std::string code = Get(ini, s, "AxisCode");
        int axis = code == "X" ? 0 : code == "Y" ? 1 : code == "Z" ? 2 : -1;
        if (axis < 0) continue;
        double n = GetDouble(ini, s, "MaxSize");
        double range =
            std::fabs(GetDouble(ini, s, "EndPosition") - GetDouble(ini, s, "StartPosition"));
        double step = axis < 2 ? (n > 0 ? range / n : 0.0)
                               : (GetDouble(ini, s, "Interval") > 0 ? GetDouble(ini, s, "Interval")
                                  : n > 1                           ? range / (n - 1)
                                                                    : 0.0);
        double scale = 1.0;
        if (!ToMicrons(Get(ini, s, "UnitName"), &scale)) scale = 1.0;
        if (step > 0.0 && std::isfinite(step) && (axis < 2 || zs.size() > 1)) {
            info.spacing[axis] = step * scale;
            info.spacingFromFile = true;
        }
    }
    int bits = int(GetDouble(ini, "Reference Image Parameter", "ValidBitCounts"));

    // Step 3: open the first plane for size and type, then read every plane.
    std::unique_ptr<OifTiff> first = open(files[0].name);
    const TiffPageInfo &p0 = first->file->Page(0);
    const SampleType type = TiffSampleType(*first->file, 0);
    if (type == SampleType::U16 && bits > 0 && bits < 16) info.bitsUsed = bits;
    uint64_t budget = MaxInflatedBytes(first->file->FileSize()) * files.size();
    AllocateDataset(path, glm::ivec3(p0.width, p0.height, int(zs.size())), int(cs.size()),
                    int(ts.size()), type, budget, &dataset);
    std::vector<uint8_t> scratch;
    std::vector<long> cv(cs.begin(), cs.end()), zv(zs.begin(), zs.end()), tv(ts.begin(), ts.end());
    for (size_t ci = 0; ci < cv.size(); ++ci)
        for (size_t zi = 0; zi < zv.size(); ++zi)
            for (size_t ti = 0; ti < tv.size(); ++ti) {
                const std::string &name = grid[{cv[ci], zv[zi], tv[ti]}];
                std::unique_ptr<OifTiff> f = name == files[0].name ? std::move(first) : open(name);
                if (!f) f = open(name);
                if (TiffSampleType(*f->file, 0) != type)
                    throw FileError(f->file->Name(), "sample type differs from the first image");
                DecodeTiffPage(*f->file, 0, &scratch);
                CopyPageSample(*f->file, 0, scratch, 0, &dataset.At(int(ci), int(ti)), int(zi));
            }

    // Step 4: channels.
    info.channelInfo.resize(cv.size());
    for (size_t ci = 0; ci < cv.size(); ++ci) {
        std::string s = "Channel " + std::to_string(cv[ci]) + " Parameters";
        ChannelInfo &c = info.channelInfo[ci];
        std::string dye = Get(ini, s, "DyeName");
        c.name = !dye.empty() && dye != "None" ? dye : Get(ini, s, "CH Name");
        c.excitationNm = GetDouble(ini, s, "ExcitationWavelength");
        c.emissionNm = GetDouble(ini, s, "EmissionWavelength");
    }
    info.extra.emplace_back("image files", std::to_string(files.size()));
    info.extra.emplace_back("valid bits", std::to_string(bits));
    FinishDataset(&dataset, options);
    return dataset;
}

Dataset ReadOif(const std::string &path, const ReadOptions &options) {
    MappedFile file(path);
    IniSections ini = ParseOlympusIni(std::vector<uint8_t>(file.Data(), file.Data() + file.Size()));
    std::string folder = path + ".files";
    if (!std::filesystem::is_directory(folder))
        throw FileError(path, "missing image folder " + BaseName(folder));
    std::vector<std::string> names;
    std::error_code ec;
    for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end;
         it.increment(ec))
        names.push_back(it->path().filename().string());
    std::sort(names.begin(), names.end());
    auto open = [&](const std::string &name) {
        auto t = std::make_unique<OifTiff>();
        t->file = std::make_unique<TiffFile>(folder + "/" + name);
        return t;
    };
    return ReadOifContent(path, "oif", ini, names, open, options);
}

}  // namespace fluoray
