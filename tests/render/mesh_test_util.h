// Meshes made in tests: a UV sphere with its poles on the z axis (so an axis-aligned ray
// through the centre meets it exactly at two vertices, whatever the tessellation), an
// axis-aligned box and a z-facing quad. Normals are the analytic ones.
#pragma once

#include <cmath>

#include "core/mesh.h"

namespace fluoray::test {

inline Mesh MakeSphere(glm::vec3 centre, float radius, int stacks = 24, int slices = 48) {
    Mesh m;
    m.name = "sphere";
    const double pi = 3.14159265358979323846;
    auto add = [&](glm::dvec3 unit) {
        m.positions.push_back(glm::vec3(glm::dvec3(centre) + double(radius) * unit));
        m.normals.push_back(glm::vec3(unit));
        return uint32_t(m.positions.size() - 1);
    };
    uint32_t top = add({0, 0, -1});  // the pole nearest a camera looking along +z
    for (int i = 1; i < stacks; ++i) {
        double th = pi * i / stacks;
        for (int j = 0; j < slices; ++j) {
            double ph = 2.0 * pi * j / slices;
            add({std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), -std::cos(th)});
        }
    }
    uint32_t bottom = add({0, 0, 1});
    auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * slices + (j % slices)); };
    for (int j = 0; j < slices; ++j) m.triangles.push_back({top, ring(1, j + 1), ring(1, j)});
    for (int i = 1; i + 1 < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            m.triangles.push_back({ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)});
            m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)});
        }
    for (int j = 0; j < slices; ++j)
        m.triangles.push_back({bottom, ring(stacks - 1, j), ring(stacks - 1, j + 1)});
    return m;
}

// Axis-aligned box [lo, hi], flat faces (each face its own four vertices and normal).
inline Mesh MakeBox(glm::vec3 lo, glm::vec3 hi) {
    Mesh m;
    m.name = "box";
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            int u = (axis + 1) % 3, v = (axis + 2) % 3;
            glm::vec3 n(0.0f);
            n[axis] = side ? 1.0f : -1.0f;
            uint32_t base = uint32_t(m.positions.size());
            for (int k = 0; k < 4; ++k) {
                glm::vec3 p;
                p[axis] = side ? hi[axis] : lo[axis];
                p[u] = (k == 1 || k == 2) ? hi[u] : lo[u];
                p[v] = (k >= 2) ? hi[v] : lo[v];
                m.positions.push_back(p);
                m.normals.push_back(n);
            }
            m.triangles.push_back({base, base + 1, base + 2});
            m.triangles.push_back({base, base + 2, base + 3});
        }
    return m;
}

// The square [x0, x1] × [y0, y1] at depth z, normal −z.
inline Mesh MakeQuad(float x0, float x1, float y0, float y1, float z) {
    Mesh m;
    m.name = "quad";
    m.positions = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
    m.normals.assign(4, glm::vec3(0, 0, -1));
    m.triangles = {{0, 2, 1}, {0, 3, 2}};
    return m;
}

}  // namespace fluoray::test
