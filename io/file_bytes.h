// The bytes of a file as the binary-format readers (NRRD, CZI, ND2, OIB, ...) see them: a
// read-only mapping, and bounds-checked little-endian access that names what it was
// reading when the bytes run out. Every offset a file states is checked against the
// bytes that exist before it is used; failures throw fluoray::Error "NAME: what is wrong".
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "core/error.h"

namespace fluoray {

// A whole file mapped read-only (POSIX mmap); an empty file maps to no bytes.
class MappedFile {
  public:
    explicit MappedFile(const std::string &path);
    ~MappedFile();
    MappedFile(const MappedFile &) = delete;
    MappedFile &operator=(const MappedFile &) = delete;

    const uint8_t *Data() const { return data_; }
    size_t Size() const { return size_; }
    const std::string &Path() const { return path_; }

  private:
    std::string path_;
    const uint8_t *data_ = nullptr;
    size_t size_ = 0;
};

// A bounds-checked window onto bytes; every read names what it was reading when the
// bytes run out ("NAME: truncated: directory entry 3 at offset 81920 ...").
class ByteView {
  public:
    ByteView(std::string name, const uint8_t *data, size_t size)
        : name_(std::move(name)), data_(data), size_(size) {}

    const std::string &Name() const { return name_; }
    const uint8_t *Data() const { return data_; }
    size_t Size() const { return size_; }

    // Throws unless [offset, offset + count) lies inside the view.
    void Check(uint64_t offset, uint64_t count, const char *what) const;
    const uint8_t *Bytes(uint64_t offset, uint64_t count, const char *what) const {
        Check(offset, count, what);
        return data_ + offset;
    }
    ByteView Sub(uint64_t offset, uint64_t count, const char *what) const {
        return ByteView(name_, Bytes(offset, count, what), size_t(count));
    }
    uint8_t U8(uint64_t offset, const char *what) const { return *Bytes(offset, 1, what); }
    uint16_t U16(uint64_t offset, const char *what) const { return Le<uint16_t>(offset, what); }
    uint32_t U32(uint64_t offset, const char *what) const { return Le<uint32_t>(offset, what); }
    uint64_t U64(uint64_t offset, const char *what) const { return Le<uint64_t>(offset, what); }
    int32_t I32(uint64_t offset, const char *what) const { return int32_t(U32(offset, what)); }
    int64_t I64(uint64_t offset, const char *what) const { return int64_t(U64(offset, what)); }
    double F64(uint64_t offset, const char *what) const {
        uint64_t u = U64(offset, what);
        double d;
        std::memcpy(&d, &u, 8);
        return d;
    }
    std::string String(uint64_t offset, uint64_t count, const char *what) const {
        const uint8_t *p = Bytes(offset, count, what);
        return std::string(reinterpret_cast<const char *>(p), size_t(count));
    }

  private:
    template <typename T>
    T Le(uint64_t offset, const char *what) const {
        const uint8_t *p = Bytes(offset, sizeof(T), what);
        T v = 0;
        for (size_t i = 0; i < sizeof(T); ++i) v |= T(p[i]) << (8 * i);
        return v;
    }

    std::string name_;
    const uint8_t *data_;
    size_t size_;
};

}  // namespace fluoray
