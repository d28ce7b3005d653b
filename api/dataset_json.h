// A dataset described as JSON: what `fluoray info --json` prints, `fluoray serve` lists
// under /api/datasets and the Python module's Dataset.info returns. Keys: path, format,
// size {x,y,z}, channels, frames, dtype, bits, spacing {x,y,z}, spacing_from_file, unit,
// range (per channel [min, max] over every time point), channel_info, metadata.
#pragma once

#include <nlohmann/json.hpp>

#include "core/dataset.h"

namespace fluoray {

nlohmann::json DatasetInfoJson(const Dataset &dataset);

}  // namespace fluoray
