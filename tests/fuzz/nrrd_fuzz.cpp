// libFuzzer target: ReadNrrd on arbitrary bytes (see fuzz_util.h).
#include "fuzz/fuzz_util.h"
#include "io/nrrd.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::Run(data, size, ".nrrd",
                              [](const std::string &p) { fluoray::ReadNrrd(p); });
}
