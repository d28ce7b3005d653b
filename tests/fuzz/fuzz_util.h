// libFuzzer harness shared by the reader targets: the input is written to a per-process
// temporary file (the readers take paths) and read; fluoray::Error is the expected
// outcome for nearly every input, anything else (a crash, a sanitizer report, another
// exception type) is a finding.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "io/format.h"

namespace fluoray::fuzz {

inline const std::string &TempPath(const char *extension) {
    static std::string path = [&] {
        std::string p = "/tmp/fluoray-fuzz-" + std::to_string(getpid()) + extension;
        return p;
    }();
    return path;
}

template <typename Reader>
int Run(const uint8_t *data, size_t size, const char *extension, Reader read) {
    const std::string &path = TempPath(extension);
    FILE *f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
    try {
        read(path);
    } catch (const fluoray::Error &) {
    }
    return 0;
}

}  // namespace fluoray::fuzz
