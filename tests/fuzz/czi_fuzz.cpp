// libFuzzer target: ReadCzi on arbitrary bytes (see fuzz_util.h).
#include "fuzz/fuzz_util.h"
#include "io/czi.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::Run(data, size, ".czi",
                              [](const std::string &p) { fluoray::ReadCzi(p); });
}
