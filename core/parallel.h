// Parallel loops: the only oneTBB user. Work is split into fixed items (tiles, rows)
// whose results do not depend on which thread runs them, so output is identical for
// any thread count.
#pragma once

#include <cstdint>
#include <functional>

#include "core/image.h"

namespace fluoray {

// Limits the worker threads for the rest of the process; 0 = all cores.
void SetThreadCount(int threads);
int ThreadCount();

// body(i) for every i in [0, n), in parallel.
void ParallelFor(int64_t n, const std::function<void(int64_t)> &body);

// body(tile) for every tile of a width × height image cut into fixed tileSize squares
// (the last row and column of tiles are clipped).
void ParallelForTiles(int width, int height, int tileSize, const std::function<void(ROI)> &body);

}  // namespace fluoray
