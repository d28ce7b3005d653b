// OpenEXR writing and reading for image_io (this folder's exr.cpp is the only OpenEXR
// user). `path` is the file touched, `name` the one error messages name (they differ
// while image_io writes to a temporary file).
#pragma once

#include <string>

#include "core/image.h"

namespace fluoray {

// R, G, B, A and Z (depth) as 32-bit float, ZIP compression.
void WriteExr(const std::string &path, const std::string &name, const Image &image);
// Reads R, G, B, A (missing colour → 0, missing alpha → 1) and Z into depth (missing →
// +infinity).
Image ReadExr(const std::string &path);

}  // namespace fluoray
