// libFuzzer target: ReadNd2 on arbitrary bytes (see fuzz_util.h).
#include "fuzz/fuzz_util.h"
#include "io/nd2.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::Run(data, size, ".nd2",
                              [](const std::string &p) { fluoray::ReadNd2(p); });
}
