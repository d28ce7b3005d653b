#include "io/mesh_build.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace fluoray {

namespace {

// Polygons with more corners than this are fanned: ear clipping is quadratic.
constexpr size_t kMaxEarClipCorners = 1024;

}  // namespace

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

void FinishMesh(Mesh *mesh, const std::string &name) {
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

}  // namespace fluoray
