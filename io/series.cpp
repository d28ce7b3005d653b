#include "io/series.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>

#include "core/error.h"
#include "core/text.h"
#include "io/samples.h"

namespace fluoray {

namespace {

enum class Field { T, C, Z };

struct FieldId {
    const char *id;
    Field field;
};

// Longer ids first where one is a prefix of another ("--T" before "-T", "_ch" before "_c").
const FieldId kIds[] = {
    {"--T", Field::T}, {"_T", Field::T}, {"_t", Field::T}, {"--C", Field::C}, {"_ch", Field::C},
    {"_C", Field::C},  {"_c", Field::C}, {"_z", Field::Z}, {"_Z", Field::Z},
};

// A file name cut into literal text and numeric fields.
struct ParsedName {
    std::vector<std::string> literals;  // literals.size() == fields.size() + 1
    std::vector<Field> fields;
    std::vector<long> values;
    std::vector<size_t> widths;  // digits as written
};

bool IsDigit(char c) {
    return c >= '0' && c <= '9';
}

// Finds the fields: at each position, an id directly followed by digits (the whole run).
// A field kind is taken once (its last occurrence would be ambiguous with text).
ParsedName Parse(const std::string &name) {
    ParsedName p;
    std::string literal;
    std::set<Field> seen;
    for (size_t i = 0; i < name.size();) {
        bool matched = false;
        for (const FieldId &f : kIds) {
            size_t n = std::strlen(f.id);
            if (seen.count(f.field) || name.compare(i, n, f.id) != 0) continue;
            size_t j = i + n, k = j;
            while (k < name.size() && IsDigit(name[k]) && k - j < 9) ++k;
            if (k == j || (k < name.size() && IsDigit(name[k]))) continue;
            literal += f.id;
            p.literals.push_back(literal);
            literal.clear();
            p.fields.push_back(f.field);
            p.values.push_back(std::stol(name.substr(j, k - j)));
            p.widths.push_back(k - j);
            seen.insert(f.field);
            i = k;
            matched = true;
            break;
        }
        if (!matched) literal += name[i++];
    }
    p.literals.push_back(literal);
    return p;
}

}  // namespace

std::string SeriesPattern(const std::string &fileName) {
    ParsedName p = Parse(fileName);
    if (p.fields.empty()) return "";
    std::string out = p.literals[0];
    for (size_t i = 0; i < p.fields.size(); ++i)
        out += std::string(p.widths[i], '#') + p.literals[i + 1];
    return out;
}

std::vector<SeriesMember> FindSeries(const std::string &path) {
    std::vector<SeriesMember> members;
    const std::string base = BaseName(path);
    ParsedName self = Parse(base);
    if (self.fields.empty()) return members;
    std::string dir = DirName(path);
    std::error_code ec;
    std::filesystem::directory_iterator it(dir.empty() ? "." : dir, ec), end;
    for (; !ec && it != end; it.increment(ec)) {
        if (!it->is_regular_file(ec)) continue;
        std::string name = it->path().filename().string();
        ParsedName p = Parse(name);
        if (p.fields != self.fields || p.literals != self.literals) continue;
        SeriesMember m;
        m.path = dir + name;
        for (size_t i = 0; i < p.fields.size(); ++i) {
            long v = p.values[i];
            (p.fields[i] == Field::T ? m.t : p.fields[i] == Field::C ? m.c : m.z) = v;
        }
        members.push_back(m);
    }
    std::sort(members.begin(), members.end(), [](const SeriesMember &a, const SeriesMember &b) {
        return std::tie(a.t, a.c, a.z, a.path) < std::tie(b.t, b.c, b.z, b.path);
    });
    if (members.size() < 2) members.clear();
    return members;
}

Dataset ReadSeries(const std::string &path, const std::vector<SeriesMember> &members,
                   const ReadOptions &options) {
    if (members.empty()) throw FileError(path, "empty series");
    // Step 1: the grid of field values (sorted numerically, holes are errors).
    std::vector<long> ts, cs, zs;
    for (const SeriesMember &m : members) ts.push_back(m.t), cs.push_back(m.c), zs.push_back(m.z);
    for (auto *v : {&ts, &cs, &zs}) {
        std::sort(v->begin(), v->end());
        v->erase(std::unique(v->begin(), v->end()), v->end());
    }
    std::map<std::tuple<long, long, long>, const SeriesMember *> grid;
    for (const SeriesMember &m : members)
        if (!grid.emplace(std::make_tuple(m.t, m.c, m.z), &m).second)
            throw FileError(m.path, "two series members share the same numbers (" +
                                        grid[std::make_tuple(m.t, m.c, m.z)]->path + ")");
    auto describe = [](long t, long c, long z) {
        std::string s;
        if (t >= 0) s += " T=" + std::to_string(t);
        if (c >= 0) s += " C=" + std::to_string(c);
        if (z >= 0) s += " Z=" + std::to_string(z);
        return s;
    };
    for (long t : ts)
        for (long c : cs)
            for (long z : zs)
                if (!grid.count(std::make_tuple(t, c, z)))
                    throw FileError(path, "series member missing:" + describe(t, c, z) +
                                              " (pattern " + SeriesPattern(BaseName(path)) + ")");

    // Step 2: read member by member into the output grid; the first member fixes the
    // size, type and per-file channel and frame counts.
    ReadOptions one = options;
    one.series = false;
    Dataset out;
    DatasetInfo &info = out.info;
    int fileZ = 0, fileC = 0, fileT = 0;
    for (size_t ti = 0; ti < ts.size(); ++ti)
        for (size_t ci = 0; ci < cs.size(); ++ci)
            for (size_t zi = 0; zi < zs.size(); ++zi) {
                const SeriesMember &m = *grid[std::make_tuple(ts[ti], cs[ci], zs[zi])];
                Dataset d = ReadDataset(m.path, one);
                if (out.volumes.empty()) {
                    fileZ = d.info.size.z, fileC = d.info.channels, fileT = d.info.frames;
                    info = d.info;
                    info.path = path;
                    info.size.z = fileZ * int(zs.size());
                    info.channels = fileC * int(cs.size());
                    info.frames = fileT * int(ts.size());
                    info.channelInfo.assign(size_t(info.channels), {});
                    info.extra.emplace_back("series files", std::to_string(members.size()));
                    info.extra.emplace_back("series pattern", SeriesPattern(BaseName(path)));
                    uint64_t total;
                    if (!CheckedBytes(
                            {uint64_t(info.size.x), uint64_t(info.size.y), uint64_t(info.size.z),
                             uint64_t(info.channels), uint64_t(info.frames), VoxelBytes(info.type)},
                            &total) ||
                        total > (uint64_t(1) << 40))
                        throw FileError(path, "series too large");
                    out.volumes.reserve(size_t(info.channels) * size_t(info.frames));
                    for (int i = 0; i < info.channels * info.frames; ++i)
                        out.volumes.emplace_back(info.size, info.type, info.spacing, info.unit);
                } else if (d.info.size.x != info.size.x || d.info.size.y != info.size.y ||
                           d.info.size.z != fileZ || d.info.type != info.type ||
                           d.info.channels != fileC || d.info.frames != fileT) {
                    throw FileError(
                        m.path,
                        "differs from the series' first member (" + members.front().path +
                            "): " + std::to_string(d.info.size.x) + "x" +
                            std::to_string(d.info.size.y) + "x" + std::to_string(d.info.size.z) +
                            " " + VoxelTypeName(d.info.type) + " vs " +
                            std::to_string(info.size.x) + "x" + std::to_string(info.size.y) + "x" +
                            std::to_string(fileZ) + " " + VoxelTypeName(info.type));
                }
                for (int t = 0; t < fileT; ++t)
                    for (int c = 0; c < fileC; ++c) {
                        int channel = int(ci) * fileC + c, frame = int(ti) * fileT + t;
                        const Volume &src = d.At(c, t);
                        Volume &dst = out.At(channel, frame);
                        size_t planeBytes = src.bytes.size() / size_t(fileZ);
                        std::memcpy(dst.bytes.data() + zi * size_t(fileZ) * planeBytes,
                                    src.bytes.data(), src.bytes.size());
                        if (c < int(d.info.channelInfo.size()) && t == 0 && zi == 0)
                            info.channelInfo[size_t(channel)] = d.info.channelInfo[size_t(c)];
                        dst.headerMax = std::max(dst.headerMax, src.headerMax);
                        dst.headerMaxHolds = dst.headerMaxHolds || src.headerMaxHolds;
                    }
            }
    for (Volume &v : out.volumes) {
        float headerMax = v.headerMax;
        v.ComputeRange();
        v.headerMax = headerMax;
        if (v.type == VoxelType::F32 && options.rangeMin != options.rangeMax)
            v.rangeMin = options.rangeMin, v.rangeMax = options.rangeMax;
    }
    return out;
}

}  // namespace fluoray
