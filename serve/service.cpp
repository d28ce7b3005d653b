#include "serve/service.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "api/auto_contrast.h"
#include "api/dataset_json.h"
#include "api/default_scene.h"
#include "api/volume_ref.h"
#include "core/error.h"
#include "core/parallel.h"
#include "io/format.h"
#include "io/image_io.h"
#include "render/scene_renderer.h"
#include "serve/assets.h"
#include "serve/image_encoding.h"
#include "serve/scene_patch.h"
#include "serve/token.h"

namespace fluoray::serve {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> SplitPath(const std::string &path) {
    std::vector<std::string> parts;
    std::string cur;
    for (char c : path) {
        if (c == '/') {
            if (!cur.empty()) parts.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    if (!cur.empty()) parts.push_back(cur);
    return parts;
}

Response JsonResponse(const json &j, int status = 200) {
    Response r;
    r.status = status;
    r.body = j.dump();
    r.headers["Cache-Control"] = "no-store";
    return r;
}

json ParseBody(const Request &req) {
    if (req.body.empty()) return json::object();
    try {
        json j = json::parse(req.body);
        if (!j.is_object()) throw ApiError(400, "the body must be a JSON object", "body");
        return j;
    } catch (const json::exception &e) {
        throw ApiError(400, std::string("the body is not valid JSON: ") + e.what(), "body");
    }
}

void KnownKeys(const json &j, std::initializer_list<const char *> keys, const std::string &at) {
    for (auto it = j.begin(); it != j.end(); ++it) {
        bool known = false;
        for (const char *k : keys) known = known || it.key() == k;
        if (!known) throw ApiError(400, "unknown key \"" + it.key() + "\"", at + it.key());
    }
}

void KnownQuery(const Request &req, std::initializer_list<const char *> keys) {
    for (const auto &[k, v] : req.query) {
        bool known = k == "token";
        for (const char *x : keys) known = known || k == x;
        if (!known) throw ApiError(400, "unknown query parameter \"" + k + "\"", k);
    }
}

void ParseSizeParam(const std::string &text, int maxSide, int *w, int *h) {
    size_t x = text.find('x');
    auto number = [&](const std::string &s) {
        if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos)
            throw ApiError(400, "expected WxH, e.g. 800x600, got \"" + text + "\"", "size");
        return std::stoi(s);
    };
    if (x == std::string::npos)
        throw ApiError(400, "expected WxH, e.g. 800x600, got \"" + text + "\"", "size");
    *w = number(text.substr(0, x));
    *h = number(text.substr(x + 1));
    if (*w < 1 || *h < 1 || *w > maxSide || *h > maxSide)
        throw ApiError(
            400,
            text + " is outside 1x1 to " + std::to_string(maxSide) + "x" + std::to_string(maxSide),
            "size");
}

// Every channel of a scene in layer order, with its JSON path.
struct ChannelAt {
    Channel *channel;
    std::string path;
};
std::vector<ChannelAt> Channels(Scene &scene) {
    std::vector<ChannelAt> out;
    for (size_t i = 0; i < scene.layers.size(); ++i) {
        Group &g = scene.layers[i];
        for (size_t j = 0; j < g.channels.size(); ++j)
            out.push_back({&g.channels[j], g.bareChannel
                                               ? "/layers/" + std::to_string(i) + "/channel"
                                               : "/layers/" + std::to_string(i) +
                                                     "/group/channels/" + std::to_string(j)});
    }
    return out;
}

double SummedSampleRate(const Scene &scene) {
    double r = 0.0;
    for (const Group &g : scene.layers)
        if (g.visible)
            for (const Channel &c : g.channels)
                if (c.visible) r += c.tf.sampleRate;
    return std::max(r, 1e-3);
}

uint64_t StatusValue(const char *key) {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind(key, 0) == 0) {
            std::istringstream s(line.substr(std::string(key).size()));
            uint64_t kb = 0;
            s >> kb;
            return kb * 1024;
        }
    return 0;
}

std::string Attachment(const std::string &name) {
    std::string safe;
    for (char c : name)
        safe += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_')
                    ? c
                    : '_';
    return "attachment; filename=\"" + safe + "\"";
}

std::string BaseName(const std::string &dataset) {
    std::string base = fs::path(dataset).filename().string();
    for (const char *ext : {".ome.tiff", ".ome.tif", ".tiff", ".tif", ".nrrd", ".czi", ".lsm",
                            ".oib", ".oif", ".nd2", ".nhdr"})
        if (base.size() > std::strlen(ext) &&
            base.compare(base.size() - std::strlen(ext), std::strlen(ext), ext) == 0) {
            base.resize(base.size() - std::strlen(ext));
            break;
        }
    return base.empty() ? "scene" : base;
}

std::string ReadAll(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace

uint64_t ResidentBytes() {
    return StatusValue("VmRSS:");
}
uint64_t PeakResidentBytes() {
    return StatusValue("VmHWM:");
}

Response ErrorResponse(int status, const std::string &message, const std::string &field) {
    json j = {{"error", message}};
    if (!field.empty()) j["field"] = field;
    Response r = JsonResponse(j, status);
    return r;
}

Service::Service(ServiceOptions options)
    : options_(std::move(options)),
      roots_(options_.roots),
      cache_(options_.cacheBytes),
      // Each session has a frame, a still or a histogram waiting at most, plus jobs.
      queue_(size_t(std::max(1, options_.maxSessions)) * 4 + 16),
      sessions_(std::max(1, options_.maxSessions), options_.idleSeconds) {
    if (options_.workDir.empty()) {
        std::string tmpl = (fs::temp_directory_path() / "fluoray-serve-XXXXXX").string();
        std::vector<char> buf(tmpl.begin(), tmpl.end());
        buf.push_back('\0');
        if (!mkdtemp(buf.data())) throw Error("serve: cannot create a temporary folder");
        workDir_ = buf.data();
        ownWorkDir_ = true;
    } else {
        workDir_ = options_.workDir;
        fs::create_directories(workDir_);
    }
    jobs_ = std::make_unique<MovieJobs>(queue_, cache_, workDir_);
}

Service::~Service() {
    jobs_.reset();
    if (ownWorkDir_) {
        std::error_code ec;
        fs::remove_all(workDir_, ec);
    }
}

void Service::CheckAccess(const Request &req) const {
    if (options_.token.empty()) {
        // Loopback only: the Host a browser sends must be a loopback name, so that a
        // web page elsewhere cannot reach the service by rebinding its own name.
        std::string host = req.Header("host");
        if (!host.empty() && host.front() == '[') {
            host = host.substr(0, host.find(']') + 1);
        } else {
            host = host.substr(0, host.find(':'));
        }
        if (!(host == "localhost" || host == "127.0.0.1" || host == "[::1]" || host.empty()))
            throw ApiError(403, "this server answers requests for localhost only", "host");
        return;
    }
    std::string given;
    std::string auth = req.Header("authorization");
    if (auth.rfind("Bearer ", 0) == 0) given = auth.substr(7);
    if (given.empty()) given = req.Header("x-fluoray-token");
    if (given.empty()) {
        std::string cookie = req.Header("cookie");
        size_t p = cookie.find("fluoray_token=");
        if (p != std::string::npos) {
            size_t e = cookie.find(';', p);
            given = cookie.substr(p + 14, e == std::string::npos ? std::string::npos : e - p - 14);
        }
    }
    if (given.empty()) given = req.Query("token");
    if (!TokensEqual(options_.token, given))
        throw ApiError(401, "a valid token is required (?token=, a Bearer header or the cookie)",
                       "token");
}

Response Service::Handle(const Request &req) {
    try {
        CheckAccess(req);
        if (req.body.size() > options_.maxBodyBytes)
            throw ApiError(
                413, "the body is larger than " + std::to_string(options_.maxBodyBytes) + " bytes",
                "body");
        Response r = Route(req);
        // A valid token given in the link becomes a cookie, so the page's own requests
        // (script, images, API) carry it.
        if (!options_.token.empty() && req.HasQuery("token") && req.path == "/")
            r.headers["Set-Cookie"] =
                "fluoray_token=" + req.Query("token") + "; Path=/; HttpOnly; SameSite=Strict";
        return r;
    } catch (const ApiError &e) {
        return ErrorResponse(e.Status(), e.what(), e.Field());
    } catch (const Error &e) {
        // The library's errors (a file that does not read, a scene it refuses) name
        // the file or the field; the request cannot succeed as it stands.
        return ErrorResponse(422, e.what());
    } catch (const std::bad_alloc &) {
        return ErrorResponse(503, "out of memory for this request");
    } catch (const std::exception &e) {
        return ErrorResponse(500, std::string("internal error: ") + e.what());
    }
}

Response Service::Route(const Request &req) {
    const std::vector<std::string> parts = SplitPath(req.path);
    if (parts.empty() || parts[0] != "api") {
        if (req.method != "GET" && req.method != "HEAD")
            throw ApiError(405, req.method + " is not allowed here", "method");
        const Asset *a = FindAsset(req.path);
        if (!a) throw ApiError(404, "no such page", "path");
        Response r;
        r.contentType = std::string(a->contentType);
        r.body = std::string(a->data);
        r.headers["Cache-Control"] = "no-cache";
        return r;
    }
    auto need = [&](const char *method) {
        if (req.method != method)
            throw ApiError(405,
                           req.method + " is not allowed on " + req.path + " (use " + method + ")",
                           "method");
    };
    if (parts.size() == 2 && parts[1] == "health") {
        need("GET");
        return Health();
    }
    if (parts.size() >= 2 && parts[1] == "datasets") {
        need("GET");
        if (parts.size() == 2) return Datasets();
        std::string name;
        for (size_t i = 2; i < parts.size(); ++i) name += (i > 2 ? "/" : "") + parts[i];
        return DatasetInfo(name);
    }
    if (parts.size() >= 2 && parts[1] == "sessions") {
        if (parts.size() == 2) {
            if (req.method == "GET") return JsonResponse({{"sessions", sessions_.Ids()}});
            need("POST");
            return CreateSession(req);
        }
        return SessionRoute(req, parts);
    }
    if (parts.size() >= 2 && parts[1] == "jobs") return JobRoute(req, parts);
    throw ApiError(404, "no such API route: " + req.path, "path");
}

Response Service::Health() {
    RenderQueueStats q = queue_.Stats();
    VolumeCacheStats c = cache_.Stats();
    return JsonResponse({{"status", "ok"},
                         {"version", "0.1.0"},
                         {"sessions", sessions_.Size()},
                         {"max_sessions", sessions_.Max()},
                         {"threads", ThreadCount()},
                         {"queue",
                          {{"waiting", q.waiting},
                           {"run", q.run},
                           {"superseded", q.superseded},
                           {"refused", q.refused}}},
                         {"cache",
                          {{"bytes", c.bytes},
                           {"peak_bytes", c.peakBytes},
                           {"budget_bytes", c.budgetBytes},
                           {"hits", c.hits},
                           {"misses", c.misses},
                           {"evictions", c.evictions}}},
                         {"rss_bytes", ResidentBytes()},
                         {"peak_rss_bytes", PeakResidentBytes()}});
}

json Service::InfoOf(const std::string &name, const std::string &file) {
    {
        std::lock_guard<std::mutex> lock(infoMutex_);
        auto it = infos_.find(name);
        if (it != infos_.end()) return it->second;
    }
    json j;
    try {
        // The value ranges of `info --json` need every voxel: a dataset larger than the
        // volume cache (or 4 GiB) is described from its header alone, without "range",
        // so listing a folder of large series never reads them whole.
        const fluoray::DatasetInfo header = cache_.Info(file);
        const uint64_t bytes = uint64_t(header.size.x) * uint64_t(header.size.y) *
                               uint64_t(header.size.z) * uint64_t(header.channels) *
                               uint64_t(header.frames) * VoxelBytes(header.type);
        if (bytes > std::min<uint64_t>(options_.cacheBytes, uint64_t(4) << 30)) {
            Dataset described;
            described.info = header;
            described.info.frames = 0;  // no volumes: DatasetInfoJson reads no range
            j = DatasetInfoJson(described);
            j["frames"] = header.frames;
            j.erase("range");
            j["range_omitted"] = "the dataset is larger than the volume cache";
        } else {
            Dataset ds = ReadDataset(file);
            j = DatasetInfoJson(ds);
        }
        j["path"] = name;  // never the real path
    } catch (const Error &e) {
        // The reader's message, with the real path replaced by the name.
        std::string msg = e.what();
        for (size_t p; (p = msg.find(file)) != std::string::npos;)
            msg.replace(p, file.size(), name);
        j = {{"error", msg}};
    }
    std::lock_guard<std::mutex> lock(infoMutex_);
    infos_[name] = j;
    return j;
}

Response Service::Datasets() {
    json list = json::array();
    for (const std::string &name : roots_.List()) {
        json info = InfoOf(name, roots_.Resolve(name));
        json entry = {{"name", name}};
        if (info.contains("error"))
            entry["error"] = info["error"];
        else
            entry["info"] = info;
        list.push_back(entry);
    }
    return JsonResponse({{"datasets", list}});
}

Response Service::DatasetInfo(const std::string &name) {
    std::string file = roots_.Resolve(name, "dataset");
    json info = InfoOf(name, file);
    if (info.contains("error")) throw ApiError(422, info["error"].get<std::string>(), "dataset");
    return JsonResponse({{"name", name}, {"info", info}});
}

Scene Service::CheckedScene(const json &clientScene) {
    Scene scene = SceneFromClient(clientScene, roots_);
    if (scene.width > options_.maxImageSide || scene.height > options_.maxImageSide)
        throw ApiError(400,
                       "the image is larger than " + std::to_string(options_.maxImageSide) +
                           " pixels on a side",
                       "/view/size");
    // Channels and time points that exist in the files.
    for (const ChannelAt &c : Channels(scene)) {
        fluoray::DatasetInfo info;
        try {
            info = cache_.Info(DatasetAddress(c.channel->source));  // its own series
        } catch (const Error &e) {
            throw ApiError(422, e.what(), c.path + "/file");
        }
        if (c.channel->source.channel >= info.channels)
            throw ApiError(400,
                           std::to_string(c.channel->source.channel) + " is outside 0 to " +
                               std::to_string(info.channels - 1),
                           c.path + "/channel");
        const int t = c.channel->source.frame >= 0 ? c.channel->source.frame : scene.frame;
        if (t >= info.frames)
            throw ApiError(
                400, std::to_string(t) + " is outside 0 to " + std::to_string(info.frames - 1),
                c.channel->source.frame >= 0 ? c.path + "/frame" : "/view/frame");
    }
    return scene;
}

json Service::SessionJson(Session &s) {
    json dataset = {
        {"name", s.dataset},
        {"size", {{"x", s.info.size.x}, {"y", s.info.size.y}, {"z", s.info.size.z}}},
        {"channels", s.info.channels},
        {"frames", s.info.frames},
        {"dtype", VoxelTypeName(s.info.type)},
        {"spacing", {{"x", s.info.spacing.x}, {"y", s.info.spacing.y}, {"z", s.info.spacing.z}}},
        {"unit", s.info.unit}};
    std::lock_guard<std::mutex> lock(s.mutex);
    return {
        {"id", s.id}, {"dataset", dataset}, {"scene", s.clientScene}, {"last_frame", s.lastFrame}};
}

Response Service::CreateSession(const Request &req) {
    json body = ParseBody(req);
    KnownKeys(body, {"dataset", "scene", "auto_contrast", "channel", "channel_colors"}, "");
    if (!body.contains("dataset") || !body["dataset"].is_string())
        throw ApiError(400, "give the dataset's name as a string", "dataset");
    auto s = std::make_shared<Session>();
    s->dataset = body["dataset"].get<std::string>();
    s->file = roots_.Resolve(s->dataset, "dataset");
    try {
        s->info = cache_.Info(s->file);
    } catch (const Error &e) {
        std::string msg = e.what();
        for (size_t p; (p = msg.find(s->file)) != std::string::npos;)
            msg.replace(p, s->file.size(), s->dataset);
        throw ApiError(422, msg, "dataset");
    }
    int channel = -1;
    if (body.contains("channel")) {
        if (!body["channel"].is_number_integer())
            throw ApiError(400, "expected a channel number", "channel");
        channel = body["channel"].get<int>();
        if (channel < -1 || channel >= s->info.channels)
            throw ApiError(400,
                           std::to_string(channel) + " is outside 0 to " +
                               std::to_string(s->info.channels - 1),
                           "channel");
    }
    ChannelColors colors = ChannelColors::File;
    if (body.contains("channel_colors") &&
        (!body["channel_colors"].is_string() ||
         !ParseChannelColors(body["channel_colors"].get<std::string>(), &colors)))
        throw ApiError(400, "expected \"file\" or \"spec\"", "channel_colors");
    if (body.contains("scene")) {
        s->scene = CheckedScene(body["scene"]);
    } else {
        s->scene = DefaultScene({s->file}, {s->info}, channel, colors);
    }
    if (body.contains("auto_contrast")) {
        const json &a = body["auto_contrast"];
        double percent = kDefaultAutoContrastPercent;
        if (a.is_number())
            percent = a.get<double>();
        else if (!a.is_boolean())
            throw ApiError(400, "expected true or a percent", "auto_contrast");
        if (!(percent >= 0.0 && percent < 50.0))
            throw ApiError(400, "the percent must be 0 to 50", "auto_contrast");
        if (!a.is_boolean() || a.get<bool>()) {
            VolumeCache::Pins pins(cache_);
            pins.BeginFrame(s->scene);  // the levels the view shows
            AutoContrast(s->scene, pins, percent, pins.Options().memoryBudgetBytes);
        }
    }
    s->clientScene = SceneToClient(s->scene, roots_);
    sessions_.Add(s);
    return JsonResponse(SessionJson(*s), 201);
}

Response Service::SessionRoute(const Request &req, const std::vector<std::string> &parts) {
    std::string id = parts[2].substr(0, 64);
    if (parts.size() == 3 && req.method == "DELETE") {
        if (!sessions_.Remove(id)) throw ApiError(404, "no session \"" + id + "\"", "id");
        queue_.Cancel(id);
        return JsonResponse({{"closed", id}});
    }
    std::shared_ptr<Session> s = sessions_.Get(id);
    {
        std::lock_guard<std::mutex> lock(s->mutex);
        s->lastUsed = std::chrono::steady_clock::now();
    }
    auto need = [&](const char *method) {
        if (req.method != method)
            throw ApiError(405, req.method + " is not allowed on " + req.path, "method");
    };
    if (parts.size() == 3) {
        need("GET");
        return JsonResponse(SessionJson(*s));
    }
    const std::string &what = parts[3];
    if (parts.size() == 4 && what == "scene") {
        if (req.method == "GET") {
            std::lock_guard<std::mutex> lock(s->mutex);
            return JsonResponse(s->clientScene);
        }
        if (req.method == "PATCH") return PatchScene(req, *s, false);
        if (req.method == "PUT") return PatchScene(req, *s, true);
        throw ApiError(405, req.method + " is not allowed on " + req.path, "method");
    }
    if (parts.size() == 4 && what == "scene.json") {
        need("GET");
        Response r;
        {
            std::lock_guard<std::mutex> lock(s->mutex);
            r.body = s->clientScene.dump(2) + "\n";
        }
        r.headers["Content-Disposition"] = Attachment(BaseName(s->dataset) + ".json");
        return r;
    }
    if (parts.size() == 4 && what == "frame") {
        need("GET");
        return Frame(req, *s);
    }
    if (parts.size() == 4 && what == "still") {
        need("GET");
        return Still(req, *s);
    }
    if (parts.size() == 4 && what == "histogram") {
        need("GET");
        return Histogram(req, *s);
    }
    if (parts.size() == 4 && what == "auto-contrast") {
        need("POST");
        return AutoContrastRoute(req, *s);
    }
    if (parts.size() == 4 && what == "movies") {
        need("POST");
        json body = ParseBody(req);
        Scene scene;
        {
            std::lock_guard<std::mutex> lock(s->mutex);
            scene = s->scene;
        }
        json job = jobs_->Start(scene, s->info, body, BaseName(s->dataset));
        return JsonResponse(job, 202);
    }
    throw ApiError(404, "no such session route: " + req.path, "path");
}

Response Service::PatchScene(const Request &req, Session &s, bool replace) {
    json patch = ParseBody(req);
    json merged;
    {
        std::lock_guard<std::mutex> lock(s.mutex);
        merged = replace ? patch : MergePatch(s.clientScene, patch);
    }
    Scene scene = CheckedScene(merged);  // outside the lock: it may read file headers
    json client = SceneToClient(scene, roots_);
    std::lock_guard<std::mutex> lock(s.mutex);
    s.scene = std::move(scene);
    s.clientScene = client;
    return JsonResponse(s.clientScene);
}

Response Service::Frame(const Request &req, Session &s) {
    KnownQuery(req, {"size", "format", "quality", "seq"});
    Scene scene;
    FrameBudget budget;
    {
        std::lock_guard<std::mutex> lock(s.mutex);
        scene = s.scene;
        budget = s.budget;
    }
    if (req.HasQuery("size"))
        ParseSizeParam(req.Query("size"), options_.maxImageSide, &scene.width, &scene.height);
    const std::string format = req.HasQuery("format") ? req.Query("format") : "png";
    if (format != "png" && format != "jpeg")
        throw ApiError(400, "\"" + format + "\" is not one of png, jpeg", "format");
    const std::string quality = req.HasQuery("quality") ? req.Query("quality") : "full";
    if (quality != "preview" && quality != "full")
        throw ApiError(400, "\"" + quality + "\" is not one of preview, full", "quality");
    const std::string seq = req.Query("seq");
    if (seq.size() > 20 || seq.find_first_not_of("0123456789") != std::string::npos)
        throw ApiError(400, "expected a non-negative integer", "seq");

    // A preview: fewer pixels and/or samples, sized so the render fits the budget.
    const int fullW = scene.width, fullH = scene.height;
    PreviewChoice choice;
    if (quality == "preview") {
        // The CPU is shared: with renders of other sessions waiting ahead of this one,
        // each gets a share of the budget, so a preview still arrives about as soon.
        const double budgetMs = options_.previewBudgetMs / double(1 + queue_.Stats().waiting);
        choice = budget.Choose(double(fullW) * fullH, SummedSampleRate(scene), budgetMs);
        scene.width = std::max(1, int(std::lround(fullW * choice.scale)));
        scene.height = std::max(1, int(std::lround(fullH * choice.scale)));
        if (choice.rateFactor != 1.0)
            for (ChannelAt &c : Channels(scene))
                c.channel->tf.sampleRate =
                    std::max(0.01f, float(c.channel->tf.sampleRate * choice.rateFactor));
    }

    struct Result {
        Image image;
        double ms = 0.0, readMs = 0.0;  // the render, and the file reads within it
    };
    auto result = std::make_shared<Result>();
    VolumeCache *cache = &cache_;
    std::future<bool> done = queue_.Submit(
        s.id,
        [result, scene, cache] {
            VolumeCache::Pins pins(*cache);
            auto start = std::chrono::steady_clock::now();
            result->image = RenderScene(scene, pins, pins.Options());
            result->ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count();
            result->readMs = pins.ReadMs();
        },
        true);
    if (done.wait_for(std::chrono::duration<double>(options_.frameTimeoutSeconds)) !=
        std::future_status::ready)
        throw ApiError(503, "the frame did not render in time; try again");
    if (!done.get())
        throw ApiError(409, "superseded by a newer frame request of this session", "seq");

    auto encodeStart = std::chrono::steady_clock::now();
    Response r;
    if (format == "jpeg") {
        r.body = EncodeJpeg(result->image, quality == "preview" ? 80 : 92);
        r.contentType = "image/jpeg";
    } else {
        r.body = EncodePng(result->image, 1);
        r.contentType = "image/png";
    }
    const double encodeMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - encodeStart)
            .count();
    {
        std::lock_guard<std::mutex> lock(s.mutex);
        // The cost model learns the render, not a first read of the file.
        s.budget.Record(double(scene.width) * scene.height, SummedSampleRate(scene),
                        result->ms - result->readMs);
        s.lastFrame = {
            {"render_ms", result->ms}, {"read_ms", result->readMs},        {"encode_ms", encodeMs},
            {"width", scene.width},    {"height", scene.height},           {"quality", quality},
            {"scale", choice.scale},   {"rate_factor", choice.rateFactor}, {"seq", seq}};
    }
    char ms[32];
    std::snprintf(ms, sizeof ms, "%.1f", result->ms);
    r.headers["X-Render-Ms"] = ms;
    r.headers["X-Frame-Seq"] = seq;
    r.headers["X-Frame-Quality"] = quality;
    r.headers["X-Frame-Size"] = std::to_string(scene.width) + "x" + std::to_string(scene.height);
    r.headers["Cache-Control"] = "no-store";
    return r;
}

Response Service::Still(const Request &req, Session &s) {
    KnownQuery(req, {"size", "format"});
    Scene scene;
    {
        std::lock_guard<std::mutex> lock(s.mutex);
        scene = s.scene;
    }
    if (req.HasQuery("size"))
        ParseSizeParam(req.Query("size"), options_.maxImageSide, &scene.width, &scene.height);
    const std::string format = req.HasQuery("format") ? req.Query("format") : "png";
    std::string ext, type;
    WriteOptions wo;
    if (format == "png")
        ext = ".png", type = "image/png";
    else if (format == "png16")
        ext = ".png", type = "image/png", wo.bits = 16;
    else if (format == "tiff16")
        ext = ".tif", type = "image/tiff", wo.bits = 16;
    else if (format == "tiff")
        ext = ".tif", type = "image/tiff";
    else if (format == "exr")
        ext = ".exr", type = "image/x-exr";
    else
        throw ApiError(400, "\"" + format + "\" is not one of png, png16, tiff, tiff16, exr",
                       "format");

    auto image = std::make_shared<Image>();
    VolumeCache *cache = &cache_;
    std::future<bool> done = queue_.Submit(s.id, [image, scene, cache] {
        VolumeCache::Pins pins(*cache);
        *image = RenderScene(scene, pins, pins.Options());
    });
    if (done.wait_for(std::chrono::duration<double>(options_.frameTimeoutSeconds)) !=
        std::future_status::ready)
        throw ApiError(503, "the still did not render in time; try again");
    if (!done.get()) throw ApiError(503, "the server is stopping");
    // Written by io/image_io.h, the CLI's writer, then handed over and removed.
    const std::string path = workDir_ + "/still-" + GenerateToken().substr(0, 12) + ext;
    WriteImage(path, *image, wo);
    Response r;
    r.body = ReadAll(path);
    std::error_code ec;
    fs::remove(path, ec);
    r.contentType = type;
    r.headers["Content-Disposition"] = Attachment(BaseName(s.dataset) + ext);
    return r;
}

Response Service::Histogram(const Request &req, Session &s) {
    KnownQuery(req, {"channel", "bins"});
    Scene scene;
    {
        std::lock_guard<std::mutex> lock(s.mutex);
        scene = s.scene;
    }
    std::vector<ChannelAt> channels = Channels(scene);
    const std::string cs = req.HasQuery("channel") ? req.Query("channel") : "0";
    if (cs.empty() || cs.size() > 6 || cs.find_first_not_of("0123456789") != std::string::npos)
        throw ApiError(400, "expected a channel index", "channel");
    const size_t ci = size_t(std::stoi(cs));
    if (ci >= channels.size())
        throw ApiError(400, cs + " is outside 0 to " + std::to_string(channels.size() - 1),
                       "channel");
    int bins = 256;
    if (req.HasQuery("bins")) {
        std::string b = req.Query("bins");
        if (b.empty() || b.size() > 5 || b.find_first_not_of("0123456789") != std::string::npos ||
            std::stoi(b) < 1 || kHistogramBins % std::stoi(b) != 0)
            throw ApiError(400, "expected a divisor of " + std::to_string(kHistogramBins), "bins");
        bins = std::stoi(b);
    }
    const Channel &c = *channels[ci].channel;
    VolumeCache::Pins pins(cache_);
    pins.BeginFrame(scene);  // the level the view shows
    const Volume &v = pins.Get(c.source, c.source.frame >= 0 ? c.source.frame : scene.frame);
    std::vector<uint64_t> full = ScaledValueHistogram(v);
    std::vector<uint64_t> coarse(size_t(bins), 0);
    for (size_t i = 0; i < full.size(); ++i) coarse[i * size_t(bins) / full.size()] += full[i];
    ContrastWindow w = PercentileWindow(full, kDefaultAutoContrastPercent);
    return JsonResponse({{"channel", ci},
                         {"bins", coarse},
                         {"voxels", v.VoxelCount()},
                         {"data_min", v.dataMin},
                         {"data_max", v.dataMax},
                         {"max_value", v.type == VoxelType::U16 ? MaxValue(v) : 0.0f},
                         {"auto_window", {w.low, w.high}},
                         {"low", c.tf.low},
                         {"high", c.tf.high},
                         {"offset", c.tf.offset}});
}

Response Service::AutoContrastRoute(const Request &req, Session &s) {
    json body = ParseBody(req);
    KnownKeys(body, {"channel", "percent"}, "");
    double percent = kDefaultAutoContrastPercent;
    if (body.contains("percent")) {
        if (!body["percent"].is_number()) throw ApiError(400, "expected a number", "percent");
        percent = body["percent"].get<double>();
        if (!(percent >= 0.0 && percent < 50.0))
            throw ApiError(400, "the percent must be 0 to 50", "percent");
    }
    Scene scene;
    {
        std::lock_guard<std::mutex> lock(s.mutex);
        scene = s.scene;
    }
    std::vector<ChannelAt> channels = Channels(scene);
    int only = -1;
    if (body.contains("channel")) {
        if (!body["channel"].is_number_integer())
            throw ApiError(400, "expected an integer", "channel");
        only = body["channel"].get<int>();
        if (only < 0 || only >= int(channels.size()))
            throw ApiError(
                400,
                std::to_string(only) + " is outside 0 to " + std::to_string(channels.size() - 1),
                "channel");
    }
    VolumeCache::Pins pins(cache_);
    pins.BeginFrame(scene);  // the levels the view shows
    for (size_t i = 0; i < channels.size(); ++i) {
        if (only >= 0 && int(i) != only) continue;
        Channel &c = *channels[i].channel;
        const Volume &v = pins.Get(c.source, c.source.frame >= 0 ? c.source.frame : scene.frame);
        ApplyContrastWindow(PercentileWindow(ScaledValueHistogram(v), percent), &c.tf);
    }
    json client = SceneToClient(scene, roots_);
    std::lock_guard<std::mutex> lock(s.mutex);
    s.scene = std::move(scene);
    s.clientScene = client;
    return JsonResponse(s.clientScene);
}

Response Service::JobRoute(const Request &req, const std::vector<std::string> &parts) {
    if (parts.size() == 2) {
        if (req.method != "GET") throw ApiError(405, req.method + " is not allowed here", "method");
        return JsonResponse({{"jobs", jobs_->List()}});
    }
    const std::string id = parts[2].substr(0, 64);
    if (parts.size() == 3 && req.method == "GET") return JsonResponse(jobs_->Status(id));
    if (parts.size() == 3 && req.method == "DELETE") return JsonResponse(jobs_->Cancel(id));
    if (parts.size() == 4 && parts[3] == "result" && req.method == "GET") {
        MovieJobs::Result res = jobs_->ResultFile(id);
        Response r;
        r.body = ReadAll(res.path);
        r.contentType = res.contentType;
        r.headers["Content-Disposition"] = Attachment(res.downloadName);
        return r;
    }
    throw ApiError(404, "no such job route: " + req.path, "path");
}

}  // namespace fluoray::serve
