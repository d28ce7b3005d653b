// Helpers for the reader tests: a temporary folder, writing bytes, compressing them the
// way the formats expect, and little-endian packing.
#pragma once

#include <bzlib.h>
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"

namespace fluoray::testing {

using Bytes = std::vector<uint8_t>;

class TempDir {
  public:
    TempDir() {
        std::string tmpl = (std::filesystem::temp_directory_path() / "fluoray-io-XXXXXX").string();
        path_ = mkdtemp(tmpl.data()) ? tmpl : std::string();
    }
    ~TempDir() {
        std::error_code ec;
        if (!path_.empty()) std::filesystem::remove_all(path_, ec);
    }
    std::string operator/(const std::string &name) const { return path_ + "/" + name; }
    const std::string &Path() const { return path_; }

  private:
    std::string path_;
};

inline void WriteFile(const std::string &path, const Bytes &bytes) {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char *>(bytes.data()), std::streamsize(bytes.size()));
}

inline void WriteFile(const std::string &path, const std::string &text) {
    WriteFile(path, Bytes(text.begin(), text.end()));
}

inline Bytes ReadAll(const std::string &path) {
    std::ifstream f(path, std::ios::binary);
    return Bytes(std::istreambuf_iterator<char>(f), {});
}

inline Bytes Concat(const std::string &text, const Bytes &bytes) {
    Bytes out(text.begin(), text.end());
    out.insert(out.end(), bytes.begin(), bytes.end());
    return out;
}

// gzip (not zlib) framing: windowBits 15 + 16.
inline Bytes Gzip(const Bytes &in) {
    z_stream zs{};
    deflateInit2(&zs, 6, Z_DEFLATED, 31, 8, Z_DEFAULT_STRATEGY);
    Bytes out(deflateBound(&zs, uLong(in.size())) + 64);
    zs.next_in = const_cast<Bytef *>(in.data());
    zs.avail_in = uInt(in.size());
    zs.next_out = out.data();
    zs.avail_out = uInt(out.size());
    deflate(&zs, Z_FINISH);
    out.resize(zs.total_out);
    deflateEnd(&zs);
    return out;
}

inline Bytes Zlib(const Bytes &in) {
    uLongf n = compressBound(uLong(in.size()));
    Bytes out(n);
    compress2(out.data(), &n, in.data(), uLong(in.size()), 6);
    out.resize(n);
    return out;
}

inline Bytes Bzip2(const Bytes &in) {
    unsigned n = unsigned(in.size() + in.size() / 100 + 700);
    Bytes out(n);
    BZ2_bzBuffToBuffCompress(reinterpret_cast<char *>(out.data()), &n,
                             reinterpret_cast<char *>(const_cast<uint8_t *>(in.data())),
                             unsigned(in.size()), 9, 0, 0);
    out.resize(n);
    return out;
}

// Appends v as `bytes` little-endian bytes.
inline void PutLe(Bytes *b, uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) b->push_back(uint8_t(v >> (8 * i)));
}
inline void PutBe(Bytes *b, uint64_t v, int bytes) {
    for (int i = bytes - 1; i >= 0; --i) b->push_back(uint8_t(v >> (8 * i)));
}
template <typename T>
inline void PutRaw(Bytes *b, T v) {
    uint8_t tmp[sizeof(T)];
    std::memcpy(tmp, &v, sizeof(T));
    b->insert(b->end(), tmp, tmp + sizeof(T));
}

inline bool FileExistsForTest(const std::string &path) {
    return std::filesystem::exists(path);
}

// The data folder, or "" (then the caller skips).
inline std::string DataDir() {
#ifdef FLUORAY_DATA_DIR
    std::string d = FLUORAY_DATA_DIR;
    if (std::filesystem::exists(d + "/MANIFEST.tsv")) return d;
#endif
    return "";
}

// Expects `f` to throw fluoray::Error whose message contains `part`.
template <typename F>
::testing::AssertionResult ThrowsWith(F f, const std::string &part) {
    try {
        f();
    } catch (const fluoray::Error &e) {
        if (std::string(e.what()).find(part) != std::string::npos)
            return ::testing::AssertionSuccess();
        return ::testing::AssertionFailure()
               << "message \"" << e.what() << "\" lacks \"" << part << "\"";
    } catch (const std::exception &e) {
        return ::testing::AssertionFailure() << "not a fluoray::Error: " << e.what();
    }
    return ::testing::AssertionFailure() << "no exception (expected \"" << part << "\")";
}

}  // namespace fluoray::testing
