#include "serve/token.h"

#include <cstdint>
#include <fstream>

#include "core/error.h"

namespace fluoray::serve {

std::string GenerateToken() {
    std::ifstream in("/dev/urandom", std::ios::binary);
    unsigned char bytes[32];
    if (!in.read(reinterpret_cast<char *>(bytes), sizeof bytes))
        throw Error("serve: cannot read /dev/urandom for an access token");
    static const char *hex = "0123456789abcdef";
    std::string token;
    for (unsigned char b : bytes) token += hex[b >> 4], token += hex[b & 15];
    return token;
}

std::string ReadTokenFile(const std::string &path) {
    std::ifstream in(path);
    if (!in) throw FileError(path, "cannot read the token file");
    std::string line;
    std::getline(in, line);
    size_t a = line.find_first_not_of(" \t\r\n"), b = line.find_last_not_of(" \t\r\n");
    std::string token = a == std::string::npos ? "" : line.substr(a, b - a + 1);
    if (token.size() < 16) throw FileError(path, "the token must be at least 16 characters");
    return token;
}

bool TokensEqual(const std::string &expected, const std::string &given) {
    // Every byte of `expected` is compared, whatever the length of `given`.
    uint8_t diff = expected.size() == given.size() ? 0 : 1;
    for (size_t i = 0; i < expected.size(); ++i) {
        uint8_t g = i < given.size() ? uint8_t(given[i]) : 0;
        diff |= uint8_t(expected[i]) ^ g;
    }
    return diff == 0 && !expected.empty();
}

}  // namespace fluoray::serve
