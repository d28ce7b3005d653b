// NRRD (teem's "nearly raw raster data"): attached (.nrrd) and detached (.nhdr + data
// file) headers, encodings raw, gzip, bzip2 and ascii, every scalar type, dimension 2, 3
// or 4 (a 4th axis is channels or time, by its "kinds"), spacing from "space
// directions" (vector lengths) or "spacings", in the "space units" given (microns when
// none are).
#pragma once

#include <memory>
#include <string>

#include "core/brick_source.h"
#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

Dataset ReadNrrd(const std::string &path, const ReadOptions &options = {});

// Channel `channel` at time point `frame` of a raw NRRD (attached or detached, one data
// file, any sample type and axis order) as a brick source that reads only the rows of a
// box (pread), with ReadNrrd's values; null for the other encodings (gzip, bzip2, ascii)
// and for samples split over several data files, which ReadNrrd reads whole. Throws
// fluoray::Error naming the file for a header ReadNrrd refuses or a truncated file.
std::shared_ptr<BrickSource> OpenNrrdBrickSource(const std::string &path,
                                                 const ReadOptions &options, int channel = 0,
                                                 int frame = 0);

// The header of a raw NRRD that OpenNrrdBrickSource reads (ReadNrrd's info without the
// voxels): false when it is not one. Throws fluoray::Error naming the file as ReadNrrd.
bool ReadNrrdRawInfo(const std::string &path, DatasetInfo *info);

}  // namespace fluoray
