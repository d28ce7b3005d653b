#include "raymarch/grid_cache.h"

#include <cstring>
#include <list>
#include <mutex>
#include <vector>

#include "core/parallel.h"

namespace fluoray {

namespace {

// 64-bit finaliser (SplitMix64): every input bit reaches every output bit.
uint64_t Mix(uint64_t h) {
    h ^= h >> 30, h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 27, h *= 0x94d049bb133111ebull;
    return h ^ (h >> 31);
}

// One chunk of bytes: four independent lanes of multiply-rotate over 8-byte words (so the
// multiplies overlap), the tail byte by byte, the length folded in.
uint64_t ChunkHash(const uint8_t *p, size_t n) {
    constexpr uint64_t k = 0x9e3779b97f4a7c15ull;
    uint64_t h[4] = {k, k ^ 1, k ^ 2, k ^ 3};
    size_t i = 0;
    for (; i + 32 <= n; i += 32)
        for (int l = 0; l < 4; ++l) {
            uint64_t w;
            std::memcpy(&w, p + i + 8 * l, 8);
            h[l] = (h[l] ^ w) * k;
            h[l] = (h[l] << 29) | (h[l] >> 35);
        }
    uint64_t t = n;
    for (; i < n; ++i) t = (t ^ p[i]) * k;
    return Mix(h[0] ^ Mix(h[1] ^ Mix(h[2] ^ Mix(h[3] ^ Mix(t)))));
}

struct Entry {
    glm::ivec3 size;
    VoxelType type;
    uint64_t hash;
    std::shared_ptr<const MacrocellGrid> grid;
};

}  // namespace

uint64_t VoxelHash(const Volume &volume) {
    constexpr size_t kChunk = size_t(1) << 20;
    const size_t n = volume.bytes.size(), chunks = (n + kChunk - 1) / kChunk;
    std::vector<uint64_t> part(chunks);
    ParallelFor(int64_t(chunks), [&](int64_t c) {
        const size_t begin = size_t(c) * kChunk;
        part[size_t(c)] = ChunkHash(reinterpret_cast<const uint8_t *>(volume.bytes.data()) + begin,
                                    std::min(kChunk, n - begin));
    });
    uint64_t h = Mix(n);
    for (uint64_t p : part) h = Mix(h ^ p);  // in chunk order
    return h;
}

std::shared_ptr<const MacrocellGrid> CachedMacrocellGrid(const Volume &volume, bool subcells) {
    static std::mutex mutex;
    static std::list<Entry> entries;  // most recent first
    const uint64_t hash = VoxelHash(volume);
    {
        std::lock_guard<std::mutex> lock(mutex);
        for (auto it = entries.begin(); it != entries.end(); ++it) {
            // A grid with sub-cell ranges also serves a request without them.
            if (it->size != volume.size || it->type != volume.type || it->hash != hash ||
                (subcells && it->grid->subRange.empty() && volume.type != VoxelType::F32))
                continue;
            entries.splice(entries.begin(), entries, it);
            return it->grid;
        }
    }
    auto grid = std::make_shared<const MacrocellGrid>(BuildMacrocellGrid(volume, subcells));
    std::lock_guard<std::mutex> lock(mutex);
    entries.push_front({volume.size, volume.type, hash, grid});
    size_t bytes = 0, kept = 0;
    for (auto it = entries.begin(); it != entries.end(); ++it, ++kept) {
        bytes += it->grid->Bytes();
        if (kept > 0 && (kept >= size_t(kGridCacheEntries) || bytes > kGridCacheBytes)) {
            entries.erase(it, entries.end());  // (the newest always stays)
            break;
        }
    }
    return grid;
}

}  // namespace fluoray
