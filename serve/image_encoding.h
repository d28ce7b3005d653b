// Frames as bytes for the wire: 8-bit RGB PNG or JPEG encoded in memory. Colour is
// clamped to [0, 1] (NaN → 0) and stored as round(v·255), as io/png.h writes files.
// Full-quality downloads (16-bit PNG and TIFF, EXR) go through io/image_io.h instead.
#pragma once

#include <string>

#include "core/image.h"

namespace fluoray::serve {

// zlibLevel 1 (fast) suits interactive frames; 6 the still downloads.
std::string EncodePng(const Image &image, int zlibLevel = 1);
// quality 1–100.
std::string EncodeJpeg(const Image &image, int quality = 85);

}  // namespace fluoray::serve
