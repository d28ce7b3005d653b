// Tests that need ../shared (FLUORAY_DATA_DIR, FLUORAY_REFERENCE_DIR) call
// FLUORAY_SKIP_WITHOUT_SHARED(why) when it is absent: outside CI the test skips, saying
// why; with CI=true it fails, so a CI run without the shared folder cannot pass green.
#pragma once

#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

namespace fluoray_tests {

// CI=true (or 1): the environment CI services and `.ci/run` set.
inline bool InCi() {
    const char *ci = std::getenv("CI");
    return ci && (std::strcmp(ci, "true") == 0 || std::strcmp(ci, "1") == 0);
}

}  // namespace fluoray_tests

// Use as a statement: FLUORAY_SKIP_WITHOUT_SHARED("shared data absent: " << path);
#define FLUORAY_SKIP_WITHOUT_SHARED(why)                                       \
    do {                                                                       \
        if (::fluoray_tests::InCi())                                           \
            FAIL() << why << " (CI=true: the shared data are required in CI)"; \
        else                                                                   \
            GTEST_SKIP() << why;                                               \
    } while (0)
