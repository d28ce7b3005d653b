#include "io/frame_cache.h"

#include <atomic>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "core/error.h"

namespace fluoray {
namespace {

// A frame of one 10x10x10 u8 volume whose every voxel is t (mod 256): 1000 bytes.
constexpr uint64_t kFrameBytes = 1000;

struct CountingLoader {
    std::shared_ptr<std::atomic<int>> calls = std::make_shared<std::atomic<int>>(0);
    int failAt = -1;
    std::vector<Volume> operator()(int t) const {
        ++*calls;
        if (t == failAt) throw Error("t" + std::to_string(t) + ".tif: truncated");
        Volume v(glm::ivec3(10), VoxelType::U8);
        std::fill(v.bytes.begin(), v.bytes.end(), std::byte(t & 255));
        return {std::move(v)};
    }
};

// Waits (without asserting on time) until the read-ahead thread has read `n` frames.
void WaitForReadAhead(const FrameCache &cache, uint64_t n, int polls = 2000) {
    for (int i = 0; i < polls && cache.Stats().readAheadLoads < n; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

TEST(FrameCache, ReturnsTheLoadersFrame) {
    CountingLoader loader;
    FrameCache cache(10, loader, 10 * kFrameBytes, kFrameBytes, false);
    FramePtr f = cache.Get(7);
    ASSERT_EQ(f->volumes.size(), 1u);
    EXPECT_EQ(f->t, 7);
    EXPECT_EQ(f->volumes[0].Value(3, 4, 5), 7.0f);
    EXPECT_EQ(f->Bytes(), kFrameBytes);
}

TEST(FrameCache, SecondGetIsAHit) {
    CountingLoader loader;
    FrameCache cache(10, loader, 10 * kFrameBytes, kFrameBytes, false);
    cache.Get(2);
    cache.Get(2);
    EXPECT_EQ(*loader.calls, 1);
    EXPECT_EQ(cache.Stats().hits, 1u);
    EXPECT_EQ(cache.Stats().misses, 1u);
}

TEST(FrameCache, EvictsTheLeastRecentlyUsed) {
    CountingLoader loader;
    FrameCache cache(10, loader, 2 * kFrameBytes, kFrameBytes, false);
    cache.Get(0);
    cache.Get(1);
    cache.Get(0);  // 1 is now the least recent
    cache.Get(2);  // evicts 1
    EXPECT_EQ(*loader.calls, 3);
    cache.Get(0);
    EXPECT_EQ(*loader.calls, 3);  // still cached
    cache.Get(1);
    EXPECT_EQ(*loader.calls, 4);  // was evicted
    EXPECT_GE(cache.Stats().evictions, 2u);
}

TEST(FrameCache, HeldFramesStayValidWhenEvicted) {
    CountingLoader loader;
    FrameCache cache(10, loader, 1 * kFrameBytes, kFrameBytes, false);
    FramePtr held = cache.Get(4);
    cache.Get(5);  // cannot evict 4 (held): both live
    EXPECT_EQ(held->volumes[0].Value(0, 0, 0), 4.0f);
    held.reset();
    cache.Get(6);  // now 4 or 5 goes
    EXPECT_LE(cache.Stats().liveBytes, 1 * kFrameBytes);
}

TEST(FrameCache, AFrameLargerThanTheBudgetIsNotKept) {
    CountingLoader loader;
    FrameCache cache(10, loader, kFrameBytes / 2, kFrameBytes, true);
    EXPECT_EQ(cache.Get(1)->volumes[0].Value(0, 0, 0), 1.0f);
    EXPECT_EQ(cache.Get(1)->volumes[0].Value(0, 0, 0), 1.0f);
    EXPECT_EQ(*loader.calls, 2);
    EXPECT_EQ(cache.Stats().liveBytes, 0u);
}

TEST(FrameCache, ErrorsReachTheCallerAndAreNotKept) {
    CountingLoader loader;
    loader.failAt = 3;
    FrameCache cache(10, loader, 10 * kFrameBytes, kFrameBytes, false);
    try {
        cache.Get(3);
        FAIL() << "expected an error";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("t3.tif"), std::string::npos);
    }
    EXPECT_THROW(cache.Get(3), Error);
    EXPECT_EQ(*loader.calls, 2);  // read again, not remembered as failed
    EXPECT_EQ(cache.Stats().errors, 2u);
    EXPECT_EQ(cache.Get(4)->volumes[0].Value(0, 0, 0), 4.0f);
}

TEST(FrameCache, ReadAheadIsUsed) {
    CountingLoader loader;
    FrameCache cache(10, loader, 4 * kFrameBytes, kFrameBytes, true);
    cache.SetSchedule({1, 2});
    WaitForReadAhead(cache, 2);
    EXPECT_EQ(cache.Get(1)->volumes[0].Value(0, 0, 0), 1.0f);
    EXPECT_EQ(cache.Get(2)->volumes[0].Value(0, 0, 0), 2.0f);
    FrameCacheStats s = cache.Stats();
    EXPECT_EQ(s.readAheadLoads, 2u);
    EXPECT_EQ(s.readAheadUsed, 2u);
    EXPECT_EQ(s.misses, 0u);
    EXPECT_EQ(*loader.calls, 2);
}

TEST(FrameCache, ReadAheadFailuresReachTheCaller) {
    CountingLoader loader;
    loader.failAt = 1;
    FrameCache cache(10, loader, 4 * kFrameBytes, kFrameBytes, true);
    cache.SetSchedule({1});
    WaitForReadAhead(cache, 1);
    EXPECT_THROW(cache.Get(1), Error);
}

// A movie's access pattern: hold frame t while the next ones are read ahead; the live
// bytes never exceed the budget plus one frame in flight, however long the series.
TEST(FrameCache, PeakStaysWithinBudgetPlusOneFrame) {
    for (uint64_t budgetFrames : {1, 2, 3, 5}) {
        CountingLoader loader;
        const uint64_t budget = budgetFrames * kFrameBytes + kFrameBytes / 2;
        FrameCache cache(200, loader, budget, kFrameBytes, true);
        for (int pass = 0; pass < 2; ++pass)
            for (int t = 0; t < 200; ++t) {
                std::vector<int> next;
                for (int k = 1; k <= 8 && t + k < 200; ++k) next.push_back(t + k);
                cache.SetSchedule(next);
                FramePtr current = cache.Get(t);
                ASSERT_EQ(current->volumes[0].Value(1, 1, 1), float(t & 255));
                // "Rendering": give the read-ahead thread a chance now and then.
                if (t % 16 == 0)
                    WaitForReadAhead(cache, cache.Stats().readAheadLoads + 1,
                                     budgetFrames >= 2 ? 10 : 0);
            }
        FrameCacheStats s = cache.Stats();
        EXPECT_LE(s.peakBytes, budget + kFrameBytes) << budgetFrames << " frames of budget";
        // With room for the held frame and one more, reading ahead happens.
        if (budgetFrames >= 2) {
            EXPECT_GT(s.readAheadUsed, 0u) << budgetFrames << " frames";
        }
        EXPECT_EQ(s.hits + s.misses + s.readAheadUsed, 400u);
    }
}

TEST(FrameCache, WholeSeriesFitsSecondPassHitsOnly) {
    CountingLoader loader;
    FrameCache cache(20, loader, 20 * kFrameBytes, kFrameBytes, false);
    for (int t = 0; t < 20; ++t) cache.Get(t);
    for (int t = 0; t < 20; ++t) cache.Get(t);
    EXPECT_EQ(*loader.calls, 20);
    EXPECT_EQ(cache.Stats().hits, 20u);
    EXPECT_LE(cache.Stats().peakBytes, 21 * kFrameBytes);
}

}  // namespace
}  // namespace fluoray
