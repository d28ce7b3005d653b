// Independent decoders at test time: a short script run by Debian's Python
// (/usr/bin/python3 with python3-mrcfile, python3-tifffile, ...) prints a volume that a
// test compares with fluoray's reader voxel by voxel. When the interpreter or the module
// is missing the test skips, saying which.
#pragma once

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace fluoray::testing {

constexpr const char *kPython = "/usr/bin/python3";

// True when `import <module>` works in Debian's Python.
inline bool PythonHas(const std::string &module) {
    const std::string cmd = std::string(kPython) + " -c 'import " + module + "' >/dev/null 2>&1";
    return std::system(cmd.c_str()) == 0;
}

// Runs `script` with `args` (each single-quoted; no quotes inside) and returns its
// standard output; `ok` false when it exits non-zero.
inline std::string RunPython(const std::string &script, const std::vector<std::string> &args,
                             bool *ok) {
    std::string cmd = std::string(kPython) + " -c '" + script + "'";
    for (const std::string &a : args) cmd += " '" + a + "'";
    std::string out;
    FILE *p = popen(cmd.c_str(), "r");
    if (!p) {
        *ok = false;
        return out;
    }
    char buf[65536];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    *ok = pclose(p) == 0;
    return out;
}

// Whitespace-separated numbers from a script's output.
inline std::vector<double> ParseNumbers(const std::string &text) {
    std::vector<double> v;
    std::istringstream in(text);
    double d;
    while (in >> d) v.push_back(d);
    return v;
}

}  // namespace fluoray::testing
