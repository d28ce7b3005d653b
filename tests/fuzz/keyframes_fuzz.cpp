// libFuzzer target: a scene's "keyframes" (ParseKeyframes, WithoutKeyframes) and their
// values at a few frames, applied to a default scene.
#include "fuzz/fuzz_util.h"
#include "io/keyframes.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    return fluoray::fuzz::RunText(data, size, [](const std::string &text) {
        std::vector<fluoray::Keyframe> keys = fluoray::ParseKeyframes(text, "fuzz.json");
        (void)fluoray::WithoutKeyframes(text, "fuzz.json");
        if (keys.empty()) return;
        for (double frame : {-1.0, 0.0, 0.5, double(keys.back().frame), 1e9}) {
            fluoray::Scene scene;
            fluoray::ApplyKeyframeValues(
                fluoray::KeyframeValues(keys, frame, fluoray::Easing::SmoothStep), &scene);
        }
    });
}
