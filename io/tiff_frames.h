// One time point of a TIFF stack, read without reading the others: the page layout of
// plain multipage stacks and ImageJ hyperstacks (pages in C-fastest, then Z, then T
// order) worked out from the IFDs and the ImageJ description alone, so that opening a
// 4D file costs its headers, and each frame costs only its own pages.
//
// This is a second reader of the same files as ReadTiffStack (io/tiff_stack.cpp) and
// must agree with it: same size, channels, frames, type, calibration and voxels (the
// lazy-dataset tests compare the two). Layouts it does not handle (several samples per
// pixel, signed or 64-bit samples, ImageJ's contiguous >4 GB files) are declined, and
// the caller falls back on reading the whole file.
#pragma once

#include <vector>

#include "core/dataset.h"
#include "io/tiff.h"

namespace fluoray {

struct TiffFrameLayout {
    DatasetInfo info;
    std::vector<int> pages;  // the full-resolution pages, in file order
    int nc = 1, nz = 1, nt = 1;
    float headerMax = 0.0f;       // ImageJ max= (u16 only), 0 = none
    bool headerMaxHolds = false;  // Volume::headerMaxHolds (tiff_calibration.h)
};

// False when this reader does not handle the file's layout (see above); throws
// fluoray::Error naming the file when the file itself is inconsistent.
bool ReadTiffFrameLayout(const TiffFile &file, TiffFrameLayout *layout);

// The volumes (one per channel) of time point t. Thread safe (TiffFile serialises reads).
std::vector<Volume> ReadTiffFrame(const TiffFile &file, const TiffFrameLayout &layout, int t,
                                  const ReadOptions &options = {});

}  // namespace fluoray
