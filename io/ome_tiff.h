// OME-TIFF: the OME-XML in page 0's ImageDescription says what the pages are: Pixels
// SizeX/Y/Z/C/T, DimensionOrder, Type, PhysicalSizeX/Y/Z (+ units), SignificantBits,
// Channel Name/EmissionWavelength/ExcitationWavelength/Color, and TiffData elements
// (IFD, FirstZ/FirstC/FirstT, PlaneCount, UUID FileName for multi-file datasets, looked
// up in the same folder). The first Image is read.
#pragma once

#include <string>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

class TiffFile;

Dataset ReadOmeTiff(const std::string &path, const ReadOptions &options = {});
// True when page 0's description holds OME-XML.
bool IsOmeTiff(const TiffFile &file);

}  // namespace fluoray
