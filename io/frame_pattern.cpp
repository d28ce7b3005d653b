#include "io/frame_pattern.h"

#include <cctype>
#include <cstdio>

#include "core/error.h"

namespace fluoray {

FramePattern::FramePattern(const std::string &pattern) : pattern_(pattern) {
    int conversions = 0;
    for (size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '%') continue;
        if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
            ++i;
            continue;
        }
        size_t j = i + 1;
        while (j < pattern.size() && std::isdigit((unsigned char)pattern[j])) ++j;
        if (j >= pattern.size() || pattern[j] != 'd' || j - i > 4)
            throw Error(pattern + ": -o: only %d, %4d or %04d-style numbers are allowed");
        ++conversions;
        i = j;
    }
    if (conversions != 1)
        throw Error(pattern +
                    ": -o: an image sequence needs one frame number, e.g. frame_%04d.png");
}

std::string FramePattern::Name(int frame) const {
    char buf[4096];
    // The pattern was checked above: one integer conversion, nothing else.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
    int n = std::snprintf(buf, sizeof buf, pattern_.c_str(), frame);
#pragma GCC diagnostic pop
    if (n < 0 || size_t(n) >= sizeof buf) throw Error(pattern_ + ": -o: name too long");
    return buf;
}

}  // namespace fluoray
