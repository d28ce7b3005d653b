// Mesh files (OBJ, PLY, STL) read into a Mesh (core/mesh.h), the format chosen from the
// file's first bytes and its extension.
//
// Conventions of every mesh reader (io/obj.h, io/ply.h, io/stl.h), stated once:
// - Errors are fluoray::Error with a message "FILE:LINE: what is wrong" for text formats
//   and "FILE: what is wrong" for binary ones.
// - Allocation is bounded by the file: element counts in headers are checked against
//   the bytes that follow before anything is reserved.
// - Polygons are triangulated and missing normals computed as io/mesh_build.h says.
#pragma once

#include <string>

#include "core/mesh.h"

namespace fluoray {

Mesh ReadMesh(const std::string &path);

}  // namespace fluoray
