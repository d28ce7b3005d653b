// libFuzzer target: ReadPvxml on arbitrary bytes (see fuzz_util.h).
#include "fuzz/fuzz_util.h"
#include "io/pvxml.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::Run(data, size, ".xml",
                              [](const std::string &p) { fluoray::ReadPvxml(p); });
}
