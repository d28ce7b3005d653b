// fluoray::Error: the one exception type. It is thrown at the edges (readers, writers,
// scene parsing, argument checking) and caught once in cli/. Kernels never throw.
#pragma once

#include <stdexcept>
#include <string>

namespace fluoray {

class Error : public std::runtime_error {
  public:
    explicit Error(const std::string &message) : std::runtime_error(message) {}
};

// Error whose message starts with the file it concerns: "FILE: what is wrong".
inline Error FileError(const std::string &path, const std::string &what) {
    return Error(path + ": " + what);
}

}  // namespace fluoray
