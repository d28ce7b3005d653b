#include "serve/session.h"

#include <algorithm>
#include <cmath>

#include "serve/http_message.h"
#include "serve/token.h"

namespace fluoray::serve {

void FrameBudget::Record(double pixels, double sampleRate, double ms) {
    const double work = pixels * std::max(sampleRate, 1e-3);
    if (!(work > 0.0) || !(ms >= 0.0)) return;
    const double c = ms / work;
    // A moving average that follows a change of view or data within a few frames.
    cost_ = cost_ > 0.0 ? 0.6 * cost_ + 0.4 * c : c;
}

PreviewChoice FrameBudget::Choose(double pixels, double sampleRate, double budgetMs) const {
    static const double kScales[] = {1.0, 0.75, 0.5, 0.375, 0.25, 0.1875, 0.125};
    static const double kRates[] = {1.0, 0.5};
    if (!(cost_ > 0.0)) return {0.5, 0.5};  // nothing measured yet: a safe first guess
    for (double s : kScales)
        for (double r : kRates)
            if (cost_ * pixels * s * s * sampleRate * r <= budgetMs) return {s, r};
    return {kScales[6], kRates[1]};
}

std::shared_ptr<Session> SessionTable::Add(std::shared_ptr<Session> session) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (int(sessions_.size()) >= max_) {
        // Close the longest-idle session if it has been idle long enough.
        auto oldest = sessions_.end();
        for (auto it = sessions_.begin(); it != sessions_.end(); ++it) {
            std::lock_guard<std::mutex> l(it->second->mutex);
            if (oldest == sessions_.end() || it->second->lastUsed < oldest->second->lastUsed)
                oldest = it;
        }
        const double idle = std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                          oldest->second->lastUsed)
                                .count();
        if (idle < idleSeconds_)
            throw ApiError(429, "this server holds at most " + std::to_string(max_) +
                                    " sessions (--max-sessions); close one first");
        sessions_.erase(oldest);
    }
    session->id = GenerateToken().substr(0, 16);
    sessions_[session->id] = session;
    return session;
}

std::shared_ptr<Session> SessionTable::Get(const std::string &id) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = sessions_.find(id);
    if (it == sessions_.end()) throw ApiError(404, "no session \"" + id + "\"", "id");
    return it->second;
}

bool SessionTable::Remove(const std::string &id) {
    std::lock_guard<std::mutex> lock(mutex_);
    return sessions_.erase(id) > 0;
}

std::vector<std::string> SessionTable::Ids() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> ids;
    for (const auto &[id, s] : sessions_) ids.push_back(id);
    return ids;
}

size_t SessionTable::Size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return sessions_.size();
}

}  // namespace fluoray::serve
