// Fixtures for the service tests: a temporary folder of small NRRD volumes written by
// the test itself, and requests built in a line.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "serve/http_message.h"

namespace fluoray::testing {

// A folder under the system's temporary folder, removed with the object.
class TempDir {
  public:
    TempDir() {
        std::string tmpl =
            (std::filesystem::temp_directory_path() / "fluoray-serve-test-XXXXXX").string();
        std::vector<char> buf(tmpl.begin(), tmpl.end());
        buf.push_back('\0');
        path_ = mkdtemp(buf.data());
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    const std::string &Path() const { return path_; }
    std::string operator/(const std::string &name) const { return path_ + "/" + name; }

  private:
    std::string path_;
};

// A u8 NRRD of nx·ny·nz voxels, value(x, y, z) from `value`.
template <typename F>
void WriteNrrdU8(const std::string &path, int nx, int ny, int nz, F value) {
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    std::ofstream out(path, std::ios::binary);
    out << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: " << nx << " " << ny << " " << nz
        << "\nencoding: raw\n\n";
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) out.put(char(uint8_t(value(x, y, z))));
}

// A ball of value 200 in a 24³ volume, background 10.
inline void WriteBall(const std::string &path) {
    WriteNrrdU8(path, 24, 24, 24, [](int x, int y, int z) {
        double dx = x - 11.5, dy = y - 11.5, dz = z - 11.5;
        return dx * dx + dy * dy + dz * dz < 64.0 ? 200 : 10;
    });
}

inline serve::Request Req(const std::string &method, const std::string &target,
                          const std::string &body = "") {
    serve::Request r;
    r.method = method;
    size_t q = target.find('?');
    r.path = target.substr(0, q);
    if (q != std::string::npos) {
        std::string query = target.substr(q + 1);
        size_t start = 0;
        while (start < query.size()) {
            size_t end = query.find('&', start);
            if (end == std::string::npos) end = query.size();
            std::string kv = query.substr(start, end - start);
            size_t eq = kv.find('=');
            r.query.emplace(kv.substr(0, eq), eq == std::string::npos ? "" : kv.substr(eq + 1));
            start = end + 1;
        }
    }
    r.headers["host"] = "127.0.0.1:8080";
    r.body = body;
    return r;
}

inline nlohmann::json Json(const serve::Response &r) {
    return nlohmann::json::parse(r.body);
}

// Width and height from a PNG's IHDR.
inline void PngSize(const std::string &png, int *w, int *h) {
    ASSERT_GE(png.size(), 24u);
    ASSERT_EQ(png.substr(1, 3), "PNG");
    auto be32 = [&](size_t at) {
        return int(uint32_t(uint8_t(png[at])) << 24 | uint32_t(uint8_t(png[at + 1])) << 16 |
                   uint32_t(uint8_t(png[at + 2])) << 8 | uint32_t(uint8_t(png[at + 3])));
    };
    *w = be32(16);
    *h = be32(20);
}

}  // namespace fluoray::testing
