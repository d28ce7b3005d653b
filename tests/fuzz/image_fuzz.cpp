// libFuzzer target: the 2D image readers of `compare` and `tonemap` (ReadImage: PNG,
// TIFF, OpenEXR), the extension chosen by the input's first bytes as a user's misnamed
// file would be.
#include <cstring>

#include "fuzz/fuzz_util.h"
#include "io/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const char *ext = ".tif";
    if (size >= 4 && std::memcmp(data, "\x89PNG", 4) == 0) ext = ".png";
    if (size >= 4 && std::memcmp(data, "\x76\x2f\x31\x01", 4) == 0) ext = ".exr";
    return fluoray::fuzz::Run(data, size, ext, [](const std::string &p) { fluoray::ReadImage(p); });
}
