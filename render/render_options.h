// How to render a scene, as opposed to what it shows (core/scene.h): the choices that
// change the schedule but never the picture's meaning. Threads are process-wide
// (core/parallel.h, SetThreadCount).
#pragma once

#include <string>

namespace fluoray {

enum class Engine {
    Fast,       // the packet and per-ray marchers with empty-space skipping
    Reference,  // the plain reference integrator: the same image bit for bit, only slower
};
const char *EngineName(Engine engine);  // "fast", "reference"
bool ParseEngine(const std::string &name, Engine *engine);

struct RenderOptions {
    Engine engine = Engine::Fast;
};

}  // namespace fluoray
