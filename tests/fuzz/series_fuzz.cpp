// libFuzzer target: the series name parser (SeriesPattern) on arbitrary names, and
// FindSeries on a name in an empty temporary folder.
#include <string>

#include "fuzz/fuzz_util.h"
#include "io/series.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    std::string name(reinterpret_cast<const char *>(data), size);
    if (name.find('/') != std::string::npos || name.find('\0') != std::string::npos) return 0;
    (void)fluoray::SeriesPattern(name);
    (void)fluoray::FindSeries("/nonexistent-fluoray-dir/" + name);
    return 0;
}
