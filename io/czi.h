// Zeiss CZI (ZISRAW): the file header segment, the subblock directory, the XML metadata
// segment; subblocks uncompressed or zstd (schema 0, and schema 1 with its header and
// the hi/lo byte-packed variant). Mosaic tiles (M) are placed on one canvas by their X/Y
// start; pyramid levels are skipped. One scene is read (ReadOptions::scene, default 0);
// the scene count is reported in info.extra as "scenes".
#pragma once

#include <string>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

Dataset ReadCzi(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray
