// libFuzzer target: Wavefront OBJ (ParseObj) and its material libraries (ParseMtl).
#include "fuzz/fuzz_util.h"
#include "io/obj.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    fluoray::fuzz::RunText(
        data, size, [](const std::string &text) { fluoray::ParseObj(text, "fuzz.obj", ""); });
    return fluoray::fuzz::RunText(data, size, [](const std::string &text) {
        fluoray::Mesh mesh;
        fluoray::ParseMtl(text, "fuzz.mtl", &mesh);
    });
}
