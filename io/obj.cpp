#include "io/obj.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "core/error.h"

namespace fluoray {

namespace {

// Polygons with more corners than this are fanned: ear clipping is quadratic.
constexpr size_t kMaxEarClipCorners = 1024;

// One read of the file's size into one string (a stringstream copy took 5% of rendering a
// 1M-triangle OBJ with a volume: the file went through the stream's buffer twice).
std::string ReadWholeFile(const std::string &path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw FileError(path, "is a directory, not a mesh file");
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw FileError(path, "cannot open mesh file");
    const std::streamoff size = in.tellg();
    if (size < 0) throw FileError(path, "cannot read mesh file");
    std::string bytes(size_t(size), '\0');
    in.seekg(0);
    if (size > 0 && !in.read(bytes.data(), size)) throw FileError(path, "cannot read mesh file");
    return bytes;
}

// One line of a text format, split into whitespace-separated tokens on demand.
class LineCursor {
  public:
    LineCursor(std::string_view line, const std::string &file, size_t lineNo)
        : s_(line), file_(file), lineNo_(lineNo) {}

    [[noreturn]] void Fail(const std::string &what) const {
        throw Error(file_ + ":" + std::to_string(lineNo_) + ": " + what);
    }
    bool AtEnd() {
        Skip();
        return pos_ >= s_.size();
    }
    std::string_view Token() {
        Skip();
        size_t b = pos_;
        while (pos_ < s_.size() && s_[pos_] != ' ' && s_[pos_] != '\t' && s_[pos_] != '\r') ++pos_;
        return s_.substr(b, pos_ - b);
    }
    std::string_view Rest() {
        Skip();
        std::string_view r = s_.substr(pos_);
        while (!r.empty() && (r.back() == ' ' || r.back() == '\t' || r.back() == '\r'))
            r.remove_suffix(1);
        pos_ = s_.size();
        return r;
    }
    float Float(const char *what) {
        std::string_view t = Token();
        if (t.empty()) Fail(std::string("missing ") + what);
        return ParseFloat(t, what);
    }
    float ParseFloat(std::string_view t, const char *what) const {
        float v = 0.0f;
        const char *b = t.data(), *e = t.data() + t.size();
        if (b != e && *b == '+') ++b;
        auto r = std::from_chars(b, e, v);
        if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
            Fail(std::string(what) + ": \"" + std::string(t) + "\" is not a finite number");
        return v;
    }

  private:
    void Skip() {
        while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\r'))
            ++pos_;
    }
    std::string_view s_;
    size_t pos_ = 0;
    const std::string &file_;
    size_t lineNo_;
};

// Calls body(line, lineNo) for every line, without the comment after '#'.
template <typename F>
void ForEachLine(const std::string &text, F body) {
    size_t lineNo = 0, b = 0;
    while (b < text.size()) {
        size_t e = text.find('\n', b);
        if (e == std::string::npos) e = text.size();
        ++lineNo;
        std::string_view line(text.data() + b, e - b);
        size_t hash = line.find('#');
        if (hash != std::string_view::npos) line = line.substr(0, hash);
        body(line, lineNo);
        b = e + 1;
    }
}

// Ear clipping in the plane of the polygon's Newell normal. `corners` index `pos`.
void Triangulate(const std::vector<glm::vec3> &pos, const std::vector<uint32_t> &corners,
                 std::vector<glm::uvec3> *out) {
    const size_t n = corners.size();
    auto fan = [&] {
        for (size_t i = 1; i + 1 < n; ++i) out->push_back({corners[0], corners[i], corners[i + 1]});
    };
    if (n == 3 || n > kMaxEarClipCorners) return fan();
    // 1. Newell normal; project by dropping its largest axis.
    glm::dvec3 nn(0.0);
    for (size_t i = 0; i < n; ++i) {
        glm::dvec3 a = pos[corners[i]], b = pos[corners[(i + 1) % n]];
        nn += glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x),
                         (a.x - b.x) * (a.y + b.y));
    }
    int drop = 2;
    glm::dvec3 an = glm::abs(nn);
    if (an.x >= an.y && an.x >= an.z)
        drop = 0;
    else if (an.y >= an.z)
        drop = 1;
    if (!(an[drop] > 0.0)) return fan();  // degenerate polygon
    const int u = (drop + 1) % 3, v = (drop + 2) % 3;
    const double sign = nn[drop] > 0.0 ? 1.0 : -1.0;  // counter-clockwise in (u, v)
    std::vector<glm::dvec2> p(n);
    for (size_t i = 0; i < n; ++i) p[i] = {pos[corners[i]][u], pos[corners[i]][v]};
    auto cross = [&](size_t a, size_t b, size_t c) {
        return sign *
               ((p[b].x - p[a].x) * (p[c].y - p[a].y) - (p[b].y - p[a].y) * (p[c].x - p[a].x));
    };
    // 2. Clip ears: a convex corner whose triangle holds no other remaining corner.
    std::vector<size_t> ring(n);
    for (size_t i = 0; i < n; ++i) ring[i] = i;
    std::vector<glm::uvec3> tris;
    while (ring.size() > 3) {
        bool clipped = false;
        const size_t m = ring.size();
        for (size_t k = 0; k < m && !clipped; ++k) {
            size_t a = ring[(k + m - 1) % m], b = ring[k], c = ring[(k + 1) % m];
            if (!(cross(a, b, c) > 0.0)) continue;
            bool inside = false;
            for (size_t j = 0; j < m && !inside; ++j) {
                size_t q = ring[j];
                if (q == a || q == b || q == c) continue;
                inside = cross(a, b, q) >= 0.0 && cross(b, c, q) >= 0.0 && cross(c, a, q) >= 0.0;
            }
            if (inside) continue;
            tris.push_back({corners[a], corners[b], corners[c]});
            ring.erase(ring.begin() + std::ptrdiff_t(k));
            clipped = true;
        }
        if (!clipped) return fan();  // not a simple polygon
    }
    tris.push_back({corners[ring[0]], corners[ring[1]], corners[ring[2]]});
    out->insert(out->end(), tris.begin(), tris.end());
}

void Finish(Mesh *mesh, const std::string &name) {
    if (mesh->triangles.empty()) throw FileError(name, "no faces (a mesh needs triangles)");
    if (mesh->normals.size() != mesh->positions.size()) return ComputeVertexNormals(mesh);
    // Given normals are normalised; corners the file gave none (or a zero one) get the
    // area-weighted normal.
    Mesh smooth;
    for (size_t i = 0; i < mesh->normals.size(); ++i) {
        glm::vec3 &n = mesh->normals[i];
        float len = glm::length(n);
        if (len > 0.0f && std::isfinite(len)) {
            n /= len;
            continue;
        }
        if (smooth.normals.empty()) {
            smooth.positions = mesh->positions;
            smooth.triangles = mesh->triangles;
            ComputeVertexNormals(&smooth);
        }
        n = smooth.normals[i];
    }
}

std::string BaseName(const std::string &path) {
    return std::filesystem::path(path).filename().string();
}

}  // namespace

void ParseMtl(const std::string &text, const std::string &name, Mesh *mesh) {
    MeshMaterial *cur = nullptr;
    ForEachLine(text, [&](std::string_view line, size_t lineNo) {
        LineCursor c(line, name, lineNo);
        std::string_view key = c.Token();
        if (key.empty()) return;
        if (key == "newmtl") {
            std::string m(c.Rest());
            if (m.empty()) c.Fail("newmtl needs a name");
            mesh->materials.push_back(MeshMaterial{m, glm::vec3(1.0f), 1.0f});
            cur = &mesh->materials.back();
            return;
        }
        auto need = [&] {
            if (!cur) c.Fail(std::string(key) + " before any newmtl");
        };
        if (key == "Kd") {
            need();
            for (int i = 0; i < 3; ++i) cur->diffuse[i] = c.Float("Kd component");
            if (!c.AtEnd()) c.Fail("Kd takes three numbers");
        } else if (key == "d") {
            need();
            std::string_view t = c.Token();
            if (t == "-halo") t = c.Token();
            cur->alpha = c.ParseFloat(t, "d");
        } else if (key == "Tr") {
            need();
            cur->alpha = 1.0f - c.Float("Tr");
        }
        // Ka, Ks, Ns, illum, maps and the rest do not enter FluoRender's mesh look.
        if (cur && !(cur->alpha >= 0.0f && cur->alpha <= 1.0f))
            c.Fail("opacity " + std::to_string(cur->alpha) + " is outside 0 to 1");
        if (cur)
            for (int i = 0; i < 3; ++i)
                if (!(cur->diffuse[i] >= 0.0f && cur->diffuse[i] <= 1.0f))
                    c.Fail("Kd component " + std::to_string(cur->diffuse[i]) +
                           " is outside 0 to 1");
    });
}

Mesh ParseObj(const std::string &text, const std::string &name, const std::string &baseDir) {
    Mesh mesh;
    mesh.name = BaseName(name);
    std::vector<glm::vec3> v, vn;
    size_t vtCount = 0;
    // OBJ vertices are (position, normal) pairs; each distinct pair becomes one vertex.
    std::unordered_map<uint64_t, uint32_t> vertexOf;
    std::vector<uint32_t> corners;
    std::vector<std::string> mtlFiles;
    std::vector<std::pair<size_t, std::string>> usemtl;  // (first triangle, material name)
    bool anyNormals = false;

    auto startGroup = [&](std::string groupName) {
        // A group that received no face yet (g then o, say) is replaced.
        if (!mesh.groups.empty() && mesh.groups.back().firstTriangle == mesh.triangles.size())
            mesh.groups.pop_back();
        mesh.groups.push_back(MeshGroup{std::move(groupName), uint32_t(mesh.triangles.size()), 0});
    };
    static const char *const kIgnored[] = {
        "vp",        "s",      "l",     "p",        "mg",       "usemap", "maplib", "shadow_obj",
        "trace_obj", "cstype", "deg",   "bmat",     "step",     "curv",   "curv2",  "surf",
        "parm",      "trim",   "hole",  "scrv",     "sp",       "end",    "con",    "lod",
        "ctech",     "stech",  "bevel", "c_interp", "d_interp", "call",   "csh"};
    ForEachLine(text, [&](std::string_view line, size_t lineNo) {
        LineCursor c(line, name, lineNo);
        std::string_view key = c.Token();
        if (key.empty()) return;
        if (key == "v") {
            glm::vec3 p;
            for (int i = 0; i < 3; ++i) p[i] = c.Float("vertex coordinate");
            if (!c.AtEnd()) c.Float("vertex w");  // homogeneous w (and vertex colours) ignored
            v.push_back(p);
        } else if (key == "vn") {
            glm::vec3 n;
            for (int i = 0; i < 3; ++i) n[i] = c.Float("normal component");
            if (!c.AtEnd()) c.Fail("vn takes three numbers");
            vn.push_back(n);
        } else if (key == "vt") {
            ++vtCount;
        } else if (key == "f" || key == "fo") {
            corners.clear();
            while (!c.AtEnd()) {
                std::string_view t = c.Token();
                // v, v/vt, v//vn or v/vt/vn.
                long long idx[3] = {0, 0, 0};
                bool given[3] = {false, false, false};
                size_t part = 0, b = 0;
                for (size_t i = 0; i <= t.size(); ++i) {
                    if (i < t.size() && t[i] != '/') continue;
                    if (part > 2) c.Fail("face corner \"" + std::string(t) + "\" has too many '/'");
                    std::string_view s = t.substr(b, i - b);
                    if (!s.empty()) {
                        auto r = std::from_chars(s.data(), s.data() + s.size(), idx[part]);
                        if (r.ec != std::errc() || r.ptr != s.data() + s.size())
                            c.Fail("face corner \"" + std::string(t) + "\" is not an index");
                        given[part] = true;
                    } else if (part == 0) {
                        c.Fail("face corner \"" + std::string(t) + "\" has no vertex index");
                    }
                    ++part, b = i + 1;
                }
                // Resolve 1-based and negative (relative) indices.
                auto resolve = [&](long long i, size_t count, const char *what) -> size_t {
                    long long r = i > 0 ? i - 1 : (long long)count + i;
                    if (i == 0 || r < 0 || r >= (long long)count)
                        c.Fail(std::string(what) + " index " + std::to_string(i) +
                               " is outside 1 to " + std::to_string(count) + " (or -1 to -" +
                               std::to_string(count) + ")");
                    return size_t(r);
                };
                size_t vi = resolve(idx[0], v.size(), "vertex");
                if (given[1]) resolve(idx[1], vtCount, "texture coordinate");
                size_t ni = given[2] ? resolve(idx[2], vn.size(), "normal") + 1 : 0;
                if (given[2]) anyNormals = true;
                uint64_t k = (uint64_t(vi) << 32) | uint64_t(ni);
                auto [it, fresh] = vertexOf.try_emplace(k, uint32_t(mesh.positions.size()));
                if (fresh) {
                    mesh.positions.push_back(v[vi]);
                    mesh.normals.push_back(ni ? vn[ni - 1] : glm::vec3(0.0f));
                }
                corners.push_back(it->second);
            }
            if (corners.size() < 3)
                c.Fail("a face needs at least 3 corners, this one has " +
                       std::to_string(corners.size()));
            Triangulate(mesh.positions, corners, &mesh.triangles);
        } else if (key == "g" || key == "o") {
            startGroup(std::string(c.Rest()));
        } else if (key == "mtllib") {
            while (!c.AtEnd()) mtlFiles.emplace_back(c.Token());
        } else if (key == "usemtl") {
            std::string m(c.Rest());
            if (m.empty()) c.Fail("usemtl needs a material name");
            usemtl.push_back({mesh.triangles.size(), m});
        } else {
            bool known = false;
            for (const char *k : kIgnored) known = known || key == k;
            if (!known) c.Fail("unknown statement \"" + std::string(key.substr(0, 40)) + "\"");
        }
        if (v.size() > 0xffffffffu || mesh.positions.size() >= 0xffffffffu)
            c.Fail("more than 2^32 vertices");
    });
    for (MeshGroup &g : mesh.groups) g.triangleCount = 0;
    for (size_t i = 0; i < mesh.groups.size(); ++i) {
        uint32_t end = i + 1 < mesh.groups.size() ? mesh.groups[i + 1].firstTriangle
                                                  : uint32_t(mesh.triangles.size());
        mesh.groups[i].triangleCount = end - mesh.groups[i].firstTriangle;
    }
    if (!mesh.groups.empty() && mesh.groups.back().triangleCount == 0) mesh.groups.pop_back();

    // Materials: read the libraries, then give every triangle its usemtl.
    if (!baseDir.empty())
        for (const std::string &f : mtlFiles) {
            std::filesystem::path p = std::filesystem::path(baseDir) / f;
            std::ifstream in(p, std::ios::binary);
            if (!in) continue;  // a missing library: the default colour (header)
            std::stringstream ss;
            ss << in.rdbuf();
            ParseMtl(ss.str(), p.string(), &mesh);
        }
    if (!usemtl.empty()) {
        auto find = [&](const std::string &m) {
            for (size_t i = mesh.materials.size(); i-- > 0;)
                if (mesh.materials[i].name == m) return uint32_t(i);
            mesh.materials.push_back(MeshMaterial{m, glm::vec3(1.0f), 1.0f});  // undefined
            return uint32_t(mesh.materials.size() - 1);
        };
        mesh.triangleMaterials.assign(mesh.triangles.size(), 0);
        uint32_t defaultMaterial = usemtl.front().first > 0 ? find("") : 0;
        size_t next = 0;
        uint32_t cur = defaultMaterial;
        for (size_t t = 0; t < mesh.triangles.size(); ++t) {
            while (next < usemtl.size() && usemtl[next].first <= t)
                cur = find(usemtl[next++].second);
            mesh.triangleMaterials[t] = cur;
        }
    }
    if (!anyNormals) mesh.normals.clear();
    Finish(&mesh, name);
    return mesh;
}

// PLY ---------------------------------------------------------------------------------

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
    Finish(&mesh, name);
    return mesh;
}

// STL ---------------------------------------------------------------------------------

Mesh ParseStl(const std::string &bytes, const std::string &name) {
    Mesh mesh;
    mesh.name = BaseName(name);
    // STL repeats each corner per facet; identical positions are merged so the normals
    // can be smoothed.
    std::unordered_map<uint64_t, std::vector<uint32_t>> byHash;
    auto vertex = [&](glm::vec3 p) {
        uint32_t h[3];
        std::memcpy(h, &p, 12);
        uint64_t k = (uint64_t(h[0]) * 73856093u) ^ (uint64_t(h[1]) * 19349663u) ^
                     (uint64_t(h[2]) * 83492791u);
        std::vector<uint32_t> &bucket = byHash[k];
        for (uint32_t i : bucket)
            if (mesh.positions[i] == p) return i;
        bucket.push_back(uint32_t(mesh.positions.size()));
        mesh.positions.push_back(p);
        return bucket.back();
    };
    uint32_t count = 0;
    if (bytes.size() >= 84) std::memcpy(&count, bytes.data() + 80, 4);
    const bool binary = bytes.size() >= 84 && bytes.size() == 84 + 50 * uint64_t(count);
    if (binary) {
        mesh.triangles.reserve(count);
        for (uint32_t t = 0; t < count; ++t) {
            const char *f = bytes.data() + 84 + 50 * size_t(t);
            glm::uvec3 tri;
            for (int k = 0; k < 3; ++k) {
                float xyz[3];
                std::memcpy(xyz, f + 12 + 12 * k, 12);
                glm::vec3 p(xyz[0], xyz[1], xyz[2]);
                if (!std::isfinite(p.x + p.y + p.z))
                    throw FileError(name,
                                    "facet " + std::to_string(t) + " has a non-finite vertex");
                tri[k] = vertex(p);
            }
            mesh.triangles.push_back(tri);
        }
    } else {
        if (bytes.compare(0, 5, "solid") != 0)
            throw FileError(
                name, "not an STL file: neither \"solid\" text nor a binary file of 84 + 50·" +
                          std::to_string(count) + " bytes (it has " + std::to_string(bytes.size()) +
                          ")");
        std::vector<uint32_t> corners;
        bool inLoop = false;
        ForEachLine(bytes, [&](std::string_view line, size_t lineNo) {
            LineCursor c(line, name, lineNo);
            std::string_view key = c.Token();
            if (key == "vertex") {
                if (!inLoop) c.Fail("vertex outside an outer loop");
                glm::vec3 p;
                for (int i = 0; i < 3; ++i) p[i] = c.Float("vertex coordinate");
                corners.push_back(vertex(p));
            } else if (key == "outer") {
                inLoop = true;
                corners.clear();
            } else if (key == "endloop") {
                if (corners.size() < 3) c.Fail("a facet needs 3 vertices");
                Triangulate(mesh.positions, corners, &mesh.triangles);
                inLoop = false;
            } else if (key != "solid" && key != "facet" && key != "endfacet" && key != "endsolid" &&
                       !key.empty()) {
                c.Fail("unknown statement \"" + std::string(key.substr(0, 40)) + "\"");
            }
        });
    }
    Finish(&mesh, name);
    return mesh;
}

Mesh ReadMesh(const std::string &path) {
    std::string bytes = ReadWholeFile(path);
    std::string ext = std::filesystem::path(path).extension().string();
    for (char &ch : ext) ch = char(std::tolower((unsigned char)ch));
    if (bytes.compare(0, 4, "ply\n") == 0 || bytes.compare(0, 5, "ply\r\n") == 0)
        return ParsePly(bytes, path);
    if (ext == ".stl") return ParseStl(bytes, path);
    if (ext == ".ply") return ParsePly(bytes, path);
    if (ext != ".obj" && !ext.empty() && bytes.compare(0, 5, "solid") == 0)
        return ParseStl(bytes, path);
    std::string dir = std::filesystem::path(path).parent_path().string();
    return ParseObj(bytes, path, dir.empty() ? "." : dir);
}

void WriteObj(const std::string &path, const Mesh &mesh) {
    std::ofstream out(path, std::ios::binary);
    if (!out) throw FileError(path, "cannot create file");
    out << "# fluoray mesh " << mesh.name << "\n";
    char buf[96];
    for (const glm::vec3 &p : mesh.positions) {
        std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", p.x, p.y, p.z);
        out << buf;
    }
    const bool normals = mesh.normals.size() == mesh.positions.size();
    if (normals)
        for (const glm::vec3 &n : mesh.normals) {
            std::snprintf(buf, sizeof buf, "vn %.9g %.9g %.9g\n", n.x, n.y, n.z);
            out << buf;
        }
    for (const glm::uvec3 &t : mesh.triangles) {
        if (normals)
            std::snprintf(buf, sizeof buf, "f %u//%u %u//%u %u//%u\n", t.x + 1, t.x + 1, t.y + 1,
                          t.y + 1, t.z + 1, t.z + 1);
        else
            std::snprintf(buf, sizeof buf, "f %u %u %u\n", t.x + 1, t.y + 1, t.z + 1);
        out << buf;
    }
    if (!out) throw FileError(path, "write failed");
}

}  // namespace fluoray
