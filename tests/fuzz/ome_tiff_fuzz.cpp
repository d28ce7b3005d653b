// libFuzzer target: ReadOmeTiff on arbitrary bytes (see fuzz_util.h).
#include "fuzz/fuzz_util.h"
#include "io/ome_tiff.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::Run(data, size, ".ome.tif",
                              [](const std::string &p) { fluoray::ReadOmeTiff(p); });
}
