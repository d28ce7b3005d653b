// The macrocell grids of recently rendered volumes, so that the frames of a movie or a
// turntable build each volume's grid once instead of once per frame (13–21 ms on two and
// one threads for a 512×512×128 u16 volume, 7–11% of its DVR frame).
//
// A volume is recognised by its voxels: size, type and a 64-bit hash of its bytes, one
// pass at memory speed (1.8 ms, about a seventh of a grid build), never by its address,
// which a time series may fill with another time point.
#pragma once

#include <memory>

#include "core/volume.h"
#include "raymarch/empty_space.h"

namespace fluoray {

// The grid of `volume` (BuildMacrocellGrid), with sub-cell ranges when `subcells` asks for
// them, from the cache when a volume with the same voxels was seen recently. Thread safe;
// the cache holds the most recent grids, at most kGridCacheEntries of them and
// kGridCacheBytes in all (a grid is about a fifteenth of its volume), so that a 4D series
// does not keep the grids of time points long gone.
constexpr int kGridCacheEntries = 6;
constexpr size_t kGridCacheBytes = size_t(128) << 20;
std::shared_ptr<const MacrocellGrid> CachedMacrocellGrid(const Volume &volume, bool subcells);

// The hash the cache compares (exposed for tests): equal bytes give equal hashes.
uint64_t VoxelHash(const Volume &volume);

}  // namespace fluoray
