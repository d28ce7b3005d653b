// Stanford PLY, ascii and binary little endian: vertex x, y, z (nx, ny, nz when given)
// and face vertex-index lists (conventions: io/mesh_file.h).
#pragma once

#include <string>

#include "core/mesh.h"

namespace fluoray {

Mesh ParsePly(const std::string &bytes, const std::string &name);

}  // namespace fluoray
