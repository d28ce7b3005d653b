// The service's requests and responses as plain values, so that every handler can be
// called and tested without a socket (serve/service.h); serve/http_server.h converts
// them from and to the HTTP library's types.
//
// Errors, stated once: a handler that refuses a request throws ApiError with the HTTP
// status, a message and, when one parameter is at fault, the field it names (a query
// parameter, a JSON key, or a JSON path such as "/layers/0/group/channels/1/alpha").
// Service::Handle turns it into {"error": message, "field": field} with that status.
#pragma once

#include <map>
#include <stdexcept>
#include <string>

namespace fluoray::serve {

struct Request {
    std::string method;  // "GET", "POST", "PATCH", "DELETE", ...
    std::string path;    // without the query string
    std::multimap<std::string, std::string> query;
    std::map<std::string, std::string> headers;  // names lower-case
    std::string body;
    std::string remoteAddress;

    // The first value of a query parameter, or "" when absent.
    std::string Query(const std::string &name) const {
        auto it = query.find(name);
        return it == query.end() ? std::string() : it->second;
    }
    bool HasQuery(const std::string &name) const { return query.count(name) > 0; }
    std::string Header(const std::string &lowerName) const {
        auto it = headers.find(lowerName);
        return it == headers.end() ? std::string() : it->second;
    }
};

struct Response {
    int status = 200;
    std::string contentType = "application/json";
    std::string body;
    std::map<std::string, std::string> headers;
};

class ApiError : public std::runtime_error {
  public:
    ApiError(int status, const std::string &message, std::string field = "")
        : std::runtime_error(message), status_(status), field_(std::move(field)) {}
    int Status() const { return status_; }
    const std::string &Field() const { return field_; }

  private:
    int status_;
    std::string field_;
};

// A JSON error body: {"error": message[, "field": field]}.
Response ErrorResponse(int status, const std::string &message, const std::string &field = "");

}  // namespace fluoray::serve
