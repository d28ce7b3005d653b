// libFuzzer target: scene JSON (ParseScene) and the JSON text written back
// (SceneToJson) parsed again.
#include "fuzz/fuzz_util.h"
#include "io/scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::RunText(data, size, [](const std::string &text) {
        fluoray::Scene scene = fluoray::ParseScene(text, "fuzz.json", "");
        fluoray::ParseScene(fluoray::SceneToJson(scene), "fuzz-again.json", "");
    });
}
