// Runs a test body once for every SIMD target this build compiled and this machine can
// run (Highway's dispatch mocked with hwy::SetSupportedTargetsForTest), so that each
// target's kernel is held to the definitions, not only the best one. In the sanitizer
// build that is AVX3, AVX2 and scalar (CMakeLists.txt), each checked by ASan and UBSan.
#pragma once

#include <cstdint>

#include <gtest/gtest.h>
#include <hwy/targets.h>

namespace fluoray::testing {

template <typename Body>
void ForEachTarget(Body body) {
    for (int64_t target : hwy::SupportedAndGeneratedTargets()) {
        hwy::SetSupportedTargetsForTest(target);
        SCOPED_TRACE(hwy::TargetName(target));
        body();
    }
    hwy::SetSupportedTargetsForTest(0);
}

}  // namespace fluoray::testing
