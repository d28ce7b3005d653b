// Leica LIF (LAS AF / LAS X project files): a UTF-16 XML header describing a tree of
// elements, then memory blocks (each named "MemBlock_N") holding the images' voxels.
//
// Every element with an image description and a memory block is a series, named by its
// path in the element tree below the file's root ("Experiment/TileScan_001"); `fluoray
// info` lists them in info.extra ("series N": name and shape), and ReadOptions picks one
// by index or name (the full path or its last part). Each image is read as
// io/lif_image.h describes (dimensions, channels, spacing, LUT colours, tiles); images
// with dimensions fluoray does not render are listed but refused when selected.
#pragma once

#include <string>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

Dataset ReadLif(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray
