// libFuzzer target: STL meshes, ascii and binary (ParseStl).
#include "fuzz/fuzz_util.h"
#include "io/stl.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::RunText(
        data, size, [](const std::string &bytes) { fluoray::ParseStl(bytes, "fuzz.stl"); });
}
