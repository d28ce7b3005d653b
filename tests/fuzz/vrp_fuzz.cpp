// libFuzzer target: FluoRender project files (ParseProject), data files not checked.
#include "fuzz/fuzz_util.h"
#include "io/vrp.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::RunText(data, size, [](const std::string &text) {
        std::vector<std::string> warnings;
        fluoray::ParseProject(text, "fuzz.vrp", "", &warnings, false);
    });
}
