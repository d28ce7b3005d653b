// Leica LIF (LAS AF / LAS X project files): a UTF-16 XML header describing a tree of
// elements, then memory blocks (each named "MemBlock_N") holding the images' voxels.
//
// Every element with an image description and a memory block is a series, named by its
// path in the element tree below the file's root ("Experiment/TileScan_001"); `fluoray
// info` lists them in info.extra ("series N": name and shape), and ReadOptions picks one
// by index or name (the full path or its last part).
//
// Dimensions (DimID): 1 X, 2 Y, 3 Z, 4 T, 10 M (mosaic tiles); each with its element
// count, physical length and BytesInc (the stride in the memory block), so any storage
// order reads. Channels come from the channel descriptions, each at its own BytesInc
// offset; 8-bit channels are u8, 9- to 16-bit ones u16 (Resolution gives the bits used),
// DataType 1 (float) is f32. Spacing: |Length| / (N - 1) per axis, metres to microns.
// Channel colours: the LUT names (Red, Green, Blue, Cyan, Magenta, Yellow, Gray).
// Tiles are placed on one canvas at their stage positions (TileScanInfo PosX/PosY over
// the pixel size, FlipX/FlipY/SwapXY applied), later tiles over earlier ones; without
// positions, by their FieldX/FieldY grid; without either, in a row along x.
//
// Images with other dimensions (XZ or XT scans without Y, lambda sweeps: DimID 5 or 9,
// rotation and other DimIDs) are listed but refused when selected.
#pragma once

#include <string>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

Dataset ReadLif(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray
