// JPEG XR (HD Photo) on jxrlib; this folder's jxr.cpp is the only jxrlib user. Zeiss
// stores CZI subblocks in it. Grey 8- and 16-bit and 32-bit float images decode to one
// channel, 24-bit BGR/RGB and 48-bit RGB to three (in R, G, B order); other pixel
// formats are refused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "io/plane_image.h"

namespace fluoray {

// Decodes a JPEG XR codestream; `name` is the file error messages name. The header's
// size is checked against `maxPixels` before anything is allocated.
PlaneImage DecodeJxr(const std::string &name, const uint8_t *data, size_t size, uint64_t maxPixels);

}  // namespace fluoray
