// BrickCache: the bricks of out-of-core volumes (core/brick_source.h) kept in memory,
// least recently used first out, within a byte budget, across the frames of a movie.
//
// Eviction: bricks of earlier frames go first, least recently used first; then bricks of
// the current frame, most recently used first. A frame reads its bricks in visibility
// order, and the next frame of a movie reads them in about the same order again: keeping
// a frame's first bricks (rather than its last, which plain LRU would keep and the next
// frame's first reads would evict before they are used) lets the next frame find them.
//
// Memory, stated once: the voxel bytes of every brick the cache holds stay within the
// budget. Before a brick is read, bricks nobody else holds are dropped until it fits; a
// brick larger than the whole budget (or one that cannot fit beside bricks callers still
// hold) is handed out without being kept. The renderer holds one brick (per channel of a
// depth group) at a time, so the bricks in memory stay within the budget plus those.
#pragma once

#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#include "core/brick_source.h"

namespace fluoray {

struct BrickCacheStats {
    uint64_t hits = 0, reads = 0, evictions = 0;
    uint64_t bytesRead = 0;  // voxel bytes of the bricks read
    uint64_t liveBytes = 0, peakBytes = 0, budgetBytes = 0;
    uint64_t rangePasses = 0;  // streaming passes for a header's value range
};

class BrickCache {
  public:
    explicit BrickCache(uint64_t budgetBytes) { stats_.budgetBytes = budgetBytes; }

    // The voxels of `box` of `source`, from the cache or read now. Thread safe.
    std::shared_ptr<const Volume> Get(const std::shared_ptr<const BrickSource> &source,
                                      const VoxelBox &box);
    // The source's header with its value range: measured once (MeasureRange, in slabs
    // of at most a quarter of the budget) when the header lacks it, then remembered.
    VolumeHeader Header(const std::shared_ptr<const BrickSource> &source);

    // Marks the start of a frame (RenderScene calls it), for the eviction order.
    void NextFrame();
    // A new budget (the next frame's options); drops bricks to fit it.
    void SetBudget(uint64_t budgetBytes);
    BrickCacheStats Stats() const;

  private:
    using Key = std::tuple<const BrickSource *, int, int, int, int, int, int>;
    struct Entry {
        std::shared_ptr<const BrickSource> source;  // keeps the key's pointer valid
        std::shared_ptr<const Volume> volume;
        uint64_t bytes = 0;
        uint64_t frame = 0;  // the last frame that used it
        std::list<Key>::iterator lru;
    };
    void EvictFor(uint64_t bytes);  // with mutex_ held

    mutable std::mutex mutex_;
    std::map<Key, Entry> entries_;
    std::list<Key> lru_;  // front: most recently used
    std::map<const BrickSource *, std::pair<std::shared_ptr<const BrickSource>, VolumeHeader>>
        headers_;
    BrickCacheStats stats_;
    uint64_t frame_ = 0;
};

// Brick shape for a volume of `header` under a budget: cubes of about an eighth of the
// budget (at most 64 MiB, at least 16 voxels a side), rounded to whole chunks of the
// file's read unit where it has one (BrickSource::ChunkShape), cut at the volume's size.
glm::ivec3 BrickShapeFor(const VolumeHeader &header, glm::ivec3 chunkShape, uint64_t budgetBytes);

}  // namespace fluoray
