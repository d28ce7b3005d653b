// libFuzzer harness shared by the targets. File readers take paths: the input is written
// to a per-process temporary file (one per extension, removed at exit) and read. Text
// and byte parsers get the input as a string. fluoray::Error is the expected outcome for
// nearly every input; anything else (a crash, a sanitizer report, another exception
// type, a hang, an allocation beyond libFuzzer's -malloc_limit_mb) is a finding.
//
// The same targets also build without libFuzzer (any compiler): replay_main.cpp then
// runs them over the files of tests/fuzz/corpus/<target>/ as a regression test.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "core/error.h"

namespace fluoray::fuzz {

inline std::map<std::string, std::string> &TempPaths() {
    static std::map<std::string, std::string> paths;
    return paths;
}

inline const std::string &TempPath(const char *extension) {
    std::map<std::string, std::string> &paths = TempPaths();
    auto it = paths.find(extension);
    if (it == paths.end()) {
        if (paths.empty())
            std::atexit([] {
                for (const auto &p : TempPaths()) std::remove(p.second.c_str());
            });
        std::string p = "/tmp/fluoray-fuzz-" + std::to_string(getpid()) + extension;
        it = paths.emplace(extension, p).first;
    }
    return it->second;
}

// Writes the input to a temporary file with `extension` and calls read(path).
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

// Calls parse(text) with the input as a string.
template <typename Parser>
int RunText(const uint8_t *data, size_t size, Parser parse) {
    try {
        parse(std::string(reinterpret_cast<const char *>(data), size));
    } catch (const fluoray::Error &) {
    }
    return 0;
}

}  // namespace fluoray::fuzz
