#include "serve/service.h"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "api/auto_contrast.h"
#include "io/scene_file.h"
#include "render/scene_renderer.h"
#include "serve/image_encoding.h"
#include "serve/scene_patch.h"
#include "serve/serve_test_util.h"
#include "serve/volume_cache.h"

namespace fluoray::serve {
namespace {

using nlohmann::json;
using testing::Json;
using testing::Req;
using testing::TempDir;

class ServiceTest : public ::testing::Test {
  protected:
    void SetUp() override {
        testing::WriteBall(dir_ / "data/ball.nrrd");
        testing::WriteNrrdU8(dir_ / "data/ramp.nrrd", 16, 16, 4,
                             [](int x, int, int) { return x * 16; });
        {
            std::ofstream(dir_ / "data/broken.nrrd") << "NRRD0004\ntype: uint8\ndimension: 3\n"
                                                        "sizes: 64 64 64\nencoding: raw\n\n";
        }
        testing::WriteBall(dir_ / "secret.nrrd");
    }
    ServiceOptions Options() {
        ServiceOptions o;
        o.roots = {dir_ / "data"};
        o.cacheBytes = 1 << 20;
        o.maxSessions = 3;
        return o;
    }
    // Opens a session on a dataset; returns its id.
    std::string Open(Service &s, const std::string &dataset = "ball.nrrd") {
        Response r = s.Handle(Req("POST", "/api/sessions", json({{"dataset", dataset}}).dump()));
        EXPECT_EQ(r.status, 201) << r.body;
        return Json(r)["id"].get<std::string>();
    }
    TempDir dir_;
};

TEST_F(ServiceTest, HealthAndDatasetsNameFilesRelativeToTheRoot) {
    Service s(Options());
    EXPECT_EQ(Json(s.Handle(Req("GET", "/api/health")))["status"], "ok");
    Response r = s.Handle(Req("GET", "/api/datasets"));
    ASSERT_EQ(r.status, 200);
    json list = Json(r)["datasets"];
    ASSERT_EQ(list.size(), 3u);
    EXPECT_EQ(list[0]["name"], "ball.nrrd");
    EXPECT_EQ(list[0]["info"]["size"]["x"], 24);
    EXPECT_EQ(list[0]["info"]["path"], "ball.nrrd");
    EXPECT_EQ(list[1]["name"], "broken.nrrd");
    EXPECT_TRUE(list[1].contains("error"));  // the reader's message, the server keeps going
    EXPECT_EQ(r.body.find(dir_.Path()), std::string::npos) << "an absolute path leaked";
    EXPECT_EQ(s.Handle(Req("GET", "/api/health")).status, 200);
}

TEST_F(ServiceTest, DatasetsLargerThanTheCacheAreDescribedFromTheirHeaders) {
    ServiceOptions o = Options();
    o.cacheBytes = 4096;  // ball.nrrd holds 24³ = 13824 voxel bytes
    Service s(o);
    Response r = s.Handle(Req("GET", "/api/datasets/ball.nrrd"));
    ASSERT_EQ(r.status, 200) << r.body;
    json info = Json(r)["info"];
    EXPECT_EQ(info["size"]["x"], 24);
    EXPECT_EQ(info["frames"], 1);
    EXPECT_FALSE(info.contains("range"));
    EXPECT_TRUE(info.contains("range_omitted"));
    EXPECT_EQ(info["path"], "ball.nrrd");
}

TEST_F(ServiceTest, NewSessionHasTheDefaultSceneWithDatasetNames) {
    Service s(Options());
    Response r = s.Handle(Req("POST", "/api/sessions", R"({"dataset": "ball.nrrd"})"));
    ASSERT_EQ(r.status, 201) << r.body;
    json j = Json(r);
    json ch = j["scene"]["layers"][0]["group"]["channels"][0];
    EXPECT_EQ(ch["file"], "ball.nrrd");
    EXPECT_FLOAT_EQ(ch["alpha"].get<float>(), TransferFunction{}.alpha);
    EXPECT_EQ(j["scene"]["view"]["size"], json({512, 512}));
    EXPECT_EQ(r.body.find(dir_.Path()), std::string::npos);
    Response g = s.Handle(Req("GET", "/api/sessions/" + j["id"].get<std::string>() + "/scene"));
    EXPECT_EQ(Json(g), j["scene"]);
}

TEST_F(ServiceTest, PatchMergesIntoTheSceneAndValidatesWithTheSceneParser) {
    Service s(Options());
    std::string id = Open(s);
    std::string at = "/api/sessions/" + id + "/scene";
    Response r = s.Handle(Req("PATCH", at,
                              R"({"view": {"camera": {"azimuth": 30}},
                                  "layers": [{"group": {"channels": [{"alpha": 0.25}]}}]})"));
    ASSERT_EQ(r.status, 200) << r.body;
    json scene = Json(s.Handle(Req("GET", at)));
    EXPECT_EQ(scene["view"]["camera"]["azimuth"], 30.0);
    EXPECT_EQ(scene["view"]["camera"]["elevation"], 0.0);  // untouched keys stay
    EXPECT_FLOAT_EQ(scene["layers"][0]["group"]["channels"][0]["alpha"].get<float>(), 0.25f);
    EXPECT_FLOAT_EQ(scene["layers"][0]["group"]["channels"][0]["gamma3d"].get<float>(),
                    TransferFunction{}.gamma3d);

    // Errors name the field and leave the scene as it was.
    struct Bad {
        const char *patch, *field;
        int status;
    } bad[] = {
        {R"({"layers": [{"group": {"channels": [{"alpha": 1.5}]}}]})",
         "/layers/0/group/channels/0/alpha", 400},
        {R"({"view": {"camera": {"zoom": -1}}})", "/view/camera/zoom", 400},
        {R"({"bogus": 1})", "/bogus", 400},
        {R"({"view": {"size": [9000, 10]}})", "/view/size", 400},
        {R"({"view": {"frame": 3}})", "/view/frame", 400},
        {R"({"layers": [{"group": {"channels": [{"channel": 2}]}}]})",
         "/layers/0/group/channels/0/channel", 400},
        {R"({"layers": [{"group": {"channels": [{"file": "../secret.nrrd"}]}}]})",
         "/layers/0/group/channels/0/file", 403},
        {R"({"layers": [{"group": {"channels": [{"file": "nope.nrrd"}]}}]})",
         "/layers/0/group/channels/0/file", 404},
        {R"({"layers": [{}, {}]})", "/layers", 400},
        {R"({"view": )", "body", 400},
        {R"([1, 2])", "body", 400},
    };
    for (const Bad &b : bad) {
        Response e = s.Handle(Req("PATCH", at, b.patch));
        EXPECT_EQ(e.status, b.status) << b.patch << " → " << e.body;
        EXPECT_EQ(Json(e)["field"], b.field) << b.patch;
        EXPECT_TRUE(Json(e).contains("error"));
    }
    EXPECT_EQ(Json(s.Handle(Req("GET", at))), scene);

    // null takes a key back to its default.
    s.Handle(Req("PATCH", at, R"({"view": {"camera": {"azimuth": null}}})"));
    EXPECT_EQ(Json(s.Handle(Req("GET", at)))["view"]["camera"]["azimuth"], 0.0);
}

TEST_F(ServiceTest, PutReplacesTheSceneAfterTheSameChecks) {
    Service s(Options());
    std::string at = "/api/sessions/" + Open(s) + "/scene";
    Response r = s.Handle(Req("PUT", at, R"({"version": 1, "view": {"size": [64, 32]},
        "layers": [{"channel": {"file": "ramp.nrrd", "alpha": 0.3}}]})"));
    ASSERT_EQ(r.status, 200) << r.body;
    json scene = Json(s.Handle(Req("GET", at)));
    EXPECT_EQ(scene["view"]["size"], json({64, 32}));
    EXPECT_EQ(scene["layers"].size(), 1u);
    EXPECT_EQ(scene["layers"][0]["channel"]["file"], "ramp.nrrd");
    // Without version, with a file outside the root: refused, the scene unchanged.
    EXPECT_EQ(Json(s.Handle(
                  Req("PUT", at, R"({"layers": [{"channel": {"file": "ramp.nrrd"}}]})")))["field"],
              "/version");
    Response out = s.Handle(Req("PUT", at, R"({"version": 1,
        "layers": [{"channel": {"file": "../secret.nrrd"}}]})"));
    EXPECT_EQ(out.status, 403);
    EXPECT_EQ(Json(out)["field"], "/layers/0/channel/file");
    EXPECT_EQ(Json(s.Handle(Req("GET", at))), scene);
}

TEST_F(ServiceTest, FrameIsTheLibrarysRenderOfTheSessionScene) {
    Service s(Options());
    std::string id = Open(s);
    s.Handle(Req("PATCH", "/api/sessions/" + id + "/scene",
                 R"({"view": {"camera": {"azimuth": 40, "elevation": 20}}})"));
    Response r = s.Handle(Req("GET", "/api/sessions/" + id + "/frame?size=40x30&format=png&seq=7"));
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(r.contentType, "image/png");
    EXPECT_EQ(r.headers["X-Frame-Seq"], "7");
    int w = 0, h = 0;
    testing::PngSize(r.body, &w, &h);
    EXPECT_EQ(w, 40);
    EXPECT_EQ(h, 30);

    // The same scene rendered by the library directly, encoded the same way.
    DataRoots roots({dir_ / "data"});
    json client = Json(s.Handle(Req("GET", "/api/sessions/" + id + "/scene")));
    Scene scene = SceneFromClient(client, roots);
    scene.width = 40, scene.height = 30;
    VolumeCache cache(1 << 20);
    VolumeCache::Pins pins(cache);
    EXPECT_EQ(r.body, EncodePng(RenderScene(scene, pins), 1));

    Response p = s.Handle(
        Req("GET", "/api/sessions/" + id + "/frame?size=64x64&quality=preview&format=jpeg"));
    ASSERT_EQ(p.status, 200) << p.body;
    EXPECT_EQ(p.contentType, "image/jpeg");
    EXPECT_EQ(uint8_t(p.body[0]), 0xFF);
    EXPECT_EQ(uint8_t(p.body[1]), 0xD8);
}

// A channel's own series (scene "series"): its channels and time points are checked
// against that series, and the frame reads it. A bioformats2raw OME-Zarr store written
// here by hand (uncompressed chunks): series 0 has one channel, series 1 two.
void WriteSeriesStore(const std::string &root) {
    const json axes = json::array({{{"name", "c"}, {"type", "channel"}},
                                   {{"name", "z"}, {"type", "space"}},
                                   {{"name", "y"}, {"type", "space"}},
                                   {{"name", "x"}, {"type", "space"}}});
    for (int i = 0; i < 2; ++i) {
        const std::string img = root + "/" + std::to_string(i);
        const int channels = i + 1;
        std::filesystem::create_directories(img + "/0");
        std::ofstream(img + "/.zgroup") << R"({"zarr_format": 2})";
        std::ofstream(img + "/.zattrs")
            << json({{"multiscales",
                      {{{"version", "0.4"},
                        {"axes", axes},
                        {"datasets",
                         {{{"path", "0"},
                           {"coordinateTransformations",
                            {{{"type", "scale"}, {"scale", {1, 1, 1, 1}}}}}}}}}}}})
                   .dump();
        const json shape = {channels, 4, 8, 8};
        std::ofstream(img + "/0/.zarray") << json({{"zarr_format", 2},
                                                   {"shape", shape},
                                                   {"chunks", shape},
                                                   {"dtype", "|u1"},
                                                   {"fill_value", 0},
                                                   {"order", "C"},
                                                   {"filters", nullptr},
                                                   {"compressor", nullptr}})
                                                 .dump();
        std::ofstream chunk(img + "/0/0.0.0.0", std::ios::binary);
        for (int v = 0; v < channels * 4 * 8 * 8; ++v) chunk.put(char(v % 5 == 0 ? 200 : 20));
    }
    std::ofstream(root + "/.zgroup") << R"({"zarr_format": 2})";
    std::ofstream(root + "/.zattrs") << R"({"bioformats2raw.layout": 3})";
}

TEST_F(ServiceTest, ChannelsAreCheckedAgainstTheirOwnSeries) {
    WriteSeriesStore(dir_ / "data/b2r.zarr");
    Service s(Options());
    const std::string id = Open(s, "b2r.zarr");
    const std::string at = "/api/sessions/" + id + "/scene";
    Response ok = s.Handle(Req(
        "PATCH", at, R"({"layers": [{"group": {"channels": [{"series": "1", "channel": 1}]}}]})"));
    ASSERT_EQ(ok.status, 200) << ok.body;
    Response frame = s.Handle(Req("GET", "/api/sessions/" + id + "/frame?size=16x16&format=png"));
    EXPECT_EQ(frame.status, 200) << frame.body;
    Response bad = s.Handle(Req(
        "PATCH", at, R"({"layers": [{"group": {"channels": [{"series": "0", "channel": 1}]}}]})"));
    EXPECT_EQ(bad.status, 400) << bad.body;
    EXPECT_EQ(Json(bad)["field"], "/layers/0/group/channels/0/channel") << bad.body;
}

TEST_F(ServiceTest, FrameParametersAreValidated) {
    Service s(Options());
    std::string at = "/api/sessions/" + Open(s) + "/frame";
    struct Bad {
        const char *query, *field;
    } bad[] = {{"?size=8193x10", "size"}, {"?size=0x10", "size"},    {"?size=abc", "size"},
               {"?size=10x-5", "size"},   {"?format=gif", "format"}, {"?quality=best", "quality"},
               {"?seq=-1", "seq"},        {"?colour=1", "colour"}};
    for (const Bad &b : bad) {
        Response e = s.Handle(Req("GET", at + b.query));
        EXPECT_EQ(e.status, 400) << b.query;
        EXPECT_EQ(Json(e)["field"], b.field) << b.query;
    }
}

TEST_F(ServiceTest, BadRequestsGetJsonErrors) {
    Service s(Options());
    EXPECT_EQ(s.Handle(Req("POST", "/api/sessions", "{not json")).status, 400);
    EXPECT_EQ(Json(s.Handle(Req("POST", "/api/sessions", R"({"dataset": 3})")))["field"],
              "dataset");
    EXPECT_EQ(Json(s.Handle(
                  Req("POST", "/api/sessions", R"({"dataset": "ball.nrrd", "x": 1})")))["field"],
              "x");
    EXPECT_EQ(s.Handle(Req("POST", "/api/sessions", R"({"dataset": "../secret.nrrd"})")).status,
              403);
    EXPECT_EQ(s.Handle(Req("POST", "/api/sessions", R"({"dataset": "nope.nrrd"})")).status, 404);
    Response broken = s.Handle(Req("POST", "/api/sessions", R"({"dataset": "broken.nrrd"})"));
    EXPECT_EQ(broken.status, 422);
    EXPECT_NE(Json(broken)["error"].get<std::string>().find("broken.nrrd"), std::string::npos);
    EXPECT_EQ(broken.body.find(dir_.Path()), std::string::npos);
    EXPECT_EQ(s.Handle(Req("GET", "/api/sessions/nosuch/scene")).status, 404);
    EXPECT_EQ(s.Handle(Req("DELETE", "/api/health")).status, 405);
    EXPECT_EQ(s.Handle(Req("GET", "/api/nothing")).status, 404);
    EXPECT_EQ(s.Handle(Req("GET", "/../../etc/passwd")).status, 404);
    Request big = Req("POST", "/api/sessions", std::string((1 << 20) + 1, ' '));
    EXPECT_EQ(s.Handle(big).status, 413);
    EXPECT_EQ(s.Handle(Req("GET", "/api/health")).status, 200);
}

TEST_F(ServiceTest, SessionLimitHolds) {
    Service s(Options());  // at most 3
    std::vector<std::string> ids;
    for (int i = 0; i < 3; ++i) ids.push_back(Open(s));
    Response full = s.Handle(Req("POST", "/api/sessions", R"({"dataset": "ball.nrrd"})"));
    EXPECT_EQ(full.status, 429);
    EXPECT_EQ(s.Handle(Req("DELETE", "/api/sessions/" + ids[0])).status, 200);
    EXPECT_EQ(s.Handle(Req("POST", "/api/sessions", R"({"dataset": "ball.nrrd"})")).status, 201);
    EXPECT_EQ(Json(s.Handle(Req("GET", "/api/health")))["sessions"], 3);
}

TEST_F(ServiceTest, TokenIsCheckedOnEveryRequest) {
    ServiceOptions o = Options();
    o.token = "0123456789abcdef0123456789abcdef";
    Service s(o);
    EXPECT_EQ(s.Handle(Req("GET", "/api/health")).status, 401);
    EXPECT_EQ(s.Handle(Req("GET", "/")).status, 401);
    EXPECT_EQ(s.Handle(Req("GET", "/api/health?token=wrong")).status, 401);
    EXPECT_EQ(s.Handle(Req("GET", "/api/health?token=" + o.token)).status, 200);
    Request bearer = Req("GET", "/api/datasets");
    bearer.headers["authorization"] = "Bearer " + o.token;
    EXPECT_EQ(s.Handle(bearer).status, 200);
    Request cookie = Req("GET", "/api/health");
    cookie.headers["cookie"] = "a=b; fluoray_token=" + o.token;
    EXPECT_EQ(s.Handle(cookie).status, 200);
    // The page opened with the token sets it as a cookie for its own requests.
    Response page = s.Handle(Req("GET", "/?token=" + o.token));
    EXPECT_EQ(page.status, 200);
    EXPECT_NE(page.headers["Set-Cookie"].find("HttpOnly"), std::string::npos);
    // With a token, any Host is fine (the token is the check).
    Request other = Req("GET", "/api/health?token=" + o.token);
    other.headers["host"] = "example.org";
    EXPECT_EQ(s.Handle(other).status, 200);
}

TEST_F(ServiceTest, WithoutATokenOnlyLoopbackHostsAreAnswered) {
    Service s(Options());
    for (const char *host : {"127.0.0.1:8080", "localhost:1234", "[::1]:80", "localhost"}) {
        Request r = Req("GET", "/api/health");
        r.headers["host"] = host;
        EXPECT_EQ(s.Handle(r).status, 200) << host;
    }
    for (const char *host : {"evil.example:8080", "127.0.0.1.evil.example", "10.0.0.1"}) {
        Request r = Req("GET", "/api/health");
        r.headers["host"] = host;
        EXPECT_EQ(s.Handle(r).status, 403) << host;
    }
}

TEST_F(ServiceTest, AutoContrastSetsTheWindowFromTheHistogram) {
    Service s(Options());
    std::string id = Open(s, "ramp.nrrd");  // x·16 for x = 0..15: 16 equal populations
    Response h = s.Handle(Req("GET", "/api/sessions/" + id + "/histogram?channel=0&bins=16"));
    ASSERT_EQ(h.status, 200) << h.body;
    json hist = Json(h);
    uint64_t total = 0;
    for (const json &b : hist["bins"]) total += b.get<uint64_t>();
    EXPECT_EQ(total, 16u * 16u * 4u);
    EXPECT_EQ(hist["bins"][0], 64);  // value 0 → v = 0
    Response r =
        s.Handle(Req("POST", "/api/sessions/" + id + "/auto-contrast", R"({"percent": 10})"));
    ASSERT_EQ(r.status, 200) << r.body;
    json ch = Json(r)["layers"][0]["group"]["channels"][0];
    // 1024 voxels, 64 of each value, 10 % = 102 cut from each end: the window spans
    // value 16 (rank 103) to value 224 (rank 922), in v = value/255, at the histogram's
    // bin edges.
    const double bin = 1.0 / kHistogramBins;
    EXPECT_NEAR(ch["low"].get<double>(), std::floor(16.0 / 255.0 / bin) * bin, 1e-6);
    EXPECT_NEAR(ch["offset"].get<double>(), (std::floor(224.0 / 255.0 / bin) + 1) * bin, 1e-6);
    for (const char *bad : {"0", "3", "", "x", "99999"})
        EXPECT_EQ(
            Json(s.Handle(Req("GET", "/api/sessions/" + id + "/histogram?bins=" + bad)))["field"],
            "bins")
            << bad;
    EXPECT_EQ(Json(s.Handle(Req("GET", "/api/sessions/" + id + "/histogram?channel=1")))["field"],
              "channel");
    EXPECT_EQ(Json(s.Handle(Req("POST", "/api/sessions/" + id + "/auto-contrast",
                                R"({"percent": 60})")))["field"],
              "percent");
}

TEST_F(ServiceTest, StillsAndSceneDownloads) {
    Service s(Options());
    std::string id = Open(s);
    Response scene = s.Handle(Req("GET", "/api/sessions/" + id + "/scene.json"));
    ASSERT_EQ(scene.status, 200);
    EXPECT_NE(scene.headers["Content-Disposition"].find("ball.json"), std::string::npos);
    EXPECT_EQ(Json(scene)["layers"][0]["group"]["channels"][0]["file"], "ball.nrrd");
    Response exr = s.Handle(Req("GET", "/api/sessions/" + id + "/still?format=exr&size=16x16"));
    ASSERT_EQ(exr.status, 200) << exr.body;
    EXPECT_EQ(exr.body.substr(0, 4), std::string("\x76\x2f\x31\x01", 4));  // EXR magic
    Response tif = s.Handle(Req("GET", "/api/sessions/" + id + "/still?format=tiff16&size=16x16"));
    ASSERT_EQ(tif.status, 200) << tif.body;
    EXPECT_EQ(tif.body.substr(0, 2), "II");
    EXPECT_EQ(s.Handle(Req("GET", "/api/sessions/" + id + "/still?format=bmp")).status, 400);
}

TEST_F(ServiceTest, ServesTheViewerPage) {
    Service s(Options());
    Response r = s.Handle(Req("GET", "/"));
    EXPECT_EQ(r.status, 200);
    EXPECT_NE(r.contentType.find("text/html"), std::string::npos);
    EXPECT_EQ(s.Handle(Req("GET", "/viewer.js")).status, 200);
    EXPECT_EQ(s.Handle(Req("GET", "/nope.js")).status, 404);
    EXPECT_EQ(s.Handle(Req("POST", "/")).status, 405);
}

}  // namespace
}  // namespace fluoray::serve

namespace fluoray::serve {
namespace {

TEST_F(ServiceTest, MovieJobRendersAnMp4AndReportsProgress) {
    if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "ffmpeg is not installed (Debian's ffmpeg package)";
    Service s(Options());
    std::string id = Open(s);
    Response bad =
        s.Handle(Req("POST", "/api/sessions/" + id + "/movies", R"({"rotate": "w:90"})"));
    EXPECT_EQ(bad.status, 400);
    EXPECT_EQ(Json(bad)["field"], "rotate");
    EXPECT_EQ(
        Json(s.Handle(Req("POST", "/api/sessions/" + id + "/movies", R"({"speed": 2})")))["field"],
        "speed");
    Response r = s.Handle(Req("POST", "/api/sessions/" + id + "/movies",
                              R"({"rotate": "y:90", "frames": 4, "size": "16x16"})"));
    ASSERT_EQ(r.status, 202) << r.body;
    json job = Json(r);
    EXPECT_EQ(job["frames"], 4);
    const std::string at = "/api/jobs/" + job["id"].get<std::string>();
    for (int i = 0; i < 600 && job["state"] == "running"; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        job = Json(s.Handle(Req("GET", at)));
    }
    ASSERT_EQ(job["state"], "done") << job.dump();
    EXPECT_EQ(job["done"], 4);
    Response mp4 = s.Handle(Req("GET", at + "/result"));
    ASSERT_EQ(mp4.status, 200);
    EXPECT_EQ(mp4.contentType, "video/mp4");
    EXPECT_EQ(mp4.body.substr(4, 4), "ftyp");
    EXPECT_EQ(s.Handle(Req("GET", "/api/jobs/nosuch")).status, 404);
}

TEST_F(ServiceTest, MovieJobCanBeCancelled) {
    if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "ffmpeg is not installed (Debian's ffmpeg package)";
    Service s(Options());
    std::string id = Open(s);
    Response r = s.Handle(Req("POST", "/api/sessions/" + id + "/movies",
                              R"({"rotate": "y:360", "frames": 3000, "size": "32x32"})"));
    ASSERT_EQ(r.status, 202) << r.body;
    const std::string at = "/api/jobs/" + Json(r)["id"].get<std::string>();
    EXPECT_EQ(s.Handle(Req("DELETE", at)).status, 200);
    json job;
    for (int i = 0; i < 600; ++i) {
        job = Json(s.Handle(Req("GET", at)));
        if (job["state"] != "running") break;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_EQ(job["state"], "cancelled");
    EXPECT_LT(job["done"].get<int>(), 3000);
    EXPECT_EQ(s.Handle(Req("GET", at + "/result")).status, 409);
}

}  // namespace
}  // namespace fluoray::serve
