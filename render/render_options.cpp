#include "render/render_options.h"

#include <fstream>
#include <sstream>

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

uint64_t DefaultMemoryBudgetBytes() {
    std::ifstream in("/proc/meminfo");
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream s(line);
        std::string key;
        uint64_t kb = 0;
        if (s >> key >> kb && key == "MemAvailable:" && kb > 0) return kb * 1024 / 2;
    }
    return uint64_t(2) << 30;
}

}  // namespace fluoray
