// libFuzzer target: TIFF stacks, ImageJ hyperstacks and BigTIFF (and, by detection,
// OME-TIFF and LSM) through the two paths the CLI takes: ReadDataset (whole file) and
// LazyDataset (headers at open, then the pages of each time point; a 4D ImageJ file is
// read frame by frame through io/tiff_frames.h).
#include <algorithm>

#include "fuzz/fuzz_util.h"
#include "io/format.h"
#include "io/lazy_dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    fluoray::fuzz::Run(data, size, ".tif", [](const std::string &p) { fluoray::ReadDataset(p); });
    return fluoray::fuzz::Run(data, size, ".tif", [](const std::string &p) {
        auto lazy = fluoray::LazyDataset::Open(p);
        for (int t = 0; t < std::min(lazy->Frames(), 3); ++t) lazy->ReadFrame(t);
    });
}
