// The grid cache: one grid per set of voxels, rebuilt when a voxel changes.
#include <cstddef>

#include <gtest/gtest.h>

#include "raymarch/grid_cache.h"

using namespace fluoray;

namespace {

Volume Ramp(glm::ivec3 size, int seed) {
    Volume v(size, VoxelType::U16);
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x)
                v.SetValue(x, y, z, float((x * 7 + y * 3 + z + seed) % 4000));
    return v;
}

bool SameRanges(const MacrocellGrid &a, const MacrocellGrid &b) {
    if (a.range != b.range || a.subRange.size() != b.subRange.size()) return false;
    for (size_t i = 0; i < a.subRange.size(); ++i)
        if (a.subRange[i].lo != b.subRange[i].lo || a.subRange[i].hi != b.subRange[i].hi)
            return false;
    return true;
}

}  // namespace

TEST(GridCache, SameVoxelsShareAGridAndAChangedVoxelGetsItsOwn) {
    const Volume a = Ramp({37, 21, 13}, 1);
    const std::shared_ptr<const MacrocellGrid> g1 = CachedMacrocellGrid(a, true);
    EXPECT_TRUE(SameRanges(*g1, BuildMacrocellGrid(a, true)));
    // Another object with the same voxels (another address): the same grid.
    const Volume copy = a;
    EXPECT_EQ(CachedMacrocellGrid(copy, true).get(), g1.get());
    // A grid with sub-cell ranges serves a request without them; not the other way round.
    EXPECT_EQ(CachedMacrocellGrid(a, false).get(), g1.get());
    const Volume b = Ramp({37, 21, 13}, 2);
    const std::shared_ptr<const MacrocellGrid> gb = CachedMacrocellGrid(b, false);
    EXPECT_TRUE(gb->subRange.empty());
    EXPECT_FALSE(CachedMacrocellGrid(b, true)->subRange.empty());
    // One voxel changed in place (same storage, same size): a new grid, equal to a fresh
    // build, and a different hash.
    Volume c = a;
    const uint64_t before = VoxelHash(c);
    c.SetValue(20, 10, 6, 4095.0f);
    EXPECT_NE(VoxelHash(c), before);
    const std::shared_ptr<const MacrocellGrid> gc = CachedMacrocellGrid(c, true);
    EXPECT_NE(gc.get(), g1.get());
    EXPECT_TRUE(SameRanges(*gc, BuildMacrocellGrid(c, true)));
    EXPECT_EQ(gc->range[gc->Index(2, 1, 0)].y, 4095.0f);
    // The same bytes in another shape are another volume.
    Volume d({13, 21, 37}, VoxelType::U16);
    d.bytes = a.bytes;
    EXPECT_NE(CachedMacrocellGrid(d, true).get(), g1.get());
}

TEST(GridCache, KeepsOnlyTheMostRecentGrids) {
    const Volume first = Ramp({20, 20, 20}, 100);
    const MacrocellGrid *g = CachedMacrocellGrid(first, true).get();
    // Fewer new volumes than entries since: still cached; then as many as the cache
    // holds: rebuilt (only the pointers are compared; the grids are not kept alive here).
    std::shared_ptr<const MacrocellGrid> keep = CachedMacrocellGrid(first, true);
    for (int i = 1; i < kGridCacheEntries; ++i)
        CachedMacrocellGrid(Ramp({20, 20, 20}, 100 + i), true);
    EXPECT_EQ(CachedMacrocellGrid(first, true).get(), g);
    for (int i = 1; i <= kGridCacheEntries; ++i)
        CachedMacrocellGrid(Ramp({20, 20, 20}, 200 + i), true);
    EXPECT_NE(CachedMacrocellGrid(first, true).get(), keep.get());
}

TEST(GridCache, HashSeesEveryByte) {
    // Every single-byte change of a volume spanning several hash chunks (1 MiB each)
    // plus a tail changes the hash: first, last, chunk edges, inside the tail.
    Volume v({1024, 600, 1}, VoxelType::U16);  // 1,228,800 bytes
    const uint64_t h = VoxelHash(v);
    for (size_t i : {size_t(0), size_t(1) << 20, (size_t(1) << 20) - 1, v.bytes.size() - 1,
                     v.bytes.size() - 5, size_t(12345)}) {
        Volume w = v;
        w.bytes[i] ^= std::byte{1};
        EXPECT_NE(VoxelHash(w), h) << i;
    }
}
