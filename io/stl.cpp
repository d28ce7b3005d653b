#include "io/stl.h"

#include <cmath>
#include <cstring>
#include <string_view>
#include <unordered_map>

#include "core/error.h"
#include "core/text.h"
#include "io/mesh_build.h"
#include "io/mesh_text.h"

namespace fluoray {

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
    FinishMesh(&mesh, name);
    return mesh;
}

}  // namespace fluoray
