// libFuzzer target: ReadPlaneImageFile (a PNG or JPEG slice) on arbitrary bytes (see
// fuzz_util.h); the JPEG decoder also reads CZI's JPEG subblocks.
#include "fuzz/fuzz_util.h"
#include "io/slices.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::Run(data, size, ".img",
                              [](const std::string &p) { fluoray::ReadPlaneImageFile(p); });
}
