// Zeiss LSM: a TIFF whose first page carries the CZ_LSMINFO tag (34412): dimensions X, Y,
// Z, channels and time points, voxel sizes in metres, the data type, and an offset to
// the channel colours and names. Image pages (one per time point and plane, T outer, the
// channels as samples) alternate with reduced-resolution thumbnails (NewSubfileType 1),
// which are skipped.
#pragma once

#include <string>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

class TiffFile;

Dataset ReadLsm(const std::string &path, const ReadOptions &options = {});
// True when page 0 carries CZ_LSMINFO.
bool IsLsm(const TiffFile &file);

}  // namespace fluoray
