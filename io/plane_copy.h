// Copying decoded TIFF pages into volume planes, shared by the TIFF-based readers of
// composite formats (OME-TIFF, LSM, OIB/OIF). Pixels come from TiffFile::ReadPage (host
// byte order, samples interleaved) and are converted as io/raw.h states.
#pragma once

#include <vector>

#include "io/samples.h"
#include "io/span_reader.h"
#include "io/tiff.h"

namespace fluoray {

// The sample type of a page; throws naming the file for bit depths fluoray cannot store.
SampleType TiffSampleType(const TiffFile &file, int page);

// Decodes `page` into `scratch` (checked against the file first).
void DecodeTiffPage(const TiffFile &file, int page, std::vector<uint8_t> *scratch);

// Copies sample `sample` of every pixel of a decoded page into z plane `z` of `dst`; the
// page must match the volume's x/y size.
void CopyPageSample(const TiffFile &file, int page, const std::vector<uint8_t> &pixels, int sample,
                    Volume *dst, int z);

// The fast route (io/span_reader.h): appends the file spans of sample `sample` of `page`,
// whose pixels go to bytes `at`… of volume `volume`, when they are stored exactly as the
// volume holds them: a file on disk, uncompressed strips, one sample per pixel or planes
// stored separately, unsigned 8/16-bit or 32-bit float samples, the host's byte and bit
// order. False (nothing appended) otherwise. The page must have passed CheckPageData.
bool AppendPageSpans(const TiffFile &file, int page, int sample, size_t volume, uint64_t at,
                     std::vector<FileSpan> *spans);

}  // namespace fluoray
