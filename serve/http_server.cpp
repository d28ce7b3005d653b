#include "serve/http_server.h"

#include <algorithm>
#include <cctype>

#include <httplib.h>

#include "core/error.h"

namespace fluoray::serve {

struct HttpServer::Impl {
    Service &service;
    HttpOptions options;
    httplib::Server server;
};

namespace {

Request FromHttplib(const httplib::Request &in) {
    Request r;
    r.method = in.method;
    r.path = in.path;
    for (const auto &[k, v] : in.params) r.query.emplace(k, v);
    for (const auto &[k, v] : in.headers) {
        std::string key = k;
        std::transform(key.begin(), key.end(), key.begin(),
                       [](unsigned char c) { return char(std::tolower(c)); });
        r.headers.emplace(key, v);
    }
    r.body = in.body;
    r.remoteAddress = in.remote_addr;
    return r;
}

void ToHttplib(const Response &in, httplib::Response &out) {
    out.status = in.status;
    for (const auto &[k, v] : in.headers) out.set_header(k, v);
    out.set_content(in.body, in.contentType);
}

}  // namespace

HttpServer::HttpServer(Service &service, HttpOptions options)
    : impl_(new Impl{service, std::move(options), {}}) {
    httplib::Server &s = impl_->server;
    const int threads = impl_->options.connectionThreads;
    s.new_task_queue = [threads] { return new httplib::ThreadPool(size_t(threads)); };
    s.set_payload_max_length(service.Options().maxBodyBytes);
    s.set_keep_alive_max_count(100000);
    s.set_keep_alive_timeout(30);
    s.set_read_timeout(30);
    s.set_write_timeout(60);
    s.set_tcp_nodelay(true);
    Service *svc = &service;
    auto handler = [svc](const httplib::Request &req, httplib::Response &res) {
        ToHttplib(svc->Handle(FromHttplib(req)), res);
    };
    s.Get(".*", handler);
    s.Post(".*", handler);
    s.Put(".*", handler);
    s.Patch(".*", handler);
    s.Delete(".*", handler);
    s.Options(".*", handler);
    // What httplib refuses itself (malformed requests, bodies over the limit) and
    // anything unforeseen, as JSON like every other error.
    s.set_error_handler([](const httplib::Request &, httplib::Response &res) {
        if (!res.body.empty()) return;
        std::string msg = res.status == 413   ? "the body is larger than the limit"
                          : res.status == 400 ? "malformed request"
                                              : "request refused";
        res.set_content(ErrorResponse(res.status, msg).body, "application/json");
    });
    s.set_exception_handler(
        [](const httplib::Request &, httplib::Response &res, std::exception_ptr) {
            res.status = 500;
            res.set_content(ErrorResponse(500, "internal error").body, "application/json");
        });
}

HttpServer::~HttpServer() {
    delete impl_;
}

void HttpServer::Run(const std::function<void(int)> &ready) {
    httplib::Server &s = impl_->server;
    int port = impl_->options.port;
    if (port == 0) {
        port = s.bind_to_any_port(impl_->options.bind);
        if (port <= 0) throw Error("serve: cannot bind " + impl_->options.bind);
    } else if (!s.bind_to_port(impl_->options.bind, port)) {
        throw Error("serve: cannot bind " + impl_->options.bind + ":" + std::to_string(port) +
                    " (in use? try --port 0 for any free port)");
    }
    ready(port);
    s.listen_after_bind();
}

void HttpServer::Stop() {
    impl_->server.stop();
}

}  // namespace fluoray::serve
