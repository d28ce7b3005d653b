#include "serve/render_queue.h"

#include <algorithm>

#include "serve/http_message.h"

namespace fluoray::serve {

RenderQueue::RenderQueue(size_t capacity, int workers) : capacity_(std::max<size_t>(1, capacity)) {
    for (int i = 0; i < std::max(1, workers); ++i) workers_.emplace_back([this] { WorkerLoop(); });
}

RenderQueue::~RenderQueue() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
        for (auto &[key, tasks] : waiting_)
            for (Task &t : tasks) t.done->set_value(false);
        waiting_.clear();
        turns_.clear();
        count_ = 0;
    }
    wake_.notify_all();
    for (std::thread &w : workers_) w.join();
}

std::future<bool> RenderQueue::Submit(const std::string &key, std::function<void()> run,
                                      bool latestOnly) {
    Task task{std::move(run), latestOnly, std::make_shared<std::promise<bool>>()};
    std::future<bool> result = task.done->get_future();
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stop_) {
            task.done->set_value(false);
            return result;
        }
        std::deque<Task> &tasks = waiting_[key];
        if (latestOnly) {
            // The newest request of a view replaces the ones that have not started.
            for (auto it = tasks.begin(); it != tasks.end();) {
                if (it->latestOnly) {
                    it->done->set_value(false);
                    it = tasks.erase(it);
                    --count_;
                    ++stats_.superseded;
                } else {
                    ++it;
                }
            }
        }
        if (count_ >= capacity_) {
            ++stats_.refused;
            if (tasks.empty()) waiting_.erase(key);
            throw ApiError(503, "the render queue is full (" + std::to_string(capacity_) +
                                    " waiting); try again");
        }
        if (tasks.empty() && std::find(turns_.begin(), turns_.end(), key) == turns_.end())
            turns_.push_back(key);
        tasks.push_back(std::move(task));
        ++count_;
    }
    wake_.notify_one();
    return result;
}

void RenderQueue::Cancel(const std::string &key) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = waiting_.find(key);
    if (it == waiting_.end()) return;
    for (Task &t : it->second) {
        t.done->set_value(false);
        --count_;
        ++stats_.superseded;
    }
    waiting_.erase(it);
    turns_.remove(key);
}

RenderQueueStats RenderQueue::Stats() const {
    std::lock_guard<std::mutex> lock(mutex_);
    RenderQueueStats s = stats_;
    s.waiting = count_;
    return s;
}

void RenderQueue::WorkerLoop() {
    for (;;) {
        Task task;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            wake_.wait(lock, [this] { return stop_ || !turns_.empty(); });
            if (stop_) return;
            // Round robin: the key at the front runs one task and goes to the back.
            std::string key = turns_.front();
            turns_.pop_front();
            std::deque<Task> &tasks = waiting_[key];
            task = std::move(tasks.front());
            tasks.pop_front();
            --count_;
            if (tasks.empty())
                waiting_.erase(key);
            else
                turns_.push_back(key);
            ++stats_.run;
        }
        try {
            task.run();
            task.done->set_value(true);
        } catch (...) {
            task.done->set_exception(std::current_exception());
        }
    }
}

}  // namespace fluoray::serve
