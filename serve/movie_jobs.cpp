#include "serve/movie_jobs.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "api/movie.h"
#include "core/error.h"
#include "io/image_io.h"
#include "io/video_writer.h"
#include "render/scene_renderer.h"
#include "serve/http_message.h"
#include "serve/token.h"

namespace fluoray::serve {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr int kMaxRunningJobs = 2;

double NumberAt(const json &j, const char *key, double lo, double hi, double def,
                const std::string &at) {
    if (!j.contains(key)) return def;
    if (!j[key].is_number()) throw ApiError(400, "expected a number", at + key);
    double d = j[key].get<double>();
    if (!(d >= lo && d <= hi))
        throw ApiError(400, "outside " + std::to_string(lo) + " to " + std::to_string(hi),
                       at + key);
    return d;
}

}  // namespace

MovieJobs::~MovieJobs() {
    std::map<std::string, std::shared_ptr<Job>> jobs;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        jobs = jobs_;
    }
    for (auto &[id, job] : jobs) {
        job->cancel = true;
        queue_.Cancel("job-" + id);
    }
    for (auto &[id, job] : jobs)
        if (job->thread.joinable()) job->thread.join();
}

json MovieJobs::StatusOf(const Job &job) {
    json j = {{"id", job.id},
              {"state", job.state},
              {"frames", job.frames},
              {"done", job.done.load()},
              {"progress", job.frames ? double(job.done.load()) / job.frames : 0.0}};
    if (!job.error.empty()) j["error"] = job.error;
    if (job.state == "done") j["result"] = "/api/jobs/" + job.id + "/result";
    return j;
}

json MovieJobs::Start(const Scene &sceneIn, const DatasetInfo &info, const json &req,
                      const std::string &baseName) {
    for (auto it = req.begin(); it != req.end(); ++it)
        if (it.key() != "frames" && it.key() != "rotate" && it.key() != "time" &&
            it.key() != "fps" && it.key() != "size" && it.key() != "easing")
            throw ApiError(400, "unknown key \"" + it.key() + "\"", it.key());
    auto text = [&](const char *key) {
        if (!req[key].is_string()) throw ApiError(400, "expected a string", key);
        return req[key].get<std::string>();
    };
    Scene scene = sceneIn;
    // The plan is the library's (api/movie.h), with its own parsers of "y:360" and
    // "0:9": the same movie as `fluoray movie --rotate y:360 --time 0:9`.
    MovieSpec spec;
    spec.frames = int(NumberAt(req, "frames", 0, 3600, 0, ""));
    const double fps = NumberAt(req, "fps", 1, 120, 30, "");
    std::vector<Scene> plan;
    try {
        if (req.contains("rotate")) spec.rotation = ParseRotation(text("rotate"), "rotate");
        if (req.contains("time"))
            spec.timePoints = ParseTimePoints(text("time"), info.frames, "time");
        if (req.contains("easing")) {
            std::string e = text("easing");
            if (!ParseEasing(e, &spec.easing))
                throw ApiError(400, "\"" + e + "\" is not one of linear, smoothstep", "easing");
        }
        if (req.contains("size")) {
            std::string s = text("size");
            int w = 0, h = 0;
            char x = 0;
            if (std::sscanf(s.c_str(), "%d%c%d", &w, &x, &h) != 3 || x != 'x' || w < 2 || h < 2 ||
                w > 4096 || h > 4096)
                throw ApiError(400, "expected WxH from 2x2 to 4096x4096", "size");
            scene.width = w, scene.height = h;
        }
        // H.264 in yuv420p needs even sides.
        scene.width = std::max(2, scene.width - scene.width % 2);
        scene.height = std::max(2, scene.height - scene.height % 2);
        plan = PlanMovie(scene, {}, spec, info.frames);
    } catch (const Error &e) {
        std::string msg = e.what();
        std::string field = msg.rfind("rotate", 0) == 0 ? "rotate"
                            : msg.rfind("time", 0) == 0 ? "time"
                                                        : "";
        throw ApiError(400, msg, field);
    }
    if (plan.size() > 3600) throw ApiError(400, "at most 3600 frames", "frames");

    auto job = std::make_shared<Job>();
    job->id = GenerateToken().substr(0, 12);
    job->frames = int(plan.size());
    job->baseName = baseName;
    job->dir = workDir_ + "/job-" + job->id;
    std::lock_guard<std::mutex> lock(mutex_);
    int running = 0;
    for (auto &[id, j] : jobs_) running += j->state == "running";
    if (running >= kMaxRunningJobs)
        throw ApiError(429, "at most " + std::to_string(kMaxRunningJobs) +
                                " movies render at once; wait or cancel one");
    jobs_[job->id] = job;
    job->thread = std::thread([this, job, plan = std::move(plan), fps] { Run(job, plan, fps); });
    return StatusOf(*job);
}

void MovieJobs::Run(std::shared_ptr<Job> job, std::vector<Scene> plan, double fps) {
    std::string error, state = "done";
    try {
        fs::create_directories(job->dir);
        job->output = job->dir + "/movie.mp4";
        VideoWriter video(job->output, plan[0].width, plan[0].height, fps);
        for (size_t i = 0; i < plan.size() && !job->cancel; ++i) {
            // Each frame takes its turn in the render queue with the viewers' frames.
            auto image = std::make_shared<Image>();
            VolumeCache *cache = &cache_;
            const Scene &s = plan[i];
            std::future<bool> done = queue_.Submit("job-" + job->id, [image, &s, cache] {
                VolumeCache::Pins pins(*cache);
                *image = RenderScene(s, pins, pins.Options());
            });
            if (!done.get()) break;  // cancelled
            video.Write(*image);
            ++job->done;
        }
        if (job->cancel)
            state = "cancelled";
        else
            video.Finish();
    } catch (const std::exception &e) {
        state = "failed";
        error = e.what();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    job->state = state;
    job->error = error;
}

json MovieJobs::Status(const std::string &id) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = jobs_.find(id);
    if (it == jobs_.end()) throw ApiError(404, "no job \"" + id + "\"", "id");
    return StatusOf(*it->second);
}

json MovieJobs::Cancel(const std::string &id) {
    std::shared_ptr<Job> job;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = jobs_.find(id);
        if (it == jobs_.end()) throw ApiError(404, "no job \"" + id + "\"", "id");
        job = it->second;
    }
    // The job stops before its next frame (state "cancelled" once it has).
    job->cancel = true;
    queue_.Cancel("job-" + id);
    std::lock_guard<std::mutex> lock(mutex_);
    json j = StatusOf(*job);
    j["cancel"] = true;
    return j;
}

json MovieJobs::List() {
    std::lock_guard<std::mutex> lock(mutex_);
    json list = json::array();
    for (auto &[id, job] : jobs_) list.push_back(StatusOf(*job));
    return list;
}

MovieJobs::Result MovieJobs::ResultFile(const std::string &id) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = jobs_.find(id);
    if (it == jobs_.end()) throw ApiError(404, "no job \"" + id + "\"", "id");
    if (it->second->state != "done")
        throw ApiError(409, "the job is " + it->second->state + ", not done", "id");
    return {it->second->output, "video/mp4", it->second->baseName + ".mp4"};
}

}  // namespace fluoray::serve
