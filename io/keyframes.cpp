#include "io/keyframes.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/json_text.h"

namespace fluoray {

namespace {

using nlohmann::json;

// Numeric transfer-function parameters a key may set (scene-file spelling).
struct TfParam {
    const char *name;
    float TransferFunction::*field;
    double lo, hi;
};
const TfParam kTfParams[] = {
    {"gamma3d", &TransferFunction::gamma3d, 0.01, 10.0},
    {"offset", &TransferFunction::offset, 1e-4, 100.0},
    {"boundary", &TransferFunction::boundary, 0.0, 1.0},
    {"low", &TransferFunction::low, 0.0, 1.0},
    {"high", &TransferFunction::high, 0.0, 1.0},
    {"softness", &TransferFunction::softness, 0.0, 1.0},
    {"luminance", &TransferFunction::luminance, 0.0, 10.0},
    {"alpha", &TransferFunction::alpha, 0.0, 1.0},
    {"sample_rate", &TransferFunction::sampleRate, 0.01, 16.0},
    {"low_shading", &TransferFunction::lowShading, 0.0, 2.0},
    {"high_shading", &TransferFunction::highShading, 0.0, 100.0},
};

[[noreturn]] void Fail(const std::string &name, const std::string &at, const std::string &what) {
    throw Error(name + ": " + at + ": " + what);
}

double Number(const json &j, const std::string &name, const std::string &at, double lo, double hi) {
    if (!j.is_number()) Fail(name, at, "expected a number");
    double v = j.get<double>();
    if (!(v >= lo && v <= hi))
        Fail(name, at,
             std::to_string(v) + " is outside " + std::to_string(lo) + " to " + std::to_string(hi));
    return v;
}

json Parse(const std::string &text, const std::string &name) {
    return ParseJsonText(text, name);
}

}  // namespace

bool ParseEasing(const std::string &name, Easing *easing) {
    if (name == "linear") return *easing = Easing::Linear, true;
    if (name == "smoothstep") return *easing = Easing::SmoothStep, true;
    return false;
}

double Ease(Easing easing, double u) {
    u = std::clamp(u, 0.0, 1.0);
    return easing == Easing::SmoothStep ? u * u * (3.0 - 2.0 * u) : u;
}

std::vector<Keyframe> ParseKeyframes(const std::string &text, const std::string &name) {
    const json root = Parse(text, name);
    std::vector<Keyframe> keys;
    if (!root.is_object() || !root.contains("keyframes")) return keys;
    const json &arr = root.at("keyframes");
    if (!arr.is_array()) Fail(name, "/keyframes", "expected an array of key frames");
    for (size_t i = 0; i < arr.size(); ++i) {
        const std::string at = "/keyframes/" + std::to_string(i);
        const json &k = arr[i];
        if (!k.is_object()) Fail(name, at, "expected an object");
        Keyframe key;
        if (!k.contains("frame")) Fail(name, at + "/frame", "missing");
        if (!k.at("frame").is_number_integer()) Fail(name, at + "/frame", "expected an integer");
        long long f = k.at("frame").get<long long>();
        if (f < 0 || f > (1 << 24)) Fail(name, at + "/frame", "must be 0 to 16777216");
        key.frame = int(f);
        for (auto it = k.begin(); it != k.end(); ++it) {
            const std::string &member = it.key();
            const std::string mat = at + "/" + member;
            const json &v = it.value();
            if (member == "frame") continue;
            if (member == "easing") {
                if (!v.is_string() || !ParseEasing(v.get<std::string>(), &key.easing))
                    Fail(name, mat, "expected \"linear\" or \"smoothstep\"");
                key.hasEasing = true;
            } else if (member == "time") {
                key.values["time"] = Number(v, name, mat, 0.0, double(1 << 24));
            } else if (member == "camera") {
                if (!v.is_object()) Fail(name, mat, "expected an object");
                for (auto c = v.begin(); c != v.end(); ++c) {
                    const std::string cat = mat + "/" + c.key();
                    if (c.key() == "azimuth" || c.key() == "elevation" || c.key() == "roll")
                        key.values["camera." + c.key()] = Number(c.value(), name, cat, -1e6, 1e6);
                    else if (c.key() == "zoom")
                        key.values["camera.zoom"] = Number(c.value(), name, cat, 1e-6, 1e6);
                    else
                        Fail(name, cat, "unknown key (azimuth, elevation, roll, zoom)");
                }
            } else if (member == "clip") {
                if (!v.is_object()) Fail(name, mat, "expected an object");
                for (auto c = v.begin(); c != v.end(); ++c) {
                    const std::string cat = mat + "/" + c.key();
                    if (c.key() != "lo" && c.key() != "hi") Fail(name, cat, "unknown key (lo, hi)");
                    if (!c.value().is_array() || c.value().size() != 3)
                        Fail(name, cat, "expected [x, y, z]");
                    for (int a = 0; a < 3; ++a)
                        key.values["clip." + c.key() + "." + "xyz"[a]] = Number(
                            c.value()[size_t(a)], name, cat + "/" + std::to_string(a), 0.0, 1.0);
                }
            } else if (member == "tf") {
                if (!v.is_object()) Fail(name, mat, "expected an object");
                for (auto c = v.begin(); c != v.end(); ++c) {
                    const std::string cat = mat + "/" + c.key();
                    const TfParam *p = nullptr;
                    for (const TfParam &q : kTfParams)
                        if (c.key() == q.name) p = &q;
                    if (!p) Fail(name, cat, "unknown transfer-function parameter");
                    key.values["tf." + c.key()] = Number(c.value(), name, cat, p->lo, p->hi);
                }
            } else {
                Fail(name, mat, "unknown key (frame, easing, camera, time, clip, tf)");
            }
        }
        if (!keys.empty() && key.frame <= keys.back().frame)
            Fail(name, at + "/frame", "key frames must be in increasing frame order");
        keys.push_back(std::move(key));
    }
    return keys;
}

std::string WithoutKeyframes(const std::string &text, const std::string &name) {
    json root = Parse(text, name);
    if (root.is_object()) root.erase("keyframes");
    return root.dump();
}

std::map<std::string, double> KeyframeValues(const std::vector<Keyframe> &keys, double frame,
                                             Easing defaultEasing) {
    std::map<std::string, double> out;
    std::map<std::string, bool> names;
    for (const Keyframe &k : keys)
        for (const auto &kv : k.values) names[kv.first] = true;
    for (const auto &entry : names) {
        const std::string &p = entry.first;
        // The last key at or before `frame` that sets p, and the first after it.
        const Keyframe *before = nullptr, *after = nullptr;
        for (const Keyframe &k : keys) {
            if (!k.values.count(p)) continue;
            if (k.frame <= frame)
                before = &k;
            else if (!after)
                after = &k;
        }
        if (!before) {
            out[p] = after->values.at(p);
        } else if (!after) {
            out[p] = before->values.at(p);
        } else {
            double u = (frame - before->frame) / double(after->frame - before->frame);
            double e = Ease(before->hasEasing ? before->easing : defaultEasing, u);
            double a = before->values.at(p), b = after->values.at(p);
            out[p] = a + (b - a) * e;
        }
    }
    return out;
}

void ApplyKeyframeValues(const std::map<std::string, double> &values, Scene *scene) {
    ViewAngles &angles = scene->camera.settings.angles;
    for (const auto &[p, v] : values) {
        if (p == "camera.azimuth")
            angles.azimuth = v;
        else if (p == "camera.elevation")
            angles.elevation = v;
        else if (p == "camera.roll")
            angles.roll = v;
        else if (p == "camera.zoom")
            scene->camera.settings.zoom = v;
        else if (p == "time")
            scene->frame = int(std::lround(v));
        else if (p.rfind("clip.", 0) == 0) {
            const bool lo = p[5] == 'l';
            const int axis = p.back() - 'x';
            for (Group &g : scene->layers)
                for (Channel &c : g.channels) (lo ? c.clip.lo : c.clip.hi)[axis] = float(v);
        } else if (p.rfind("tf.", 0) == 0) {
            for (const TfParam &q : kTfParams)
                if (p.compare(3, std::string::npos, q.name) == 0)
                    for (Group &g : scene->layers)
                        for (Channel &c : g.channels) c.tf.*q.field = float(v);
        }
    }
}

}  // namespace fluoray
