// The service over HTTP/1.1: cpp-httplib (Debian's libcpp-httplib-dev) turns each
// request into a serve::Request, Service::Handle answers it, and the answer goes back
// as is. This file is the only httplib user.
#pragma once

#include <functional>
#include <string>

#include "serve/service.h"

namespace fluoray::serve {

struct HttpOptions {
    std::string bind = "127.0.0.1";
    int port = 8080;             // 0: any free port
    int connectionThreads = 64;  // blocked frame requests each hold one
};

// Binds, calls `ready(port)` once listening, then serves until Stop() (or a signal
// handled by the caller). Throws fluoray::Error when the address cannot be bound.
class HttpServer {
  public:
    HttpServer(Service &service, HttpOptions options);
    ~HttpServer();
    void Run(const std::function<void(int port)> &ready);
    void Stop();

  private:
    struct Impl;
    Impl *impl_;
};

}  // namespace fluoray::serve
