// Zeiss CZI (ZISRAW): the file header segment, the subblock directory, the XML metadata
// segment; subblocks uncompressed, zstd (schema 0, and schema 1 with its header and the
// hi/lo byte-packed variant), JPEG (io/jpeg.h) or JPEG XR (io/jxr.h). Mosaic tiles (M) are placed on one canvas by their X/Y
// start, later tiles over earlier ones; pyramid levels (subblocks stored smaller than
// their logical size) are skipped, so level 0 is read. Every scene (S) is a series,
// named by the metadata's Scene Name (else "scene N") and listed in info.extra
// ("series N": name and shape); ReadOptions seriesIndex or seriesName picks one.
#pragma once

#include <string>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

Dataset ReadCzi(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray
