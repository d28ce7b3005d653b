// Key frames of a movie, kept in a scene file beside the scene under a top-level
// "keyframes" array (docs: each key is an object, every member but "frame" optional):
//   {"frame": 0, "easing": "smoothstep",
//    "camera": {"azimuth": 0, "elevation": 0, "roll": 0, "zoom": 1},
//    "time": 0,
//    "clip": {"lo": [0, 0, 0], "hi": [1, 1, 1]},
//    "tf": {"gamma3d": 0.7, "alpha": 0.5, ...}}
// Each parameter is its own track: between two keys that set it, it is interpolated by
// the easing of the earlier key (linear, or smoothstep 3u² − 2u³ of the fraction u), and
// before the first and after the last key that sets it, held. "time" is rounded to the
// nearest time point; clip and tf values apply to every channel. Angles are in degrees
// and interpolate as numbers (0 → 360 turns a full circle).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/scene.h"

namespace fluoray {

enum class Easing { Linear, SmoothStep };
bool ParseEasing(const std::string &name, Easing *easing);  // "linear", "smoothstep"
// The eased fraction for u in [0, 1].
double Ease(Easing easing, double u);

struct Keyframe {
    int frame = 0;
    bool hasEasing = false;
    Easing easing = Easing::Linear;  // of the stretch from this key to the next
    // Parameter name → value: "camera.azimuth", "camera.zoom", "time", "clip.lo.x",
    // "clip.hi.z", "tf.alpha", ...
    std::map<std::string, double> values;
};

// The "keyframes" of scene JSON text (empty when there are none), keys sorted by frame.
// Errors name the file and the JSON path ("s.json: /keyframes/1/tf/alpah: unknown ...").
std::vector<Keyframe> ParseKeyframes(const std::string &text, const std::string &name);
// The scene JSON text without its "keyframes" member, for ParseScene.
std::string WithoutKeyframes(const std::string &text, const std::string &name);

// Every tracked parameter's value at movie frame `frame`.
std::map<std::string, double> KeyframeValues(const std::vector<Keyframe> &keys, double frame,
                                             Easing defaultEasing);
// Sets the scene's parameters from KeyframeValues (camera, frame, clips, tf).
void ApplyKeyframeValues(const std::map<std::string, double> &values, Scene *scene);

}  // namespace fluoray
