// Mesh files: Wavefront OBJ (with its mtllib), PLY (ascii and binary little endian) and
// STL (ascii and binary), read into a Mesh (core/mesh.h).
//
// Conventions, stated once:
// - Errors are fluoray::Error with a message "FILE:LINE: what is wrong" for text formats
//   and "FILE: what is wrong" for binary ones.
// - Polygons with more than three corners are triangulated by ear clipping in the plane
//   of their Newell normal (exact for convex and concave simple polygons; a polygon no
//   ear clipping can cut, such as a self-intersecting one, falls back to a fan).
// - Allocation is bounded by the file: element counts in headers are checked against
//   the bytes that follow before anything is reserved.
// - A mesh without normals gets area-weighted vertex normals (ComputeVertexNormals).
// - OBJ: v, vn, f (v, v/vt, v//vn, v/vt/vn; negative indices count back from the last
//   vertex), g/o start groups, mtllib + usemtl give per-triangle materials (Kd diffuse
//   colour, d opacity or Tr = 1 − d). Texture coordinates, lines, points and smoothing
//   groups are read past. A missing .mtl file is not an error (FluoRender shows the mesh
//   in its default colour); a malformed one is.
#pragma once

#include <string>

#include "core/mesh.h"

namespace fluoray {

// Reads a mesh, choosing the format from the file's first bytes and its extension.
Mesh ReadMesh(const std::string &path);

// OBJ text already in memory. `name` is used in messages; `baseDir` resolves mtllib
// ("" = no material files are read).
Mesh ParseObj(const std::string &text, const std::string &name, const std::string &baseDir);

// Material library text (.mtl) into `mesh->materials` (appending; later names win).
void ParseMtl(const std::string &text, const std::string &name, Mesh *mesh);

Mesh ParsePly(const std::string &bytes, const std::string &name);
Mesh ParseStl(const std::string &bytes, const std::string &name);

// Writes positions, normals and faces as OBJ (materials are not written).
void WriteObj(const std::string &path, const Mesh &mesh);

}  // namespace fluoray
