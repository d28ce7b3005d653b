// The access token of a service bound to anything but loopback: 32 random bytes as hex,
// from /dev/urandom or read from a file, and a comparison that takes the same time
// whatever the guess (no timing hints).
#pragma once

#include <string>

namespace fluoray::serve {

// 64 hex digits from /dev/urandom. Throws fluoray::Error when it cannot be read.
std::string GenerateToken();

// The first line of a file, whitespace trimmed. Throws fluoray::Error naming the file
// when it cannot be read or holds fewer than 16 characters.
std::string ReadTokenFile(const std::string &path);

// Constant-time equality (in the length of `expected`).
bool TokensEqual(const std::string &expected, const std::string &given);

}  // namespace fluoray::serve
