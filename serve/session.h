// A session: one viewer's view of one dataset. It holds the scene (as a Scene with real
// paths, and as its clients see it), the dataset it opened, and the measured cost of
// its frames, from which previews are sized to a frame-time budget.
//
// Sessions live in a SessionTable of at most `maxSessions`; a session unused for
// `idleSeconds` is closed when room is needed.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "core/scene.h"

namespace fluoray::serve {

// How a preview is reduced: the image scale (per axis) and the sample-rate factor.
struct PreviewChoice {
    double scale = 1.0;
    double rateFactor = 1.0;
};

// Sizes previews from measured frame times. A frame's time is modelled as a fixed part
// (the scene's set-up, bounds, the view pass) plus a part proportional to its work, the
// pixels times the summed sample rate of its visible channels (the samples a ray takes):
// ms = fixed + perWork · work, fitted by least squares to the last kSamples frames. A
// preview takes the largest scale (and sample-rate factor) whose predicted time fits the
// budget; when the fixed part alone exceeds it, the largest whose variable part stays
// within half the fixed part (a smaller picture would hardly come sooner).
class FrameBudget {
  public:
    static constexpr int kSamples = 16;
    // A rendered frame: its pixels, summed sample rate and wall time.
    void Record(double pixels, double sampleRate, double ms);
    // The preview for a frame of `pixels` at summed `sampleRate` within `budgetMs`.
    PreviewChoice Choose(double pixels, double sampleRate, double budgetMs) const;
    // The fitted model (0, 0 before the first frame).
    double FixedMs() const;
    double MsPerWork() const;

  private:
    void Fit(double *fixed, double *perWork) const;
    std::vector<std::pair<double, double>> samples_;  // (work, ms), oldest first
};

struct Session {
    std::string id;
    std::string dataset;  // the dataset name it was opened on
    std::string file;     // its real path
    DatasetInfo info;

    std::mutex mutex;  // guards everything below
    Scene scene;
    nlohmann::json clientScene;
    FrameBudget budget;
    nlohmann::json lastFrame = nlohmann::json::object();  // what the last frame took
    std::chrono::steady_clock::time_point lastUsed = std::chrono::steady_clock::now();
};

class SessionTable {
  public:
    SessionTable(int maxSessions, double idleSeconds)
        : max_(maxSessions), idleSeconds_(idleSeconds) {}

    // Adds a session under a fresh random id. Throws ApiError(429) when the table is full
    // of sessions used within the idle time.
    std::shared_ptr<Session> Add(std::shared_ptr<Session> session);
    // Throws ApiError(404) naming the id.
    std::shared_ptr<Session> Get(const std::string &id);
    bool Remove(const std::string &id);
    std::vector<std::string> Ids() const;
    size_t Size() const;
    int Max() const { return max_; }

  private:
    const int max_;
    const double idleSeconds_;
    mutable std::mutex mutex_;
    std::map<std::string, std::shared_ptr<Session>> sessions_;
};

}  // namespace fluoray::serve
