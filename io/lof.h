// Leica LOF (LMS object files): one image exported from LAS X, or one frame file of an
// XLIF. Three parts: a header block whose text is "LMS_Object_File" (u32 0x70, u32
// length, u8 0x2A, u32 n, n UTF-16LE code units), its two version numbers and the
// memory size (u8 0x2A u32 major, u8 0x2A u32 minor, u8 0x2A u64 size); the image's
// memory block of that size; then an XML block (u32 0x70, u32 length, u8 0x2A, u32 n, n
// UTF-16LE code units) holding the image description, under LMSDataContainerHeader /
// Element / Data / Image or, in older files, a bare Data / Image.
//
// The image is read as a LIF image is (io/lif_image.h); the file holds one series.
#pragma once

#include <string>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

Dataset ReadLof(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray
