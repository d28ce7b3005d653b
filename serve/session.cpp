#include "serve/session.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "serve/http_message.h"
#include "serve/token.h"

namespace fluoray::serve {

void FrameBudget::Record(double pixels, double sampleRate, double ms) {
    const double work = pixels * std::max(sampleRate, 1e-3);
    if (!(work > 0.0) || !(ms >= 0.0) || !std::isfinite(ms)) return;
    samples_.emplace_back(work, ms);
    if (samples_.size() > size_t(kSamples)) samples_.erase(samples_.begin());
}

void FrameBudget::Fit(double *fixed, double *perWork) const {
    *fixed = 0.0, *perWork = 0.0;
    const double n = double(samples_.size());
    if (samples_.empty()) return;
    double sw = 0, sm = 0, sww = 0, swm = 0;
    for (const auto &[w, m] : samples_) sw += w, sm += m, sww += w * w, swm += w * m;
    const double var = sww - sw * sw / n;
    if (var > 1e-9 * sww) {
        *perWork = (swm - sw * sm / n) / var;
        *fixed = (sm - *perWork * sw) / n;
    }
    // One size seen only, or a fit outside the model (negative parts): proportional.
    if (!(var > 1e-9 * sww) || *perWork <= 0.0 || *fixed < 0.0) {
        *fixed = 0.0;
        *perWork = sm / sw;
    }
}

double FrameBudget::FixedMs() const {
    double f, p;
    Fit(&f, &p);
    return f;
}

double FrameBudget::MsPerWork() const {
    double f, p;
    Fit(&f, &p);
    return p;
}

PreviewChoice FrameBudget::Choose(double pixels, double sampleRate, double budgetMs) const {
    static const double kScales[] = {1.0, 0.75, 0.5, 0.375, 0.25, 0.1875, 0.125};
    static const double kRates[] = {1.0, 0.5};
    if (samples_.empty()) return {0.5, 0.5};  // nothing measured yet: a safe first guess
    double fixed, perWork;
    Fit(&fixed, &perWork);
    const double work = pixels * std::max(sampleRate, 1e-3);
    // The variable part allowed: what the budget leaves, or half the fixed part.
    const double allowed = fixed < budgetMs ? budgetMs - fixed : 0.5 * fixed;
    for (double s : kScales)
        for (double r : kRates)
            if (perWork * work * s * s * r <= allowed) return {s, r};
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
