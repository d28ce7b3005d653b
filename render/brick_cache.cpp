#include "render/brick_cache.h"

#include <algorithm>
#include <cmath>

#include "core/brick_layout.h"

namespace fluoray {

std::shared_ptr<const Volume> BrickCache::Get(const std::shared_ptr<const BrickSource> &source,
                                              const VoxelBox &box) {
    const Key key{source.get(), box.lo.x, box.lo.y, box.lo.z, box.hi.x, box.hi.y, box.hi.z};
    const uint64_t bytes = uint64_t(box.VoxelCount()) * VoxelBytes(source->Header().type);
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = entries_.find(key);
        if (it != entries_.end()) {
            ++stats_.hits;
            it->second.frame = frame_;
            lru_.splice(lru_.begin(), lru_, it->second.lru);
            return it->second.volume;
        }
        EvictFor(bytes);
    }
    // Read outside the lock: reads of other bricks may proceed.
    auto volume = std::make_shared<const Volume>(source->Read(box));
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.reads;
    stats_.bytesRead += bytes;
    if (bytes <= stats_.budgetBytes && stats_.liveBytes + bytes <= stats_.budgetBytes &&
        !entries_.count(key)) {
        lru_.push_front(key);
        entries_[key] = Entry{source, volume, bytes, frame_, lru_.begin()};
        stats_.liveBytes += bytes;
        stats_.peakBytes = std::max(stats_.peakBytes, stats_.liveBytes);
    }
    return volume;
}

void BrickCache::EvictFor(uint64_t bytes) {
    // A brick a caller still holds stays (its memory would not be freed anyway).
    auto evictable = [&](std::map<Key, Entry>::iterator e, bool current) {
        return e->second.volume.use_count() == 1 && (e->second.frame == frame_) == current;
    };
    auto evict = [&](std::list<Key>::iterator it) {
        auto e = entries_.find(*it);
        stats_.liveBytes -= e->second.bytes;
        ++stats_.evictions;
        entries_.erase(e);
        return lru_.erase(it);
    };
    // 1. Bricks of earlier frames, least recently used first.
    for (auto it = lru_.end();
         it != lru_.begin() && stats_.liveBytes + bytes > stats_.budgetBytes;) {
        --it;
        if (evictable(entries_.find(*it), false)) it = evict(it);
    }
    // 2. Bricks of this frame, most recently used first.
    for (auto it = lru_.begin();
         it != lru_.end() && stats_.liveBytes + bytes > stats_.budgetBytes;) {
        if (evictable(entries_.find(*it), true))
            it = evict(it);
        else
            ++it;
    }
}

void BrickCache::NextFrame() {
    std::lock_guard<std::mutex> lock(mutex_);
    ++frame_;
}

VolumeHeader BrickCache::Header(const std::shared_ptr<const BrickSource> &source) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = headers_.find(source.get());
        if (it != headers_.end()) return it->second.second;
    }
    VolumeHeader h = source->Header();
    if (!h.rangeKnown) {
        MeasureRange(*source, &h, std::max<uint64_t>(stats_.budgetBytes / 4, 1));
        std::lock_guard<std::mutex> lock(mutex_);
        ++stats_.rangePasses;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    // A bounded memory of headers (each holds its source, and its file, open).
    if (headers_.size() >= 64) headers_.erase(headers_.begin());
    headers_[source.get()] = {source, h};
    return h;
}

void BrickCache::SetBudget(uint64_t budgetBytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.budgetBytes = budgetBytes;
    EvictFor(0);
}

BrickCacheStats BrickCache::Stats() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return stats_;
}

glm::ivec3 BrickShapeFor(const VolumeHeader &header, glm::ivec3 chunk, uint64_t budgetBytes) {
    const double target = std::clamp(double(budgetBytes) / 8.0, 1.0, 64.0 * 1048576.0) /
                          double(VoxelBytes(header.type));
    const int side = std::max(16, int(std::cbrt(target)) - 2 * kBrickGhost);
    glm::ivec3 shape(side);
    for (int a = 0; a < 3; ++a) {
        if (chunk[a] > 0)
            shape[a] = std::max(1, int(std::lround(double(side) / chunk[a]))) * chunk[a];
        shape[a] = std::clamp(shape[a], 1, std::max(1, header.size[a]));
    }
    return shape;
}

}  // namespace fluoray
