#include "io/json_text.h"

#include "core/error.h"

namespace fluoray {

nlohmann::json ParseJsonText(const std::string &text, const std::string &name) {
    using nlohmann::json;
    // The callback sees every value's depth as the parser builds it; returning false for
    // none keeps them all, throwing stops the parse before anything deeper is built.
    auto bound = [&](int depth, json::parse_event_t, json &) {
        if (depth > kMaxJsonDepth)
            throw Error(name + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                        " levels");
        return true;
    };
    try {
        return json::parse(text, bound);
    } catch (const json::parse_error &e) {
        throw Error(name + ": not valid JSON: " + e.what());
    }
}

}  // namespace fluoray
