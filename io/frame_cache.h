// FrameCache: time points of one dataset kept in memory, least recently used first out,
// within a byte budget, with read-ahead of the time points the caller says come next on
// a background thread while the current one renders.
//
// Memory, stated once: "live bytes" are the voxel bytes of every Frame alive (in the
// cache, held by a caller, or being read). A read-ahead starts only when the frame fits
// in the budget (after evicting frames nobody holds and nobody is about to need); a
// frame a caller waits for is read whatever the budget, after evicting what can be. So
// live bytes stay within budget + one frame in flight, plus any frames a caller holds
// beyond the one it is rendering; stats.peakBytes records the maximum (the tests check
// it). A frame larger than the whole budget is handed out but never kept.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <vector>

#include "core/volume.h"

namespace fluoray {

struct Frame {
    int t = 0;
    std::vector<Volume> volumes;  // one per channel
    uint64_t Bytes() const;
};
using FramePtr = std::shared_ptr<const Frame>;

struct FrameCacheStats {
    uint64_t hits = 0;            // asked for and already in memory (read by a caller before)
    uint64_t misses = 0;          // read by the caller that asked (it waited for the read)
    uint64_t readAheadLoads = 0;  // read by the background thread
    uint64_t readAheadUsed = 0;   // asked for and read ahead (waited for or not)
    uint64_t evictions = 0;
    uint64_t errors = 0;  // reads that failed
    uint64_t liveBytes = 0, peakBytes = 0, budgetBytes = 0;
    double waitSeconds = 0.0;  // callers' time inside Get (reads and waits)
    double readSeconds = 0.0;  // time spent in the loader, both threads
};

class FrameCache {
  public:
    // Reads one time point's volumes; may throw (the error is handed to Get's caller).
    using Loader = std::function<std::vector<Volume>(int t)>;

    // frameBytes: the expected size of one frame (for the budget checks before a read).
    FrameCache(int frameCount, Loader loader, uint64_t budgetBytes, uint64_t frameBytes,
               bool readAhead = true);
    ~FrameCache();  // stops the read-ahead thread (after its current read)
    FrameCache(const FrameCache &) = delete;
    FrameCache &operator=(const FrameCache &) = delete;

    // Time point t, read now if no one has; blocks until it is in memory. Rethrows the
    // loader's error (and forgets it, so a later Get reads again).
    FramePtr Get(int t);

    // The time points needed next, soonest first: the read-ahead thread reads them in
    // this order as far as the budget allows, and they are the last to be evicted.
    void SetSchedule(std::vector<int> upcoming);

    FrameCacheStats Stats() const;

  private:
    enum class State { Loading, Ready, Failed };
    struct Entry {
        State state = State::Loading;
        FramePtr frame;
        std::exception_ptr error;
        bool readAhead = false;  // read by the background thread, not yet asked for
        bool inLru = false;
        std::list<int>::iterator lru;
    };
    struct Counters;  // shared with the frames' deleters (frames may outlive the cache)

    FramePtr Load(int t, bool readAhead);
    bool Evict(uint64_t need, bool spareScheduled);  // under mutex_
    bool Scheduled(int t) const;                     // under mutex_
    void ReadAheadLoop();

    const int frameCount_;
    Loader loader_;
    const uint64_t budget_, frameBytes_;
    std::shared_ptr<Counters> counters_;

    mutable std::mutex mutex_;
    std::condition_variable changed_;
    std::unordered_map<int, Entry> entries_;
    std::list<int> lru_;  // front: most recently used (Ready entries only)
    std::vector<int> schedule_;
    FrameCacheStats stats_;
    bool stop_ = false;
    std::thread thread_;
};

}  // namespace fluoray
