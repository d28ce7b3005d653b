// STL, ascii and binary (conventions: io/mesh_file.h).
#pragma once

#include <string>

#include "core/mesh.h"

namespace fluoray {

Mesh ParseStl(const std::string &bytes, const std::string &name);

}  // namespace fluoray
