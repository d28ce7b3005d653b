// VoxelBuffer: the bytes of a Volume, either owned (a vector) or borrowed from memory
// that someone else owns (a NumPy array, a mapped file, another volume), kept alive by an
// owner handle for as long as any buffer borrows it.
//
// Conventions, stated once:
// - data() and size() are plain members read inline, so a marcher that takes data() once
//   per frame sees no difference between the two kinds.
// - Copying a buffer copies its bytes into a new owned vector (value semantics, as the
//   vector it replaces); Borrow() is the only way to share memory.
// - Changing the size of a borrowed buffer (resize, assign, reserve) first copies its
//   bytes into owned storage, so the borrowed memory is never written by a resize.
#pragma once

#include <cstddef>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

namespace fluoray {

// An allocator whose resize() leaves new elements uninitialised: a reader that fills a
// volume from a file would otherwise pay for zeroing it first (on a 1 GiB stack the
// zero fill costs as much as the read). The Volume constructor still zeroes.
template <typename T>
struct DefaultInitAllocator : std::allocator<T> {
    template <typename U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };
    using std::allocator<T>::allocator;
    template <typename U>
    void construct(U *p) noexcept {
        ::new (static_cast<void *>(p)) U;
    }
    template <typename U, typename... Args>
    void construct(U *p, Args &&...args) {
        ::new (static_cast<void *>(p)) U(std::forward<Args>(args)...);
    }
};

class VoxelBuffer {
  public:
    using Storage = std::vector<std::byte, DefaultInitAllocator<std::byte>>;

    // VoxelBuffer Public Methods
    VoxelBuffer() = default;
    VoxelBuffer(const VoxelBuffer &other) : storage_(other.begin(), other.end()) { Sync(); }
    VoxelBuffer(VoxelBuffer &&other) noexcept
        : storage_(std::move(other.storage_)),
          data_(other.data_),
          size_(other.size_),
          owner_(std::move(other.owner_)),
          borrowed_(other.borrowed_) {
        other.Reset();
    }
    VoxelBuffer &operator=(const VoxelBuffer &other) {
        if (this != &other) {
            Storage copy(other.begin(), other.end());
            *this = VoxelBuffer();
            storage_ = std::move(copy);
            Sync();
        }
        return *this;
    }
    VoxelBuffer &operator=(VoxelBuffer &&other) noexcept {
        if (this != &other) {
            storage_ = std::move(other.storage_);
            data_ = other.data_, size_ = other.size_;
            owner_ = std::move(other.owner_);
            borrowed_ = other.borrowed_;
            other.Reset();
        }
        return *this;
    }

    // A buffer over `size` bytes at `data` that it does not own. `owner` is held (shared)
    // by this buffer for its lifetime and released when the last borrower goes; it may be
    // null when the caller guarantees the memory outlives the buffer. The voxels are read,
    // never written, through a borrowed buffer by the renderer.
    static VoxelBuffer Borrow(void *data, size_t size, std::shared_ptr<const void> owner) {
        VoxelBuffer b;
        b.data_ = static_cast<std::byte *>(data);
        b.size_ = size;
        b.owner_ = std::move(owner);
        b.borrowed_ = true;
        return b;
    }
    bool Borrowed() const { return borrowed_; }
    // The handle that keeps borrowed memory alive (null for owned buffers).
    const std::shared_ptr<const void> &Owner() const { return owner_; }

    std::byte *data() { return data_; }
    const std::byte *data() const { return data_; }
    size_t size() const { return size_; }
    bool empty() const { return size_ == 0; }
    std::byte *begin() { return data_; }
    std::byte *end() { return data_ + size_; }
    const std::byte *begin() const { return data_; }
    const std::byte *end() const { return data_ + size_; }
    std::byte &operator[](size_t i) { return data_[i]; }
    const std::byte &operator[](size_t i) const { return data_[i]; }

    void reserve(size_t n) {
        Own();
        storage_.reserve(n);
        Sync();
    }
    // New bytes are left uninitialised (DefaultInitAllocator).
    void resize(size_t n) {
        Own();
        storage_.resize(n);
        Sync();
    }
    void assign(size_t n, std::byte value) {
        *this = VoxelBuffer();
        storage_.assign(n, value);
        Sync();
    }

    friend bool operator==(const VoxelBuffer &a, const VoxelBuffer &b) {
        return a.size_ == b.size_ && (a.size_ == 0 || std::memcmp(a.data_, b.data_, a.size_) == 0);
    }

  private:
    // VoxelBuffer Private Methods
    void Sync() { data_ = storage_.data(), size_ = storage_.size(); }
    void Reset() {
        storage_.clear();
        data_ = nullptr, size_ = 0;
        owner_.reset();
        borrowed_ = false;
    }
    // Turns a borrowed buffer into an owned copy of its bytes.
    void Own() {
        if (!borrowed_) return;
        Storage copy(begin(), end());
        *this = VoxelBuffer();
        storage_ = std::move(copy);
        Sync();
    }

    // VoxelBuffer Private Members
    Storage storage_;  // the bytes when owned; empty when borrowed
    std::byte *data_ = nullptr;
    size_t size_ = 0;
    std::shared_ptr<const void> owner_;
    bool borrowed_ = false;
};

}  // namespace fluoray
