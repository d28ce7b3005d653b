// Runs the fluoray executable the CLI tests are built against (FLUORAY_BINARY).
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace fluoray::test {

// Runs `fluoray ARGS`, returns the exit status; stdout and stderr go to *out.
inline int RunFluoray(const std::string &args, std::string *out) {
    std::string cmd = std::string(FLUORAY_BINARY) + " " + args + " 2>&1";
    FILE *p = popen(cmd.c_str(), "r");
    if (!p) return -1;
    char buf[4096];
    out->clear();
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
    int status = pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace fluoray::test
