// MRC / CCP4 maps (MRC2014, .mrc .map .rec .st): electron-microscopy and cryo-EM volumes.
//
// The 1024-byte header, little- or big-endian (MACHST, else whichever byte order gives a
// known mode and positive sizes); NSYMBT bytes of extended header skipped; the voxels in
// column, row, section order. Modes read: 0 (int8; unsigned when DMIN/DMAX lie in
// [0, 255] with DMAX > 127, as older writers stored bytes), 1 (int16), 2 (float32),
// 6 (uint16), 12 (float16, widened to float32). Complex (3, 4) and 4-bit (101) modes are
// refused.
//
// Axes: MAPC, MAPR, MAPS say which of X, Y, Z the columns, rows and sections run along
// (a permutation of 1, 2, 3); the volume is laid out in X, Y, Z whatever the file's order.
// Spacing: the cell's edge lengths over its samples (CELLA / (MX, MY, MZ)), in angstroms in
// the file, microns in the dataset (info.extra "voxel size" keeps angstroms).
// An image stack (ISPG 401, MZ dividing NZ) becomes NZ / MZ time points of MZ sections.
//
// Float data (modes 2, 12) map to [0, 1] through the header's DMIN..DMAX when the header
// states a range (DMAX > DMIN, both finite), else through the data's own range; a range
// given in ReadOptions overrides both (as for every f32 dataset, io/raw.h).
#pragma once

#include <string>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

Dataset ReadMrc(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray
