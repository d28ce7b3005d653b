#include "io/ply.h"

#include <cmath>
#include <cstring>
#include <string_view>

#include "core/error.h"
#include "core/text.h"
#include "io/mesh_build.h"
#include "io/mesh_text.h"

namespace fluoray {

namespace {

enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64 };

bool ParsePlyType(std::string_view s, PlyType *t) {
    static const std::pair<const char *, PlyType> kNames[] = {
        {"char", PlyType::I8},    {"int8", PlyType::I8},     {"uchar", PlyType::U8},
        {"uint8", PlyType::U8},   {"short", PlyType::I16},   {"int16", PlyType::I16},
        {"ushort", PlyType::U16}, {"uint16", PlyType::U16},  {"int", PlyType::I32},
        {"int32", PlyType::I32},  {"uint", PlyType::U32},    {"uint32", PlyType::U32},
        {"float", PlyType::F32},  {"float32", PlyType::F32}, {"double", PlyType::F64},
        {"float64", PlyType::F64}};
    for (auto &[n, ty] : kNames)
        if (s == n) return *t = ty, true;
    return false;
}

size_t PlySize(PlyType t) {
    switch (t) {
        case PlyType::I8:
        case PlyType::U8:
            return 1;
        case PlyType::I16:
        case PlyType::U16:
            return 2;
        case PlyType::I32:
        case PlyType::U32:
        case PlyType::F32:
            return 4;
        case PlyType::F64:
            return 8;
    }
    return 1;
}

struct PlyProperty {
    std::string name;
    PlyType type = PlyType::F32;
    bool list = false;
    PlyType countType = PlyType::U8;
};

struct PlyElement {
    std::string name;
    uint64_t count = 0;
    std::vector<PlyProperty> props;
};

// Reads values from the body: ascii tokens or little-endian binary.
class PlyBody {
  public:
    PlyBody(const std::string &bytes, size_t pos, bool ascii, const std::string &name)
        : b_(bytes), pos_(pos), ascii_(ascii), name_(name) {}
    double Read(PlyType t) {
        if (ascii_) {
            while (pos_ < b_.size() && std::isspace((unsigned char)b_[pos_])) ++pos_;
            size_t e = pos_;
            while (e < b_.size() && !std::isspace((unsigned char)b_[e])) ++e;
            double v = 0.0;
            auto r = std::from_chars(b_.data() + pos_, b_.data() + e, v);
            if (e == pos_ || r.ptr != b_.data() + e || !std::isfinite(v))
                throw FileError(name_, "body: \"" +
                                           b_.substr(pos_, std::min<size_t>(e - pos_, 40)) +
                                           "\" is not a number (or the file ends early)");
            pos_ = e;
            return v;
        }
        size_t n = PlySize(t);
        if (b_.size() - pos_ < n) throw FileError(name_, "truncated: the body ends early");
        unsigned char raw[8];
        std::memcpy(raw, b_.data() + pos_, n);
        pos_ += n;
        switch (t) {
            case PlyType::I8:
                return double(int8_t(raw[0]));
            case PlyType::U8:
                return double(raw[0]);
            case PlyType::I16: {
                int16_t x;
                std::memcpy(&x, raw, 2);
                return x;
            }
            case PlyType::U16: {
                uint16_t x;
                std::memcpy(&x, raw, 2);
                return x;
            }
            case PlyType::I32: {
                int32_t x;
                std::memcpy(&x, raw, 4);
                return x;
            }
            case PlyType::U32: {
                uint32_t x;
                std::memcpy(&x, raw, 4);
                return x;
            }
            case PlyType::F32: {
                float x;
                std::memcpy(&x, raw, 4);
                return x;
            }
            case PlyType::F64: {
                double x;
                std::memcpy(&x, raw, 8);
                return x;
            }
        }
        return 0.0;
    }
    size_t Remaining() const { return b_.size() - pos_; }

  private:
    const std::string &b_;
    size_t pos_;
    bool ascii_;
    const std::string &name_;
};

}  // namespace

Mesh ParsePly(const std::string &bytes, const std::string &name) {
    // 1. Header, line by line up to end_header.
    size_t end = bytes.find("end_header");
    if (bytes.compare(0, 3, "ply") != 0 || end == std::string::npos)
        throw FileError(name, "not a PLY file (no \"ply\" ... \"end_header\")");
    size_t bodyStart = bytes.find('\n', end);
    bodyStart = bodyStart == std::string::npos ? bytes.size() : bodyStart + 1;
    std::string header = bytes.substr(0, end);
    bool ascii = false, formatSeen = false;
    std::vector<PlyElement> elements;
    ForEachLine(header, [&](std::string_view line, size_t lineNo) {
        LineCursor c(line, name, lineNo);
        std::string_view key = c.Token();
        if (key == "format") {
            std::string_view f = c.Token();
            if (f == "ascii")
                ascii = true;
            else if (f != "binary_little_endian")
                c.Fail("format \"" + std::string(f) +
                       "\" is not supported (ascii, binary_little_endian)");
            formatSeen = true;
        } else if (key == "element") {
            PlyElement e;
            e.name = c.Token();
            std::string_view n = c.Token();
            auto r = std::from_chars(n.data(), n.data() + n.size(), e.count);
            if (r.ec != std::errc() || r.ptr != n.data() + n.size()) c.Fail("bad element count");
            elements.push_back(e);
        } else if (key == "property") {
            if (elements.empty()) c.Fail("property before any element");
            PlyProperty p;
            std::string_view t = c.Token();
            if (t == "list") {
                p.list = true;
                if (!ParsePlyType(c.Token(), &p.countType)) c.Fail("unknown list count type");
                t = c.Token();
            }
            if (!ParsePlyType(t, &p.type))
                c.Fail("unknown property type \"" + std::string(t) + "\"");
            p.name = c.Token();
            elements.back().props.push_back(p);
        } else if (key != "ply" && key != "comment" && key != "obj_info" && !key.empty()) {
            c.Fail("unknown header line \"" + std::string(key) + "\"");
        }
    });
    if (!formatSeen) throw FileError(name, "header has no format line");

    // 2. Bound the counts by the body size: every element takes at least one byte per
    //    property (binary) or two characters per value (ascii).
    Mesh mesh;
    mesh.name = BaseName(name);
    PlyBody body(bytes, bodyStart, ascii, name);
    uint64_t minBytes = 0;
    for (const PlyElement &e : elements) {
        uint64_t per = 0;
        for (const PlyProperty &p : e.props)
            per += ascii ? 2 : (p.list ? PlySize(p.countType) : PlySize(p.type));
        if (per == 0) continue;
        if (e.count > (uint64_t(1) << 40) / per) throw FileError(name, "element count is absurd");
        minBytes += e.count * per;
    }
    if (minBytes > body.Remaining() + 1)
        throw FileError(name, "truncated: the header's element counts need at least " +
                                  std::to_string(minBytes) + " bytes, the body has " +
                                  std::to_string(body.Remaining()));
    bool haveNormals = false;
    std::vector<uint32_t> corners;
    for (const PlyElement &e : elements) {
        int ix[6] = {-1, -1, -1, -1, -1, -1}, faceProp = -1;
        for (size_t i = 0; i < e.props.size(); ++i) {
            static const char *const kXyz[] = {"x", "y", "z", "nx", "ny", "nz"};
            for (int k = 0; k < 6; ++k)
                if (e.props[i].name == kXyz[k] && !e.props[i].list) ix[k] = int(i);
            if ((e.props[i].name == "vertex_indices" || e.props[i].name == "vertex_index") &&
                e.props[i].list)
                faceProp = int(i);
        }
        const bool isVertex = e.name == "vertex", isFace = e.name == "face";
        if (isVertex && (ix[0] < 0 || ix[1] < 0 || ix[2] < 0))
            throw FileError(name, "vertex element without x, y, z");
        if (isFace && faceProp < 0) throw FileError(name, "face element without vertex_indices");
        if (isVertex) {
            haveNormals = ix[3] >= 0 && ix[4] >= 0 && ix[5] >= 0;
            mesh.positions.reserve(e.count);
        }
        double vals[6] = {0, 0, 0, 0, 0, 0};
        for (uint64_t r = 0; r < e.count; ++r) {
            corners.clear();
            for (size_t i = 0; i < e.props.size(); ++i) {
                const PlyProperty &p = e.props[i];
                if (p.list) {
                    double n = body.Read(p.countType);
                    if (!(n >= 0.0) || n > double(body.Remaining()) + 1.0)
                        throw FileError(name,
                                        e.name + " " + std::to_string(r) + ": bad list length");
                    for (size_t k = 0; k < size_t(n); ++k) {
                        double idx = body.Read(p.type);
                        if (isFace && int(i) == faceProp) {
                            if (!(idx >= 0.0 && idx < double(mesh.positions.size())))
                                throw FileError(
                                    name, "face " + std::to_string(r) + ": vertex index " +
                                              std::to_string((long long)idx) + " is outside 0 to " +
                                              std::to_string(mesh.positions.size()) + "-1");
                            corners.push_back(uint32_t(idx));
                        }
                    }
                } else {
                    double x = body.Read(p.type);
                    for (int k = 0; k < 6; ++k)
                        if (ix[k] == int(i)) vals[k] = x;
                }
            }
            if (isVertex) {
                glm::vec3 pnt(vals[0], vals[1], vals[2]);
                if (!std::isfinite(pnt.x + pnt.y + pnt.z))
                    throw FileError(name, "vertex " + std::to_string(r) + " is not finite");
                mesh.positions.push_back(pnt);
                if (haveNormals) mesh.normals.push_back(glm::vec3(vals[3], vals[4], vals[5]));
            } else if (isFace) {
                if (corners.size() < 3)
                    throw FileError(name,
                                    "face " + std::to_string(r) + " has fewer than 3 corners");
                Triangulate(mesh.positions, corners, &mesh.triangles);
            }
        }
    }
    FinishMesh(&mesh, name);
    return mesh;
}

}  // namespace fluoray
