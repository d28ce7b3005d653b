// libFuzzer target: ReadOib on arbitrary bytes (see fuzz_util.h).
#include "fuzz/fuzz_util.h"
#include "io/oib.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::Run(data, size, ".oib",
                              [](const std::string &p) { fluoray::ReadOib(p); });
}
