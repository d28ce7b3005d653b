// fluoray serve's request handling: every route of the REST API (docs/serve.md) and the
// viewer's files, as a function from a Request to a Response (serve/http_message.h), so
// that the API is tested without sockets and bound to HTTP in one small file
// (serve/http_server.h).
//
// The service is a front door (DESIGN.md, "Front doors and scale-out"): it parses
// requests into scenes (the scene file's own parser, io/scene_file.h) and calls the
// library's functions: DefaultScene for a new session, RenderScene for every frame,
// DatasetInfoJson for the dataset list, AutoContrast for the contrast button.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "serve/data_roots.h"
#include "serve/http_message.h"
#include "serve/movie_jobs.h"
#include "serve/render_queue.h"
#include "serve/session.h"
#include "serve/volume_cache.h"

namespace fluoray::serve {

struct ServiceOptions {
    std::vector<std::string> roots;
    // Required on every request when not empty (bound to anything but loopback). When
    // empty, requests must name a loopback host (no DNS rebinding onto the service).
    std::string token;
    uint64_t cacheBytes = uint64_t(1) << 30;
    int maxSessions = 16;
    size_t maxBodyBytes = size_t(1) << 20;
    int maxImageSide = 8192;
    double previewBudgetMs = 45.0;  // render time a preview frame aims at
    double idleSeconds = 1800.0;    // a session unused this long may be closed
    double frameTimeoutSeconds = 300.0;
    std::string workDir;  // stills and movies are written here ("" = a temporary folder)
};

class Service {
  public:
    explicit Service(ServiceOptions options);
    ~Service();

    // Never throws: every failure is a JSON error response.
    Response Handle(const Request &request);

    const ServiceOptions &Options() const { return options_; }

  private:
    Response Route(const Request &req);
    void CheckAccess(const Request &req) const;

    Response Health();
    Response Datasets();
    Response DatasetInfo(const std::string &name);
    Response CreateSession(const Request &req);
    Response SessionRoute(const Request &req, const std::vector<std::string> &parts);
    Response Frame(const Request &req, Session &session);
    Response Still(const Request &req, Session &session);
    Response Histogram(const Request &req, Session &session);
    Response AutoContrastRoute(const Request &req, Session &session);
    Response PatchScene(const Request &req, Session &session, bool replace);
    Response JobRoute(const Request &req, const std::vector<std::string> &parts);

    // The scene a client sent (merged), checked against the data and the limits.
    Scene CheckedScene(const nlohmann::json &clientScene);
    nlohmann::json SessionJson(Session &session);
    nlohmann::json InfoOf(const std::string &name, const std::string &file);

    ServiceOptions options_;
    DataRoots roots_;
    VolumeCache cache_;
    RenderQueue queue_;
    SessionTable sessions_;
    std::unique_ptr<MovieJobs> jobs_;
    std::string workDir_;
    bool ownWorkDir_ = false;

    std::mutex infoMutex_;
    std::map<std::string, nlohmann::json> infos_;  // by dataset name: info --json, or error
};

// The current and peak resident memory of this process (/proc/self/status), bytes.
uint64_t ResidentBytes();
uint64_t PeakResidentBytes();

}  // namespace fluoray::serve
