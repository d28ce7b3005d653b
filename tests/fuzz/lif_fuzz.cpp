// libFuzzer target: ReadLif on arbitrary bytes (see fuzz_util.h).
#include "fuzz/fuzz_util.h"
#include "io/lif.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::Run(data, size, ".lif",
                              [](const std::string &p) { fluoray::ReadLif(p); });
}
