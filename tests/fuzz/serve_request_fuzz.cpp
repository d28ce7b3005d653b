// libFuzzer target: fluoray serve's request handling (serve/service.h) on arbitrary
// requests. The input is "METHOD PATH\nBODY": the method from a fixed list chosen by the
// first byte, the path (with "@" standing for an open session's id) up to the first
// newline, the rest as the body. Service::Handle must answer every request with a status
// from 200 to 599 and never throw, crash or trip a sanitizer; the service serves one
// small generated volume.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "serve/service.h"

namespace {

struct Fixture {
    Fixture() {
        dir = "/tmp/fluoray-serve-fuzz-" + std::to_string(getpid());
        std::filesystem::create_directories(dir + "/data");
        std::ofstream out(dir + "/data/ball.nrrd", std::ios::binary);
        out << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\nencoding: raw\n\n";
        for (int i = 0; i < 512; ++i) out.put(char(i % 7 == 0 ? 200 : 10));
        out.close();
        fluoray::serve::ServiceOptions o;
        o.roots = {dir + "/data"};
        o.cacheBytes = 1 << 20;
        o.maxSessions = 4;
        o.maxImageSide = 64;  // keep the fuzzer's frames small
        o.workDir = dir + "/work";
        service = new fluoray::serve::Service(o);
        fluoray::serve::Request r;
        r.method = "POST";
        r.path = "/api/sessions";
        r.body = R"({"dataset": "ball.nrrd"})";
        r.headers["host"] = "localhost";
        id = nlohmann::json::parse(service->Handle(r).body)["id"].get<std::string>();
    }
    std::string dir, id;
    fluoray::serve::Service *service;  // kept for the process's life
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static Fixture fx;
    static const char *kMethods[] = {"GET", "POST", "PATCH", "PUT", "DELETE", "OPTIONS"};
    if (size < 1) return 0;
    std::string in(reinterpret_cast<const char *>(data + 1), size - 1);
    fluoray::serve::Request r;
    r.method = kMethods[data[0] % 6];
    const size_t nl = in.find('\n');
    std::string path = in.substr(0, nl);
    for (size_t p; (p = path.find('@')) != std::string::npos;) path.replace(p, 1, fx.id);
    // Query parameters after '?', split on '&' and '=' as the HTTP layer would.
    const size_t q = path.find('?');
    r.path = path.substr(0, q);
    if (q != std::string::npos) {
        std::string query = path.substr(q + 1);
        size_t start = 0;
        while (start <= query.size()) {
            size_t end = query.find('&', start);
            if (end == std::string::npos) end = query.size();
            std::string kv = query.substr(start, end - start);
            size_t eq = kv.find('=');
            r.query.emplace(kv.substr(0, eq), eq == std::string::npos ? "" : kv.substr(eq + 1));
            start = end + 1;
        }
    }
    r.body = nl == std::string::npos ? "" : in.substr(nl + 1);
    r.headers["host"] = "localhost";
    // Never a DELETE of the fixture's own session: later inputs need it.
    if (r.method == "DELETE" && r.path.find(fx.id) != std::string::npos) return 0;
    fluoray::serve::Response res = fx.service->Handle(r);
    if (res.status < 200 || res.status > 599) std::abort();
    return 0;
}
