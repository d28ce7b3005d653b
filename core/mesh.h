// Mesh: a triangle mesh shown together with the volumes (spec section 9), and its look.
//
// Conventions, stated once:
// - Positions are in the mesh's own units; MeshTransform maps them into world space
//   (microns, where a volume spans [0, n·s]). FluoRender uses OBJ vertices as written, so
//   the identity transform lines a mesh written in microns up with the volume.
// - Triangles index `positions` (and `normals`, when present: one normal per position).
// - Colours are linear RGB in [0, 1]; `alpha` is the mesh opacity (1 = opaque).
// - Shading is FluoRender's mesh headlight ([C] FLIVR/MshShader.cpp), two-sided:
//   rgb = max(λ·Kd + Ks·λ^shininess, Ka) with λ = |n·l|, l the view direction (the light
//   sits at the eye, so the half vector is l). [C] takes the specular term one-sided,
//   max(h·n, 0); meshes from files face either way, so fluoray uses |h·n| = λ there too.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace fluoray {

// A material of the file (OBJ usemtl / mtllib): diffuse colour Kd and opacity d.
struct MeshMaterial {
    std::string name;
    glm::vec3 diffuse{1.0f};
    float alpha = 1.0f;
    bool operator==(const MeshMaterial &) const = default;
};

// A named run of triangles (OBJ g / o).
struct MeshGroup {
    std::string name;
    uint32_t firstTriangle = 0, triangleCount = 0;
    bool operator==(const MeshGroup &) const = default;
};

// world = translate + pivot + R·S·(p − pivot), R = Rx·Ry·Rz (degrees, FluoRender's order:
// z is applied first). The pivot is the origin by default so that `scale` maps a mesh
// written in voxels onto a volume in microns (scale = spacing); FluoRender pivots about
// the mesh centre, which a scene states with pivot = that centre.
struct MeshTransform {
    glm::dvec3 translate{0.0};
    glm::dvec3 rotateDeg{0.0};
    glm::dvec3 scale{1.0};
    glm::dvec3 pivot{0.0};
    bool operator==(const MeshTransform &) const = default;
};

// FluoRender's mesh material ([C] MeshData): ambient 0.3·colour, specular 0.2 grey,
// shininess 30; mesh alpha 0.7 (spec section 9).
struct MeshLook {
    glm::vec3 color{1.0f};  // Kd, unless the file's materials are used
    float alpha = 0.7f;
    float ambient = 0.3f;   // Ka = ambient·Kd
    float specular = 0.2f;  // Ks, grey
    float shininess = 30.0f;
    // Where the file gives materials (OBJ usemtl), use their Kd and d per triangle
    // (d multiplied by `alpha`) instead of `color`.
    bool fileMaterials = true;
    bool operator==(const MeshLook &) const = default;
};

struct Mesh {
    std::string name;  // file name or group
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;     // empty, or one per position
    std::vector<glm::uvec3> triangles;  // counter-clockwise as written (either side is lit)
    std::vector<MeshMaterial> materials;
    std::vector<uint32_t> triangleMaterials;  // empty, or an index into materials per triangle
    std::vector<MeshGroup> groups;
    MeshLook look;
    MeshTransform transform;
    bool visible = true;
    bool operator==(const Mesh &) const = default;
};

// Area-weighted vertex normals (each face's cross product summed into its corners):
// smooth shading for files that give no normals. Degenerate corners get (0, 0, 1).
inline void ComputeVertexNormals(Mesh *mesh) {
    std::vector<glm::vec3> n(mesh->positions.size(), glm::vec3(0.0f));
    for (const glm::uvec3 &t : mesh->triangles) {
        glm::vec3 a = mesh->positions[t.x], b = mesh->positions[t.y], c = mesh->positions[t.z];
        glm::vec3 f = glm::cross(b - a, c - a);
        n[t.x] += f, n[t.y] += f, n[t.z] += f;
    }
    for (glm::vec3 &v : n) {
        float len = glm::length(v);
        v = len > 0.0f ? v / len : glm::vec3(0.0f, 0.0f, 1.0f);
    }
    mesh->normals = std::move(n);
}

}  // namespace fluoray
