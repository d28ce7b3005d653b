// JSON text (scene files, key frames) parsed with a bound on its nesting: a hostile file
// of a few kilobytes of "[[[[..." would otherwise build a value whose recursive printing
// or comparison overflows the stack. Scene files nest about eight levels deep.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace fluoray {

constexpr int kMaxJsonDepth = 64;

// Parses `text`; throws fluoray::Error "NAME: not valid JSON: ..." on a syntax error and
// "NAME: JSON nested deeper than 64 levels" past kMaxJsonDepth.
nlohmann::json ParseJsonText(const std::string &text, const std::string &name);

}  // namespace fluoray
