#include "io/frame_cache.h"

#include <atomic>
#include <chrono>

namespace fluoray {

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

uint64_t Frame::Bytes() const {
    uint64_t n = 0;
    for (const Volume &v : volumes) n += v.bytes.size();
    return n;
}

// Live and reserved bytes are atomics apart from the cache's mutex: a frame's deleter
// may run while the mutex is held (eviction) or after the cache is gone.
struct FrameCache::Counters {
    std::atomic<uint64_t> live{0}, reserved{0}, peak{0};
    void NotePeak() {
        uint64_t v = live.load() + reserved.load(), p = peak.load();
        while (v > p && !peak.compare_exchange_weak(p, v)) {
        }
    }
};

FrameCache::FrameCache(int frameCount, Loader loader, uint64_t budgetBytes, uint64_t frameBytes,
                       bool readAhead)
    : frameCount_(frameCount),
      loader_(std::move(loader)),
      budget_(budgetBytes),
      frameBytes_(frameBytes),
      counters_(std::make_shared<Counters>()) {
    // Read-ahead needs room for at least one frame besides the one being rendered.
    if (readAhead && frameBytes_ <= budget_) thread_ = std::thread([this] { ReadAheadLoop(); });
}

FrameCache::~FrameCache() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    changed_.notify_all();
    if (thread_.joinable()) thread_.join();
}

// Reads one frame (without the mutex). Its bytes are reserved from before the read until
// the frame exists, and counted as live until the last holder lets go of it.
FramePtr FrameCache::Load(int t, bool) {
    std::shared_ptr<Counters> counters = counters_;
    counters->reserved += frameBytes_;
    counters->NotePeak();
    std::vector<Volume> volumes;
    try {
        volumes = loader_(t);
    } catch (...) {
        counters->reserved -= frameBytes_;
        throw;
    }
    auto *frame = new Frame{t, std::move(volumes)};
    const uint64_t bytes = frame->Bytes();
    counters->live += bytes;
    counters->reserved -= frameBytes_;
    counters->NotePeak();
    return FramePtr(frame, [counters, bytes](const Frame *f) {
        counters->live -= bytes;
        delete f;
    });
}

bool FrameCache::Scheduled(int t) const {
    for (int s : schedule_)
        if (s == t) return true;
    return false;
}

// Evicts least recently used frames nobody holds until `need` more bytes fit in the
// budget; false when they cannot be made to fit.
bool FrameCache::Evict(uint64_t need, bool spareScheduled) {
    while (counters_->live.load() + counters_->reserved.load() + need > budget_) {
        auto victim = lru_.end();
        for (auto it = lru_.end(); it != lru_.begin();) {
            --it;
            const Entry &e = entries_.at(*it);
            if (e.frame.use_count() == 1 && !(spareScheduled && Scheduled(*it))) {
                victim = it;
                break;
            }
        }
        if (victim == lru_.end()) return false;
        entries_.erase(*victim);  // drops the cache's reference: the deleter frees it
        lru_.erase(victim);
        ++stats_.evictions;
    }
    return true;
}

FramePtr FrameCache::Get(int t) {
    const auto start = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        auto it = entries_.find(t);
        if (it == entries_.end()) break;
        Entry &e = it->second;
        if (e.state == State::Loading) {  // the read-ahead thread is on it
            changed_.wait(lock);
            continue;
        }
        if (e.readAhead) {
            ++stats_.readAheadUsed;
            e.readAhead = false;
        } else if (e.state == State::Ready) {
            ++stats_.hits;
        }
        if (e.state == State::Failed) {
            std::exception_ptr error = e.error;
            entries_.erase(it);
            stats_.waitSeconds += SecondsSince(start);
            std::rethrow_exception(error);
        }
        lru_.splice(lru_.begin(), lru_, e.lru);
        stats_.waitSeconds += SecondsSince(start);
        return e.frame;
    }

    // A miss: make room (frames nobody needs soon first), then read it here.
    ++stats_.misses;
    if (!Evict(frameBytes_, true)) Evict(frameBytes_, false);
    entries_[t] = Entry{};
    lock.unlock();
    FramePtr frame;
    std::exception_ptr error;
    const auto readStart = std::chrono::steady_clock::now();
    try {
        frame = Load(t, false);
    } catch (...) {
        error = std::current_exception();
    }
    lock.lock();
    stats_.readSeconds += SecondsSince(readStart);
    Entry &e = entries_[t];
    if (error || frame->Bytes() > budget_) {
        if (error) ++stats_.errors;
        entries_.erase(t);
    } else {
        e.state = State::Ready;
        e.frame = frame;
        lru_.push_front(t);
        e.lru = lru_.begin();
        e.inLru = true;
    }
    changed_.notify_all();
    stats_.waitSeconds += SecondsSince(start);
    if (error) std::rethrow_exception(error);
    return frame;
}

void FrameCache::SetSchedule(std::vector<int> upcoming) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        schedule_ = std::move(upcoming);
    }
    changed_.notify_all();
}

void FrameCache::ReadAheadLoop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
        int next = -1;
        for (int t : schedule_)
            if (t >= 0 && t < frameCount_ && !entries_.count(t)) {
                next = t;
                break;
            }
        if (next < 0) {
            changed_.wait(lock);
            continue;
        }
        // Only within the budget; frames are let go of without a notification, so look
        // again shortly when nothing can be evicted yet.
        if (!Evict(frameBytes_, true)) {
            changed_.wait_for(lock, std::chrono::milliseconds(20));
            continue;
        }
        entries_[next] = Entry{};
        lock.unlock();
        FramePtr frame;
        std::exception_ptr error;
        const auto readStart = std::chrono::steady_clock::now();
        try {
            frame = Load(next, true);
        } catch (...) {
            error = std::current_exception();
        }
        lock.lock();
        stats_.readSeconds += SecondsSince(readStart);
        ++stats_.readAheadLoads;
        Entry &e = entries_[next];
        e.readAhead = true;
        if (error) {
            ++stats_.errors;
            e.state = State::Failed;  // kept for Get to report
            e.error = error;
        } else {
            e.state = State::Ready;
            e.frame = frame;
            lru_.push_front(next);
            e.lru = lru_.begin();
            e.inLru = true;
        }
        changed_.notify_all();
    }
}

FrameCacheStats FrameCache::Stats() const {
    std::lock_guard<std::mutex> lock(mutex_);
    FrameCacheStats s = stats_;
    s.liveBytes = counters_->live.load();
    s.peakBytes = counters_->peak.load();
    s.budgetBytes = budget_;
    return s;
}

}  // namespace fluoray
