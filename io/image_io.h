// Writing and reading rendered images, by file extension:
//   .exr          OpenEXR: R, G, B, A float32 plus a Z channel (depth). Always float.
//   .png          PNG RGB, 8-bit (default) or 16-bit (bits = 16); colour clamped to [0, 1].
//   .tif / .tiff  TIFF RGBA contiguous: float32 (default) or 16-bit (bits = 16).
// Colour is written as stored in the Image (after the view pass: displayed colour,
// background included; alpha is coverage).
#pragma once

#include <string>

#include "core/image.h"

namespace fluoray {

struct WriteOptions {
    int bits = 0;  // 0: the format's default; 8, 16 or 32 where the format allows
};

// Throws fluoray::Error naming the file on an unknown extension or a write failure.
void WriteImage(const std::string &path, const Image &image, const WriteOptions &options = {});

// Reads an image written by WriteImage (EXR, PNG, TIFF); 8/16-bit values are scaled to
// [0, 1]. Depth is read from an EXR's Z channel when present, else +infinity.
Image ReadImage(const std::string &path);

// True when the extension is one WriteImage knows.
bool IsImageExtension(const std::string &path);

}  // namespace fluoray
