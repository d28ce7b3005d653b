#include "render/render_options.h"

namespace fluoray {

const char *EngineName(Engine engine) {
    return engine == Engine::Reference ? "reference" : "fast";
}

bool ParseEngine(const std::string &name, Engine *engine) {
    if (name == "fast")
        *engine = Engine::Fast;
    else if (name == "reference")
        *engine = Engine::Reference;
    else
        return false;
    return true;
}

}  // namespace fluoray
