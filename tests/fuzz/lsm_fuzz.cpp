// libFuzzer target: ReadLsm on arbitrary bytes (see fuzz_util.h).
#include "fuzz/fuzz_util.h"
#include "io/lsm.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::Run(data, size, ".lsm",
                              [](const std::string &p) { fluoray::ReadLsm(p); });
}
