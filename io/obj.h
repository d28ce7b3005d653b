// Wavefront OBJ with its material library (conventions: io/mesh_file.h).
// v, vn, f (v, v/vt, v//vn, v/vt/vn; negative indices count back from the last vertex),
// g/o start groups, mtllib + usemtl give per-triangle materials (Kd diffuse colour, d
// opacity or Tr = 1 − d). Texture coordinates, lines, points and smoothing groups are read
// past. A missing .mtl file is not an error (FluoRender shows the mesh in its default
// colour); a malformed one is.
#pragma once

#include <string>

#include "core/mesh.h"

namespace fluoray {

// OBJ text already in memory. `name` is used in messages; `baseDir` resolves mtllib
// ("" = no material files are read).
Mesh ParseObj(const std::string &text, const std::string &name, const std::string &baseDir);

// Material library text (.mtl) into `mesh->materials` (appending; later names win).
void ParseMtl(const std::string &text, const std::string &name, Mesh *mesh);

// Writes positions, normals and faces as OBJ (materials are not written).
void WriteObj(const std::string &path, const Mesh &mesh);

}  // namespace fluoray
