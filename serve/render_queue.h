// The one queue every render of a service goes through: frames of the viewers'
// sessions, stills, histograms and the frames of movie jobs.
//
// - Bounded: at most `capacity` tasks wait; Submit refuses more (ApiError 503).
// - Latest only: a task submitted with latestOnly replaces the latestOnly tasks of the
//   same key that have not started (they finish as superseded, not rendered): a viewer
//   that moved on is never shown, nor made to wait for, a frame it no longer wants.
// - Fair: keys (sessions, jobs) take turns, one task each, round robin; within a key,
//   tasks run in the order submitted.
// Tasks run on `workers` threads (one by default: each render already uses every core
// through core/parallel.h, and one render at a time keeps a frame's latency lowest).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <list>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace fluoray::serve {

struct RenderQueueStats {
    uint64_t run = 0, superseded = 0, refused = 0;
    size_t waiting = 0;
};

class RenderQueue {
  public:
    explicit RenderQueue(size_t capacity, int workers = 1);
    ~RenderQueue();  // finishes the running tasks; waiting ones finish as superseded
    RenderQueue(const RenderQueue &) = delete;
    RenderQueue &operator=(const RenderQueue &) = delete;

    // The future is true once `run` has run (an exception it throws is delivered by
    // get()), false when it was superseded or the queue stopped before it started.
    std::future<bool> Submit(const std::string &key, std::function<void()> run,
                             bool latestOnly = false);

    // Drops the waiting tasks of a key (a session closed, a job cancelled).
    void Cancel(const std::string &key);

    RenderQueueStats Stats() const;

  private:
    struct Task {
        std::function<void()> run;
        bool latestOnly = false;
        std::shared_ptr<std::promise<bool>> done;
    };
    void WorkerLoop();

    const size_t capacity_;
    mutable std::mutex mutex_;
    std::condition_variable wake_;
    std::map<std::string, std::deque<Task>> waiting_;
    std::list<std::string> turns_;  // keys with waiting tasks, next to run first
    size_t count_ = 0;
    bool stop_ = false;
    RenderQueueStats stats_;
    std::vector<std::thread> workers_;
};

}  // namespace fluoray::serve
