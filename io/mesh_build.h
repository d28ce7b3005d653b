// Turning a mesh file's polygons into fluoray's Mesh (core/mesh.h), the same way for every
// mesh format.
// - Polygons with more than three corners are triangulated by ear clipping in the plane
//   of their Newell normal (exact for convex and concave simple polygons; a polygon no
//   ear clipping can cut, such as a self-intersecting one, falls back to a fan).
// - A mesh without normals gets area-weighted vertex normals (ComputeVertexNormals).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace fluoray {

// Appends the triangles of the polygon `corners` (indices into `pos`) to *out.
void Triangulate(const std::vector<glm::vec3> &pos, const std::vector<uint32_t> &corners,
                 std::vector<glm::uvec3> *out);

// Checks that the mesh has faces (naming `name`), normalises given normals and fills the
// missing ones with area-weighted vertex normals.
void FinishMesh(Mesh *mesh, const std::string &name);

}  // namespace fluoray
