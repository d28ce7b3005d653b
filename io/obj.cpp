#include "io/obj.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "core/error.h"
#include "core/text.h"
#include "io/mesh_build.h"
#include "io/mesh_text.h"

namespace fluoray {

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
    FinishMesh(&mesh, name);
    return mesh;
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
