#include "io/nrrd.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "core/error.h"
#include "core/text.h"
#include "io/decompress.h"
#include "io/file_bytes.h"
#include "io/samples.h"
#include "io/span_reader.h"

namespace fluoray {

namespace {

// NRRD Header ----------------------------------------------------------------------------

struct NrrdHeader {
    std::map<std::string, std::string> fields;  // field name (canonical) → value
    std::vector<std::pair<std::string, std::string>> keyValues;
    std::vector<std::string> dataFiles;  // LIST entries, in order
    size_t headerBytes = 0;              // where attached data begin
    bool endOfFile = false;              // the header ran to the end of the file
};

// Old and alternative spellings map onto one name.
std::string CanonicalField(std::string f) {
    f = Lower(Trim(f));
    if (f == "datafile") return "data file";
    if (f == "lineskip") return "line skip";
    if (f == "byteskip") return "byte skip";
    if (f == "centerings") return "centers";
    if (f == "axismins") return "axis mins";
    if (f == "axismaxs") return "axis maxs";
    if (f == "oldmin") return "old min";
    if (f == "oldmax") return "old max";
    return f;
}

NrrdHeader ParseHeader(const std::string &path, const ByteView &bytes) {
    NrrdHeader h;
    if (bytes.Size() < 8 || std::memcmp(bytes.Data(), "NRRD000", 7) != 0 || bytes.Data()[7] < '1' ||
        bytes.Data()[7] > '9')
        throw FileError(path, "not a NRRD file (no \"NRRD000N\" magic)");
    size_t pos = 0, n = bytes.Size();
    bool first = true, inList = false;
    const char *text = reinterpret_cast<const char *>(bytes.Data());
    while (true) {
        if (pos >= n) {
            h.endOfFile = true;
            h.headerBytes = n;
            break;
        }
        size_t eol = pos;
        while (eol < n && text[eol] != '\n') ++eol;
        std::string line(text + pos, eol - pos);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        pos = eol < n ? eol + 1 : n;
        if (first) {  // the magic line
            first = false;
            continue;
        }
        if (line.empty()) {  // the blank line ending an attached header
            h.headerBytes = pos;
            break;
        }
        if (line.size() > 65536) throw FileError(path, "header line longer than 64 KiB");
        if (inList) {
            h.dataFiles.push_back(Trim(line));
            continue;
        }
        if (line[0] == '#') continue;
        size_t kv = line.find(":=");
        size_t colon = line.find(": ");
        if (kv != std::string::npos && (colon == std::string::npos || kv < colon)) {
            h.keyValues.emplace_back(line.substr(0, kv), line.substr(kv + 2));
            continue;
        }
        if (colon == std::string::npos) {
            // "field:" with an empty value is allowed at the end of a line.
            if (!line.empty() && line.back() == ':')
                colon = line.size() - 1;
            else
                throw FileError(path, "bad header line \"" + line.substr(0, 80) + "\"");
        }
        std::string field = CanonicalField(line.substr(0, colon));
        std::string value = colon + 2 <= line.size() ? Trim(line.substr(colon + 2)) : "";
        if (h.fields.count(field)) throw FileError(path, "field \"" + field + "\" given twice");
        h.fields[field] = value;
        if (field == "data file") {
            std::istringstream ss(value);
            std::string first;
            ss >> first;
            if (first == "LIST") inList = true;
        }
    }
    return h;
}

std::vector<std::string> Words(const std::string &s) {
    std::vector<std::string> w;
    std::istringstream ss(s);
    std::string t;
    while (ss >> t) w.push_back(t);
    return w;
}

// "(1,0,0) (0,1.5,0) none" → vectors; "none" gives an empty vector.
std::vector<std::vector<double>> ParseVectors(const std::string &path, const std::string &s) {
    std::vector<std::vector<double>> out;
    size_t i = 0;
    while (i < s.size()) {
        if (std::isspace(static_cast<unsigned char>(s[i]))) {
            ++i;
            continue;
        }
        if (s.compare(i, 4, "none") == 0) {
            out.emplace_back();
            i += 4;
            continue;
        }
        if (s[i] != '(') throw FileError(path, "bad vector list \"" + s.substr(0, 80) + "\"");
        size_t close = s.find(')', i);
        if (close == std::string::npos)
            throw FileError(path, "unclosed vector in \"" + s.substr(0, 80) + "\"");
        std::vector<double> v;
        std::stringstream ss(s.substr(i + 1, close - i - 1));
        std::string comp;
        while (std::getline(ss, comp, ',')) {
            double d;
            if (!ParseDouble(comp, &d))
                throw FileError(path, "bad vector component \"" + Trim(comp) + "\"");
            v.push_back(d);
        }
        out.push_back(v);
        i = close + 1;
    }
    return out;
}

// "\"microns\" \"microns\" \"microns\"" → the strings.
std::vector<std::string> ParseQuoted(const std::string &s) {
    std::vector<std::string> out;
    size_t i = 0;
    while ((i = s.find('"', i)) != std::string::npos) {
        size_t j = s.find('"', i + 1);
        if (j == std::string::npos) break;
        out.push_back(s.substr(i + 1, j - i - 1));
        i = j + 1;
    }
    if (out.empty()) out = Words(s);
    return out;
}

bool ParseType(std::string t, SampleType *type) {
    t = Lower(Trim(t));
    static const std::pair<const char *, SampleType> kTypes[] = {
        {"signed char", SampleType::I8},
        {"int8", SampleType::I8},
        {"int8_t", SampleType::I8},
        {"uchar", SampleType::U8},
        {"unsigned char", SampleType::U8},
        {"uint8", SampleType::U8},
        {"uint8_t", SampleType::U8},
        {"short", SampleType::I16},
        {"short int", SampleType::I16},
        {"signed short", SampleType::I16},
        {"signed short int", SampleType::I16},
        {"int16", SampleType::I16},
        {"int16_t", SampleType::I16},
        {"ushort", SampleType::U16},
        {"unsigned short", SampleType::U16},
        {"unsigned short int", SampleType::U16},
        {"uint16", SampleType::U16},
        {"uint16_t", SampleType::U16},
        {"int", SampleType::I32},
        {"signed int", SampleType::I32},
        {"int32", SampleType::I32},
        {"int32_t", SampleType::I32},
        {"uint", SampleType::U32},
        {"unsigned int", SampleType::U32},
        {"uint32", SampleType::U32},
        {"uint32_t", SampleType::U32},
        {"longlong", SampleType::I64},
        {"long long", SampleType::I64},
        {"long long int", SampleType::I64},
        {"signed long long", SampleType::I64},
        {"signed long long int", SampleType::I64},
        {"int64", SampleType::I64},
        {"int64_t", SampleType::I64},
        {"ulonglong", SampleType::U64},
        {"unsigned long long", SampleType::U64},
        {"unsigned long long int", SampleType::U64},
        {"uint64", SampleType::U64},
        {"uint64_t", SampleType::U64},
        {"float", SampleType::F32},
        {"double", SampleType::F64},
    };
    for (const auto &[name, st] : kTypes)
        if (t == name) {
            *type = st;
            return true;
        }
    return false;
}

bool SpatialKind(const std::string &kind) {
    std::string k = Lower(kind);
    return k.empty() || k == "domain" || k == "space" || k == "???" || k == "none";
}

// Expands "data file: name%03d.raw 1 10 1 [subdim]" into names; only %d with optional
// zero padding and width is accepted (the format is never passed to printf).
std::vector<std::string> ExpandPattern(const std::string &path, const std::vector<std::string> &w) {
    const std::string &fmt = w[0];
    int64_t lo, hi, step;
    if (w.size() < 4 || !ParseInt64(w[1], &lo) || !ParseInt64(w[2], &hi) ||
        !ParseInt64(w[3], &step) || step == 0)
        throw FileError(path, "bad \"data file\" pattern \"" + fmt + "\"");
    size_t pct = fmt.find('%');
    size_t j = pct + 1;
    bool zero = j < fmt.size() && fmt[j] == '0';
    if (zero) ++j;
    int width = 0;
    while (j < fmt.size() && std::isdigit(static_cast<unsigned char>(fmt[j])) && width < 100)
        width = width * 10 + (fmt[j++] - '0');
    if (j >= fmt.size() || fmt[j] != 'd' || fmt.find('%', j) != std::string::npos)
        throw FileError(path, "unsupported \"data file\" pattern \"" + fmt + "\"");
    int64_t count = (hi - lo) / step + 1;
    if (count <= 0 || count > 1000000)
        throw FileError(path, "bad \"data file\" range " + w[1] + ".." + w[2]);
    std::vector<std::string> names;
    for (int64_t i = 0; i < count; ++i) {
        std::string num = std::to_string(std::llabs(lo + i * step));
        if (int(num.size()) < width) num.insert(0, size_t(width) - num.size(), zero ? '0' : ' ');
        if (lo + i * step < 0) num.insert(0, "-");
        names.push_back(fmt.substr(0, pct) + num + fmt.substr(j + 1));
    }
    return names;
}

// Skips `lines` lines from the start of bytes; returns the offset after them.
size_t SkipLines(const std::string &name, const ByteView &b, int64_t lines) {
    size_t pos = 0;
    for (int64_t i = 0; i < lines; ++i) {
        const void *nl = std::memchr(b.Data() + pos, '\n', b.Size() - pos);
        if (!nl)
            throw FileError(name,
                            "truncated: fewer lines than \"line skip\" " + std::to_string(lines));
        pos = size_t(static_cast<const uint8_t *>(nl) - b.Data()) + 1;
    }
    return pos;
}

// Parses ascii samples into native little-endian binary of `type`.
void ParseAscii(const std::string &name, const ByteView &b, SampleType type, size_t count,
                std::vector<uint8_t> *out) {
    // Every number takes at least two bytes with its separator: a bound before allocating.
    if (count > b.Size() / 2 + 1)
        throw FileError(
            name, "truncated: ascii data too short for " + std::to_string(count) + " samples");
    out->assign(count * SampleBytes(type), 0);
    const char *p = reinterpret_cast<const char *>(b.Data()), *e = p + b.Size();
    for (size_t i = 0; i < count; ++i) {
        while (p < e && (std::isspace(static_cast<unsigned char>(*p)) || *p == ',')) ++p;
        const char *q = p;
        while (q < e && !std::isspace(static_cast<unsigned char>(*q)) && *q != ',') ++q;
        double d;
        if (p == e || !ParseDouble(std::string(p, q), &d))
            throw FileError(name, "bad or missing ascii sample " + std::to_string(i));
        uint8_t *dst = out->data() + i * SampleBytes(type);
        auto put = [&](auto v) { std::memcpy(dst, &v, sizeof v); };
        switch (type) {
            case SampleType::U8:
                put(uint8_t(d));
                break;
            case SampleType::I8:
                put(int8_t(d));
                break;
            case SampleType::U16:
                put(uint16_t(d));
                break;
            case SampleType::I16:
                put(int16_t(d));
                break;
            case SampleType::U32:
                put(uint32_t(d));
                break;
            case SampleType::I32:
                put(int32_t(d));
                break;
            case SampleType::U64:
                put(uint64_t(d));
                break;
            case SampleType::I64:
                put(int64_t(d));
                break;
            case SampleType::F32:
                put(float(d));
                break;
            case SampleType::F64:
                put(d);
                break;
        }
        p = q;
    }
}

// What the header says, checked (steps 1 to 4 of ReadNrrd).
struct NrrdLayout {
    NrrdHeader h;
    SampleType type = SampleType::U8;
    glm::ivec3 size{1};
    int channels = 1, frames = 1;
    SampleStrides strides{0, 0, 0, 0, 0};
    uint64_t total = 0;  // bytes of every sample
    DatasetInfo info;    // path, format, spacing, unit
    std::string encoding;
    bool bigEndian = false;
    int64_t lineSkip = 0, byteSkip = 0;
    bool attached = true;
    std::vector<std::string> dataFiles;  // detached: the data files, full paths
    size_t fileCount = 1;
    uint64_t perFile = 0;  // bytes of samples per data file
};

// Steps 1 to 4 of reading a NRRD: the header's sizes, axes, spacing, encoding and data
// files, checked, before any voxel is touched.
NrrdLayout ParseLayout(const std::string &path, const ByteView &bytes) {
    NrrdLayout L;
    L.h = ParseHeader(path, bytes);
    NrrdHeader &h = L.h;
    auto field = [&](const char *name) -> std::string {
        auto it = h.fields.find(name);
        return it == h.fields.end() ? std::string() : it->second;
    };
    auto require = [&](const char *name) {
        std::string v = field(name);
        if (v.empty()) throw FileError(path, std::string("missing field \"") + name + "\"");
        return v;
    };

    // Step 1: type, dimension and sizes.
    SampleType &type = L.type;
    if (!ParseType(require("type"), &type))
        throw FileError(path, "unsupported type \"" + field("type") + "\"");
    int64_t dim;
    if (!ParseInt64(require("dimension"), &dim) || dim < 1 || dim > 16)
        throw FileError(path, "bad dimension \"" + field("dimension") + "\"");
    std::vector<std::string> sizeWords = Words(require("sizes"));
    if (int64_t(sizeWords.size()) != dim)
        throw FileError(path, "\"sizes\" has " + std::to_string(sizeWords.size()) +
                                  " entries for dimension " + std::to_string(dim));
    std::vector<int64_t> sizes(static_cast<size_t>(dim));
    for (int64_t i = 0; i < dim; ++i)
        if (!ParseInt64(sizeWords[size_t(i)], &sizes[size_t(i)]) || sizes[size_t(i)] <= 0 ||
            sizes[size_t(i)] > (int64_t(1) << 31) - 1)
            throw FileError(path, "bad size \"" + sizeWords[size_t(i)] + "\"");
    // Axes of size 1 beyond the third carry nothing; drop them from the end.
    while (sizes.size() > 2 && sizes.back() == 1 && sizes.size() > 4) sizes.pop_back();
    dim = int64_t(sizes.size());
    if (dim < 2 || dim > 4)
        throw FileError(path, "dimension " + std::to_string(dim) + " not supported (2 to 4)");

    std::vector<std::string> kinds = Words(field("kinds"));
    kinds.resize(size_t(dim));
    std::vector<std::vector<double>> directions;
    if (!field("space directions").empty()) {
        directions = ParseVectors(path, field("space directions"));
        if (directions.size() < size_t(dim)) directions.resize(size_t(dim));
    }

    // Step 2: which file axis is x, y, z, channel, time.
    enum Role { kX, kY, kZ, kC, kT, kNone };
    std::vector<Role> roles(size_t(dim), kNone);
    auto nonSpatial = [&](size_t a) {
        return !SpatialKind(kinds[a]) ||
               (kinds[a].empty() && !directions.empty() && directions[a].empty());
    };
    auto extraRole = [&](size_t a) { return Lower(kinds[a]) == "time" ? kT : kC; };
    size_t first = 0;
    if (dim >= 3 && nonSpatial(0)) {
        roles[0] = extraRole(0);
        first = 1;
    }
    {
        Role spatial[] = {kX, kY, kZ};
        size_t k = 0;
        for (size_t a = first; a < size_t(dim) && k < 3; ++a) roles[a] = spatial[k++];
        if (dim == 4 && first == 0) {
            std::string kd = Lower(kinds[3]);
            roles[3] = (kd.empty() || kd == "time" || kd == "domain" || kd == "space") ? kT : kC;
        }
    }
    glm::ivec3 &size = L.size;
    int &channels = L.channels, &frames = L.frames;
    SampleStrides &strides = L.strides;
    uint64_t stride = 1;
    std::vector<size_t> spatialAxes;
    for (size_t a = 0; a < size_t(dim); ++a) {
        int n = int(sizes[a]);
        switch (roles[a]) {
            case kX:
                size.x = n, strides.x = stride, spatialAxes.push_back(a);
                break;
            case kY:
                size.y = n, strides.y = stride, spatialAxes.push_back(a);
                break;
            case kZ:
                size.z = n, strides.z = stride, spatialAxes.push_back(a);
                break;
            case kC:
                channels = n, strides.c = stride;
                break;
            case kT:
                frames = n, strides.t = stride;
                break;
            case kNone:
                break;
        }
        stride *= uint64_t(n);  // cannot overflow: checked below before any use
    }
    uint64_t &total = L.total;
    std::vector<uint64_t> factors(sizes.begin(), sizes.end());
    {
        uint64_t p = 1;
        bool ok = true;
        for (uint64_t f : factors) ok = ok && CheckedBytes({p, f}, &p);
        ok = ok && CheckedBytes({p, SampleBytes(type)}, &total);
        if (!ok) throw FileError(path, "dimensions overflow");
    }

    // Step 3: spacing and units, for the spatial axes in x, y, z order.
    DatasetInfo &info = L.info;
    info.path = path;
    info.format = "nrrd";
    std::vector<std::string> spacingWords = Words(field("spacings"));
    std::vector<std::string> spaceUnits = ParseQuoted(field("space units"));
    std::vector<std::string> axisUnits = ParseQuoted(field("units"));
    bool anySpacing = false;
    std::string unitSeen;
    for (size_t k = 0; k < spatialAxes.size(); ++k) {
        size_t a = spatialAxes[k];
        double s = 0.0;
        std::string unit;
        if (!directions.empty() && !directions[a].empty()) {
            for (double c : directions[a]) s += c * c;
            s = std::sqrt(s);
            if (!spaceUnits.empty()) unit = spaceUnits[std::min(k, spaceUnits.size() - 1)];
        } else if (a < spacingWords.size()) {
            if (!ParseDouble(spacingWords[a], &s)) s = 0.0;
            if (a < axisUnits.size()) unit = axisUnits[a];
        }
        if (!(std::isfinite(s) && s > 0.0)) continue;
        double scale = 1.0;
        if (!unit.empty() && !ToMicrons(unit, &scale)) {
            scale = 1.0;  // unknown unit: keep the numbers and say which unit they are in
            unitSeen = unit;
        }
        info.spacing[int(k)] = s * scale;
        anySpacing = true;
    }
    info.spacingFromFile = anySpacing;
    if (!unitSeen.empty()) info.unit = unitSeen;

    // Step 4: where the data are and how they are encoded.
    std::string &encoding = L.encoding;
    encoding = Lower(require("encoding"));
    if (encoding == "gz") encoding = "gzip";
    if (encoding == "bz2") encoding = "bzip2";
    if (encoding == "txt" || encoding == "text") encoding = "ascii";
    if (encoding != "raw" && encoding != "gzip" && encoding != "bzip2" && encoding != "ascii")
        throw FileError(path, "encoding \"" + encoding + "\" not supported");
    L.bigEndian = Lower(field("endian")) == "big";
    int64_t &lineSkip = L.lineSkip, &byteSkip = L.byteSkip;
    if (!field("line skip").empty() && (!ParseInt64(field("line skip"), &lineSkip) || lineSkip < 0))
        throw FileError(path, "bad \"line skip\" \"" + field("line skip") + "\"");
    if (!field("byte skip").empty() &&
        (!ParseInt64(field("byte skip"), &byteSkip) || byteSkip < -1))
        throw FileError(path, "bad \"byte skip\" \"" + field("byte skip") + "\"");
    if (byteSkip == -1 && encoding != "raw")
        throw FileError(path, "\"byte skip: -1\" is only allowed with raw encoding");

    std::vector<std::string> &dataFiles = L.dataFiles;
    L.attached = field("data file").empty();
    const bool attached = L.attached;
    if (attached) {
        if (h.endOfFile) throw FileError(path, "no data after the header (and no \"data file\")");
    } else {
        std::vector<std::string> w = Words(field("data file"));
        if (w[0] == "LIST")
            dataFiles = h.dataFiles;
        else if (w.size() >= 4 && w[0].find('%') != std::string::npos)
            dataFiles = ExpandPattern(path, w);
        else
            dataFiles.push_back(field("data file"));
        if (dataFiles.empty()) throw FileError(path, "\"data file: LIST\" names no files");
        for (std::string &f : dataFiles)
            if (f.empty() || f[0] != '/') f = DirName(path) + f;
    }
    const size_t fileCount = attached ? 1 : dataFiles.size();
    L.fileCount = fileCount;
    if (total % fileCount != 0)
        throw FileError(path, std::to_string(fileCount) + " data files cannot split " +
                                  std::to_string(total) + " bytes evenly");
    L.perFile = total / fileCount;
    return L;
}

// What `info` shows of the header (the byte order as the samples were decoded).
void AddInfoFields(const NrrdLayout &L, bool bigEndian, DatasetInfo *info) {
    auto field = [&](const char *name) -> std::string {
        auto it = L.h.fields.find(name);
        return it == L.h.fields.end() ? std::string() : it->second;
    };
    info->extra.emplace_back("nrrd type", SampleTypeName(L.type));
    info->extra.emplace_back("encoding", L.encoding);
    if (SampleBytes(L.type) > 1) info->extra.emplace_back("endian", bigEndian ? "big" : "little");
    if (!L.attached) info->extra.emplace_back("data files", std::to_string(L.fileCount));
    if (!field("content").empty()) info->extra.emplace_back("content", field("content"));
    if (!field("kinds").empty()) info->extra.emplace_back("kinds", field("kinds"));
    for (size_t i = 0; i < L.h.keyValues.size() && i < 32; ++i)
        info->extra.push_back(L.h.keyValues[i]);
}

// The raw samples of one data file (`whole`: its bytes after any attached header), after
// the line and byte skips, checked to hold perFile bytes.
ByteView RawPayload(const NrrdLayout &L, const std::string &name, const ByteView &whole) {
    const size_t start = SkipLines(name, whole, L.lineSkip);
    ByteView rest = whole.Sub(start, whole.Size() - start, "data after line skip");
    const uint64_t skip = L.byteSkip == -1
                              ? (rest.Size() >= L.perFile ? rest.Size() - L.perFile : 0)
                              : uint64_t(L.byteSkip);
    if (skip > rest.Size() || rest.Size() - skip < L.perFile)
        throw FileError(name, "truncated: raw data need " + std::to_string(L.perFile) +
                                  " bytes after a skip of " + std::to_string(skip) +
                                  ", the file holds " +
                                  std::to_string(rest.Size() > skip ? rest.Size() - skip : 0));
    return rest.Sub(skip, L.perFile, "raw data");
}

}  // namespace

Dataset ReadNrrd(const std::string &path, const ReadOptions &options) {
    MappedFile file(path);
    ByteView bytes(path, file.Data(), file.Size());
    const NrrdLayout L = ParseLayout(path, bytes);
    const NrrdHeader &h = L.h;
    const SampleType type = L.type;
    const glm::ivec3 size = L.size;
    const int channels = L.channels, frames = L.frames;
    const SampleStrides strides = L.strides;
    const uint64_t total = L.total;
    Dataset dataset;
    dataset.info = L.info;
    DatasetInfo &info = dataset.info;
    const std::string encoding = L.encoding;
    bool bigEndian = L.bigEndian;
    const int64_t lineSkip = L.lineSkip;
    int64_t byteSkip = L.byteSkip;
    const std::vector<std::string> &dataFiles = L.dataFiles;
    const bool attached = L.attached;
    const size_t fileCount = L.fileCount;
    const uint64_t perFile = L.perFile;

    // Step 5: map each data file and find its payload, checked against what it holds.
    std::vector<std::unique_ptr<MappedFile>> maps;
    std::vector<ByteView> payloads;
    for (size_t i = 0; i < fileCount; ++i) {
        std::string name = attached ? path : dataFiles[i];
        ByteView whole = bytes.Sub(h.headerBytes, bytes.Size() - h.headerBytes, "data");
        if (!attached) {
            if (!FileExists(name)) throw FileError(path, "data file missing: " + name);
            maps.push_back(std::make_unique<MappedFile>(name));
            whole = ByteView(name, maps.back()->Data(), maps.back()->Size());
        }
        if (encoding == "raw") {
            payloads.push_back(RawPayload(L, name, whole));
        } else {
            size_t start = SkipLines(name, whole, lineSkip);
            ByteView rest = whole.Sub(start, whole.Size() - start, "data after line skip");
            payloads.push_back(rest);
            if (encoding == "gzip" && perFile + uint64_t(byteSkip) > MaxInflatedBytes(rest.Size()))
                throw FileError(name, "header declares " + std::to_string(perFile) +
                                          " bytes, more than " + std::to_string(rest.Size()) +
                                          " gzip bytes can hold");
        }
    }

    // Step 6: decode (copy-free for one raw file) and scatter into the volumes.
    std::vector<uint8_t> buffer;
    const uint8_t *src = nullptr;
    if (encoding == "raw" && fileCount == 1) {
        src = payloads[0].Data();
    } else {
        std::vector<uint8_t> part;
        for (size_t i = 0; i < fileCount; ++i) {
            const ByteView &p = payloads[i];
            if (encoding == "raw") {
                if (buffer.empty()) buffer.reserve(size_t(total));
                buffer.insert(buffer.end(), p.Data(), p.Data() + p.Size());
                continue;
            }
            uint64_t want = perFile + uint64_t(std::max<int64_t>(byteSkip, 0));
            if (encoding == "gzip") {
                part.assign(size_t(want), 0);
                InflateExact(p.Name(), p.Data(), p.Size(), part.data(), part.size());
            } else if (encoding == "bzip2") {
                Bunzip2(p.Name(), p.Data(), p.Size(), size_t(want), &part);
            } else {  // ascii: byte skip counts characters before the numbers
                if (uint64_t(byteSkip) > p.Size())
                    throw FileError(p.Name(), "truncated: byte skip past the end");
                ParseAscii(p.Name(),
                           p.Sub(uint64_t(byteSkip), p.Size() - uint64_t(byteSkip), "ascii"), type,
                           size_t(perFile / SampleBytes(type)), &part);
                bigEndian = false;  // parsed into native order
                want = perFile;
                byteSkip = 0;
            }
            if (fileCount == 1 && byteSkip <= 0) {
                buffer.swap(part);
            } else {
                if (buffer.empty()) buffer.reserve(size_t(total));
                buffer.insert(buffer.end(), part.begin() + std::max<int64_t>(byteSkip, 0),
                              part.end());
            }
        }
        src = buffer.data();
    }
    AllocateDataset(path, size, channels, frames, type, total, &dataset);
    info.bitsUsed = 0;
    // The fast path: one raw file whose bytes are the volumes' bytes back to back (x, y, z
    // in file order, one extra axis at most, native order, a stored type) is read with
    // ReadSpans (io/span_reader.h): page-faulting through the mapping reaches a fraction
    // of the disk's sequential speed on a cold cache.
    bool rangesKnown = false;
    const bool swap =
        SampleBytes(type) > 1 && bigEndian != (std::endian::native == std::endian::big);
    const uint64_t plane = uint64_t(size.x) * uint64_t(size.y);
    if (encoding == "raw" && fileCount == 1 && !swap &&
        (type == SampleType::U8 || type == SampleType::U16 || type == SampleType::F32) &&
        strides.x == 1 && (size.y == 1 || strides.y == uint64_t(size.x)) &&
        (size.z == 1 || strides.z == plane) && (channels == 1 || frames == 1)) {
        const std::string &name = attached ? path : dataFiles[0];
        const uint8_t *base = attached ? file.Data() : maps[0]->Data();
        const uint64_t start = uint64_t(payloads[0].Data() - base);
        std::vector<FileSpan> spans;
        for (size_t i = 0; i < dataset.volumes.size(); ++i) {
            const uint64_t n = dataset.volumes[i].bytes.size();
            spans.push_back({start + i * n, n, i, 0});
        }
        ReadSpans(name, spans, &dataset);
        rangesKnown = type != SampleType::F32;
    } else {
        ScatterSamples(src, size_t(total), type, bigEndian, strides, &dataset);
    }

    // Step 7: what `info` shows.
    AddInfoFields(L, bigEndian, &info);
    FinishDataset(&dataset, options, !rangesKnown);
    return dataset;
}

}  // namespace fluoray

namespace fluoray {

namespace {

// A raw NRRD's samples read box by box: the box's rows with pread (runs of rows that
// follow each other in the file in one call of at most kSpanBytes), converted to the
// storage type as ReadNrrd converts them. No mapping: the page cache holds what is read,
// not this process.
class NrrdBrickSource final : public BrickSource {
  public:
    NrrdBrickSource(const NrrdLayout &L, std::string dataFile, uint64_t payloadStart,
                    const ReadOptions &options, int channel, int frame)
        : name_(L.info.path),
          dataFile_(std::move(dataFile)),
          type_(L.type),
          bigEndian_(L.bigEndian),
          strides_(L.strides) {
        if (channel < 0 || channel >= L.channels)
            throw FileError(name_, "channel " + std::to_string(channel) + " does not exist (" +
                                       std::to_string(L.channels) + " channels)");
        if (frame < 0 || frame >= L.frames)
            throw FileError(name_, "time point " + std::to_string(frame) + " does not exist (" +
                                       std::to_string(L.frames) + " time points)");
        // The spacing ReadDataset gives (io/format.h, ApplySpacingDefaults).
        Dataset shape;
        shape.info = L.info;
        if (options.defaultSpacing) ApplySpacingDefaults(shape);
        header_.size = L.size;
        header_.type = StorageType(L.type);
        header_.spacing = shape.info.spacing;
        header_.unit = shape.info.unit;
        if (header_.type == VoxelType::F32 && options.rangeMin != options.rangeMax) {
            header_.rangeMin = options.rangeMin, header_.rangeMax = options.rangeMax;
            header_.rangeGiven = true;
        }
        const uint64_t sb = SampleBytes(type_);
        origin_ =
            payloadStart + (uint64_t(channel) * strides_.c + uint64_t(frame) * strides_.t) * sb;
        fd_ = ::open(dataFile_.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd_ < 0) throw FileError(dataFile_, std::string("cannot open: ") + strerror(errno));
    }
    ~NrrdBrickSource() override {
        if (fd_ >= 0) ::close(fd_);
    }

    const VolumeHeader &Header() const override { return header_; }
    std::string Name() const override { return name_; }
    size_t BytesRead() const override { return bytesRead_.load(); }

    Volume Read(const VoxelBox &box) const override {
        CheckBrickBox(*this, box);
        const glm::ivec3 s = box.Size();
        Volume out(s, header_.type, header_.spacing, header_.unit);
        ApplyRange(header_, &out);
        const uint64_t sb = SampleBytes(type_);
        const uint64_t xStride = strides_.x * sb, yStride = strides_.y * sb;
        // One row of the box: from its first sample to its last.
        const size_t rowSpan = size_t(uint64_t(s.x - 1) * xStride + sb);
        const int maxRows = int(std::max<uint64_t>(
            1, std::min<uint64_t>(uint64_t(s.y), yStride > 0 ? kSpanBytes / yStride : 1)));
        std::vector<uint8_t> span;
        for (int z = 0; z < s.z; ++z)
            for (int y = 0; y < s.y;) {
                const int n = std::min(maxRows, s.y - y);
                const uint64_t at = origin_ + (uint64_t(box.lo.x) * strides_.x +
                                               uint64_t(box.lo.y + y) * strides_.y +
                                               uint64_t(box.lo.z + z) * strides_.z) *
                                                  sb;
                const size_t bytes = size_t(uint64_t(n - 1) * yStride) + rowSpan;
                span.resize(bytes);
                ReadAt(at, span.data(), bytes);
                for (int k = 0; k < n; ++k)
                    ConvertSamples(span.data() + size_t(uint64_t(k) * yStride), type_, bigEndian_,
                                   size_t(s.x), size_t(xStride), &out,
                                   (size_t(z) * size_t(s.y) + size_t(y + k)) * size_t(s.x));
                bytesRead_ += bytes;
                y += n;
            }
        return out;
    }

  private:
    void ReadAt(uint64_t offset, uint8_t *dst, size_t n) const {
        while (n > 0) {
            const ssize_t got = ::pread(fd_, dst, n, off_t(offset));
            if (got < 0 && errno == EINTR) continue;
            if (got <= 0)
                throw FileError(dataFile_, got < 0 ? std::string("read failed: ") + strerror(errno)
                                                   : "truncated: samples at offset " +
                                                         std::to_string(offset) +
                                                         " lie past the end of the file");
            dst += got, n -= size_t(got), offset += uint64_t(got);
        }
    }

    static constexpr uint64_t kSpanBytes = uint64_t(4) << 20;

    std::string name_, dataFile_;
    SampleType type_;
    bool bigEndian_;
    SampleStrides strides_;
    uint64_t origin_ = 0;  // the file offset of this channel's and time point's sample 0
    VolumeHeader header_;
    int fd_ = -1;
    mutable std::atomic<size_t> bytesRead_{0};
};

}  // namespace

namespace {

// A raw NRRD's layout and where its samples start; false for other encodings and data
// split over files.
bool OpenRaw(const std::string &path, NrrdLayout *out, std::string *dataFile,
             uint64_t *payloadStart) {
    std::unique_ptr<MappedFile> file = std::make_unique<MappedFile>(path);
    const ByteView bytes(path, file->Data(), file->Size());
    NrrdLayout L = ParseLayout(path, bytes);
    if (L.encoding != "raw" || L.fileCount != 1) return false;
    // Where the samples start, checked against the file's size as ReadNrrd checks it.
    std::string name = path;
    uint64_t start = 0;
    if (L.attached) {
        const ByteView whole = bytes.Sub(L.h.headerBytes, bytes.Size() - L.h.headerBytes, "data");
        start = uint64_t(RawPayload(L, name, whole).Data() - file->Data());
    } else {
        name = L.dataFiles[0];
        if (!FileExists(name)) throw FileError(path, "data file missing: " + name);
        file = std::make_unique<MappedFile>(name);
        const ByteView whole(name, file->Data(), file->Size());
        start = uint64_t(RawPayload(L, name, whole).Data() - file->Data());
    }
    *out = std::move(L);
    *dataFile = name;
    *payloadStart = start;
    return true;
}

}  // namespace

std::shared_ptr<BrickSource> OpenNrrdBrickSource(const std::string &path,
                                                 const ReadOptions &options, int channel,
                                                 int frame) {
    NrrdLayout L;
    std::string dataFile;
    uint64_t start = 0;
    if (!OpenRaw(path, &L, &dataFile, &start)) return nullptr;
    return std::make_shared<NrrdBrickSource>(L, dataFile, start, options, channel, frame);
}

bool ReadNrrdRawInfo(const std::string &path, DatasetInfo *info) {
    NrrdLayout L;
    std::string dataFile;
    uint64_t start = 0;
    if (!OpenRaw(path, &L, &dataFile, &start)) return false;
    *info = L.info;
    info->size = L.size;
    info->channels = L.channels;
    info->frames = L.frames;
    info->type = StorageType(L.type);
    info->bitsUsed = 0;
    AddInfoFields(L, L.bigEndian, info);
    info->channelInfo.resize(size_t(info->channels));
    return true;
}

}  // namespace fluoray
