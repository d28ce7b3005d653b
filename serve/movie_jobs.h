// Movie export as jobs: a turn about an axis and/or a sweep through time points,
// rendered frame by frame through the service's render queue (so a movie takes its
// turn with the viewers' frames instead of holding the CPU), then encoded to MP4 by
// ffmpeg. A job reports its progress, can be cancelled between frames, and its result
// is downloaded once done.
//
// Request (POST /api/sessions/ID/movies, docs/serve.md): {"rotate": "AXIS[:DEGREES]",
// "time": "START:END[:STEP]", "frames": N, "easing": "linear"|"smoothstep", "fps": F,
// "size": "WxH"}, every key optional; the plan is api/movie.h's PlanMovie, so the same
// keys give the same frames as `fluoray movie`'s flags.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "core/scene.h"
#include "serve/render_queue.h"
#include "serve/volume_cache.h"

namespace fluoray::serve {

class MovieJobs {
  public:
    MovieJobs(RenderQueue &queue, VolumeCache &cache, std::string workDir)
        : queue_(queue), cache_(cache), workDir_(std::move(workDir)) {}
    ~MovieJobs();  // cancels the running jobs and waits for them

    // Validates the request (ApiError 400 naming the key) and starts the job; returns
    // its status.
    nlohmann::json Start(const Scene &scene, const DatasetInfo &info, const nlohmann::json &request,
                         const std::string &baseName);
    nlohmann::json Status(const std::string &id);
    nlohmann::json Cancel(const std::string &id);
    nlohmann::json List();

    struct Result {
        std::string path, contentType, downloadName;
    };
    // ApiError 404 for an unknown job, 409 while it is not done.
    Result ResultFile(const std::string &id);

  private:
    struct Job {
        std::string id, state = "running", error, baseName;  // running, done, failed, cancelled
        std::atomic<int> done{0};
        int frames = 0;
        std::atomic<bool> cancel{false};
        std::string dir, output;
        std::thread thread;
    };
    void Run(std::shared_ptr<Job> job, std::vector<Scene> plan, double fps);
    nlohmann::json StatusOf(const Job &job);  // under mutex_

    RenderQueue &queue_;
    VolumeCache &cache_;
    std::string workDir_;
    std::mutex mutex_;
    std::map<std::string, std::shared_ptr<Job>> jobs_;
};

}  // namespace fluoray::serve
