// JPEG (baseline and progressive, 8-bit) on libjpeg; this folder's jpeg.cpp is the only
// libjpeg user. Grey images decode to one channel, colour (YCbCr or RGB) to three; CMYK
// and 12-bit JPEGs are refused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "io/plane_image.h"

namespace fluoray {

// Decodes JPEG bytes; `name` is the file error messages name. The header's size is
// checked against `maxPixels` before anything is allocated.
PlaneImage DecodeJpeg(const std::string &name, const uint8_t *data, size_t size,
                      uint64_t maxPixels);

// A whole JPEG file.
PlaneImage ReadJpegPlane(const std::string &path);

}  // namespace fluoray
