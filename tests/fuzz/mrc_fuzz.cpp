// libFuzzer target: ReadMrc on arbitrary bytes (see fuzz_util.h).
#include "fuzz/fuzz_util.h"
#include "io/mrc.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::Run(data, size, ".mrc",
                              [](const std::string &p) { fluoray::ReadMrc(p); });
}
