// libFuzzer target: PLY meshes, ascii and binary (ParsePly).
#include "fuzz/fuzz_util.h"
#include "io/ply.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::RunText(
        data, size, [](const std::string &bytes) { fluoray::ParsePly(bytes, "fuzz.ply"); });
}
