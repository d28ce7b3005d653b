// NRRD (teem's "nearly raw raster data"): attached (.nrrd) and detached (.nhdr + data
// file) headers, encodings raw, gzip, bzip2 and ascii, every scalar type, dimension 2, 3
// or 4 (a 4th axis is channels or time, by its "kinds"), spacing from "space
// directions" (vector lengths) or "spacings", in the "space units" given (microns when
// none are).
#pragma once

#include <string>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

Dataset ReadNrrd(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray
