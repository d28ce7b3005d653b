// Meshes for the mesh benchmark and the docs picture: an isosurface of a Gaussian-blurred
// channel by marching tetrahedra (each voxel cube cut into six tetrahedra around its main
// diagonal, so the 16-case table is three lines and the surface has no cracks), vertices
// shared along edges and normals from the blurred field's gradient; and a finely
// tessellated UV sphere. World coordinates: voxel centres at (i + ½)·spacing.
#pragma once

#include <cmath>
#include <unordered_map>
#include <vector>

#include "core/mesh.h"
#include "core/volume.h"

namespace fluoray {

// Separable Gaussian of standard deviation sigmaVoxels (per axis), as float.
inline std::vector<float> BlurVolume(const Volume &v, float sigmaVoxels) {
    const glm::ivec3 n = v.size;
    std::vector<float> a(v.VoxelCount()), b(v.VoxelCount());
    for (int z = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
            for (int x = 0; x < n.x; ++x) a[v.Index(x, y, z)] = v.Value(x, y, z);
    int r = std::max(1, int(std::ceil(3.0f * sigmaVoxels)));
    std::vector<float> w(2 * r + 1);
    float sum = 0.0f;
    for (int i = -r; i <= r; ++i)
        sum += w[i + r] = std::exp(-0.5f * i * i / (sigmaVoxels * sigmaVoxels));
    for (float &x : w) x /= sum;
    for (int axis = 0; axis < 3; ++axis) {
        for (int z = 0; z < n.z; ++z)
            for (int y = 0; y < n.y; ++y)
                for (int x = 0; x < n.x; ++x) {
                    glm::ivec3 p(x, y, z);
                    float s = 0.0f;
                    for (int i = -r; i <= r; ++i) {
                        glm::ivec3 q = p;
                        q[axis] = std::clamp(p[axis] + i, 0, n[axis] - 1);
                        s += w[i + r] * a[v.Index(q.x, q.y, q.z)];
                    }
                    b[v.Index(x, y, z)] = s;
                }
        std::swap(a, b);
    }
    return a;
}

// The isosurface f = level of a field on v's grid.
inline Mesh Isosurface(const std::vector<float> &f, const Volume &v, float level) {
    Mesh m;
    m.name = "isosurface";
    const glm::ivec3 n = v.size;
    const glm::dvec3 s = v.spacing;
    auto at = [&](int x, int y, int z) { return f[v.Index(x, y, z)]; };
    auto grad = [&](int x, int y, int z) {
        auto c = [&](int xx, int yy, int zz) {
            return at(std::clamp(xx, 0, n.x - 1), std::clamp(yy, 0, n.y - 1),
                      std::clamp(zz, 0, n.z - 1));
        };
        return glm::vec3((c(x + 1, y, z) - c(x - 1, y, z)) / float(s.x),
                         (c(x, y + 1, z) - c(x, y - 1, z)) / float(s.y),
                         (c(x, y, z + 1) - c(x, y, z - 1)) / float(s.z));
    };
    std::unordered_map<uint64_t, uint32_t> edgeVertex;
    auto vertexOn = [&](glm::ivec3 pa, glm::ivec3 pb) {
        uint64_t ia = v.Index(pa.x, pa.y, pa.z), ib = v.Index(pb.x, pb.y, pb.z);
        if (ia > ib) std::swap(ia, ib), std::swap(pa, pb);
        uint64_t key = ia << 32 | ib;  // exact for grids under 2^32 voxels
        auto [it, fresh] = edgeVertex.try_emplace(key, uint32_t(m.positions.size()));
        if (fresh) {
            float fa = at(pa.x, pa.y, pa.z), fb = at(pb.x, pb.y, pb.z);
            float t = (level - fa) / (fb - fa);
            glm::vec3 ga = grad(pa.x, pa.y, pa.z), gb = grad(pb.x, pb.y, pb.z);
            glm::dvec3 wa = (glm::dvec3(pa) + 0.5) * s, wb = (glm::dvec3(pb) + 0.5) * s;
            m.positions.push_back(glm::vec3(wa + double(t) * (wb - wa)));
            glm::vec3 g = -(ga + t * (gb - ga));
            float len = glm::length(g);
            m.normals.push_back(len > 0.0f ? g / len : glm::vec3(0, 0, 1));
        }
        return it->second;
    };
    static const int kTets[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7},
                                    {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};
    for (int z = 0; z + 1 < n.z; ++z)
        for (int y = 0; y + 1 < n.y; ++y)
            for (int x = 0; x + 1 < n.x; ++x) {
                glm::ivec3 corner[8];
                bool in[8];
                int count = 0;
                for (int c = 0; c < 8; ++c) {
                    corner[c] = {x + (c & 1), y + ((c >> 1) & 1), z + ((c >> 2) & 1)};
                    in[c] = at(corner[c].x, corner[c].y, corner[c].z) > level;
                    count += in[c];
                }
                if (count == 0 || count == 8) continue;
                for (const int *t : kTets) {
                    int ins[4], outs[4], ni = 0, no = 0;
                    for (int k = 0; k < 4; ++k) (in[t[k]] ? ins[ni++] : outs[no++]) = t[k];
                    if (ni == 0 || ni == 4) continue;
                    if (ni == 1 || ni == 3) {
                        const int lone = ni == 1 ? ins[0] : outs[0];
                        const int *others = ni == 1 ? outs : ins;
                        m.triangles.push_back({vertexOn(corner[lone], corner[others[0]]),
                                               vertexOn(corner[lone], corner[others[1]]),
                                               vertexOn(corner[lone], corner[others[2]])});
                    } else {
                        uint32_t a = vertexOn(corner[ins[0]], corner[outs[0]]);
                        uint32_t b = vertexOn(corner[ins[0]], corner[outs[1]]);
                        uint32_t c = vertexOn(corner[ins[1]], corner[outs[1]]);
                        uint32_t d = vertexOn(corner[ins[1]], corner[outs[0]]);
                        m.triangles.push_back({a, b, c});
                        m.triangles.push_back({a, c, d});
                    }
                }
            }
    return m;
}

// A unit UV sphere of 2·slices·(stacks − 1) triangles, poles on z.
inline Mesh UnitSphere(int stacks, int slices) {
    Mesh m;
    m.name = "sphere";
    const double pi = 3.14159265358979323846;
    auto add = [&](glm::dvec3 p) {
        m.positions.push_back(glm::vec3(p));
        m.normals.push_back(glm::vec3(p));
    };
    add({0, 0, -1});
    for (int i = 1; i < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            double th = pi * i / stacks, ph = 2.0 * pi * j / slices;
            add({std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), -std::cos(th)});
        }
    add({0, 0, 1});
    const uint32_t bottom = uint32_t(m.positions.size() - 1);
    auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * slices + (j % slices)); };
    for (int j = 0; j < slices; ++j) m.triangles.push_back({0, ring(1, j + 1), ring(1, j)});
    for (int i = 1; i + 1 < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            m.triangles.push_back({ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)});
            m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)});
        }
    for (int j = 0; j < slices; ++j)
        m.triangles.push_back({bottom, ring(stacks - 1, j), ring(stacks - 1, j + 1)});
    return m;
}

}  // namespace fluoray
