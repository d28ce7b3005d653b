// Data files as brick sources (core/brick_source.h): what out-of-core rendering and the
// ranks of an MPI job read through, so that each reads only the bricks it marches.
//
// One dispatch, one case per format that can read a box without reading the whole file:
// - TIFF stacks and ImageJ hyperstacks (the layouts io/tiff_frames.h handles): only the
//   pages (z planes) a box needs; uncompressed strip pages only the rows and columns of
//   the box, compressed or tiled pages decoded a page at a time.
// - raw NRRD (attached or detached, one data file; io/nrrd.h): only the rows of the box,
//   read with pread; gzip, bzip2 and ascii NRRD have no brick reader.
// - OME-Zarr stores and Imaris files (io/multiscale.h): one level (ReadOptions::level,
//   else level 0), only the chunks (Zarr) or the hyperslab (HDF5) a box needs.
// Other files (and TIFF layouts that reader declines) have no brick reader:
// OpenFileBrickSource returns null, and OpenBrickSource reads the whole file into an
// InMemoryBrickSource. A new format is one more case in OpenFileBrickSource.
// Voxel values, type, spacing (with ReadOptions::defaultSpacing's rule) and unit are those
// of ReadDataset; the value range is left to MeasureRange unless the file states it.
#pragma once

#include <memory>
#include <string>

#include "core/brick_source.h"
#include "io/format.h"

namespace fluoray {

// Channel `channel` at time point `frame` of one file (not a series of files) read brick by
// brick; null when the format has no brick reader. Throws fluoray::Error naming the file
// when it cannot be opened or the channel or time point does not exist.
std::shared_ptr<BrickSource> OpenFileBrickSource(const std::string &path,
                                                 const ReadOptions &options, int channel = 0,
                                                 int frame = 0);

// OpenFileBrickSource, else the whole file read (ReadDataset) into an InMemoryBrickSource.
std::shared_ptr<BrickSource> OpenBrickSource(const std::string &path, const ReadOptions &options,
                                             int channel = 0, int frame = 0);

}  // namespace fluoray
