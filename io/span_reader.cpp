#include "io/span_reader.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <system_error>
#include <thread>

#include "core/error.h"

namespace fluoray {

namespace {

// O_DIRECT wants offsets, lengths and memory aligned to the device's logical block
// (512 bytes here); 4096 covers every common device and file system.
constexpr uint64_t kAlign = 4096;
// Chunks are 4 MiB (the largest request virtio-blk takes in one piece); the bounce
// buffers are 2 MiB aligned huge pages so that one chunk is two DMA segments, not 1024.
constexpr uint64_t kChunk = uint64_t(4) << 20;
constexpr uint64_t kHugePage = uint64_t(2) << 20;
// Below this much data threads and O_DIRECT gain nothing.
constexpr uint64_t kParallelMin = uint64_t(32) << 20;

std::atomic<bool> mapCached{false};

// Mapped volumes start on this alignment (any SIMD load of the voxels may assume it).
constexpr uint64_t kMapAlign = 64;

uint64_t AlignDown(uint64_t v, uint64_t a) {
    return v / a * a;
}
uint64_t AlignUp(uint64_t v, uint64_t a) {
    return (v + a - 1) / a * a;
}

// True when most pages of [lo, hi) of the file are in the page cache: reading them
// through it is then faster than from the device.
bool MostlyCached(int fd, uint64_t lo, uint64_t hi) {
    const uint64_t page = uint64_t(::sysconf(_SC_PAGESIZE));
    const uint64_t a = AlignDown(lo, page), len = hi - a;
    if (len == 0 || len > uint64_t(std::numeric_limits<size_t>::max() / 2)) return false;
    void *p = ::mmap(nullptr, size_t(len), PROT_READ, MAP_SHARED, fd, off_t(a));
    if (p == MAP_FAILED) return false;
    std::vector<unsigned char> resident(size_t((len + page - 1) / page));
    bool ok = ::mincore(p, size_t(len), resident.data()) == 0;
    ::munmap(p, size_t(len));
    if (!ok) return false;
    size_t in = 0;
    for (unsigned char r : resident) in += r & 1;
    return in * 2 > resident.size();
}

// Folds the minimum and maximum of n samples into *lo, *hi.
void FoldRange(const uint8_t *p, size_t n, uint32_t *lo, uint32_t *hi) {
    if (n == 0) return;
    uint8_t a = 255, b = 0;
    for (size_t i = 0; i < n; ++i) a = std::min(a, p[i]), b = std::max(b, p[i]);
    *lo = std::min<uint32_t>(*lo, a), *hi = std::max<uint32_t>(*hi, b);
}
// u16 through signed 16-bit values (v ^ 0x8000 keeps the order): SSE2 has a signed 16-bit
// min/max instruction but no unsigned one, and the emulation runs at a third of the speed
// (the scan was the reader's largest cost after the page faults).
void FoldRange(const uint16_t *p, size_t n, uint32_t *lo, uint32_t *hi) {
    if (n == 0) return;
    int16_t a = std::numeric_limits<int16_t>::max(), b = std::numeric_limits<int16_t>::min();
    for (size_t i = 0; i < n; ++i) {
        const int16_t v = int16_t(p[i] ^ 0x8000u);
        a = std::min(a, v), b = std::max(b, v);
    }
    *lo = std::min<uint32_t>(*lo, uint16_t(a) ^ 0x8000u);
    *hi = std::max<uint32_t>(*hi, uint16_t(b) ^ 0x8000u);
}

struct Worker {
    std::vector<uint32_t> lo, hi;                  // per volume
    std::vector<std::pair<size_t, uint64_t>> cut;  // (volume, byte) splitting a sample
    uint8_t *bounce = nullptr;
    Worker() = default;
    Worker(const Worker &) = delete;
    Worker &operator=(const Worker &) = delete;
    ~Worker() { std::free(bounce); }
};

class SpanReader {
  public:
    SpanReader(const std::string &path, const std::vector<FileSpan> &spans, Dataset *dataset,
               SpanRoute route)
        : path_(path), spans_(spans), dataset_(dataset), route_(route) {}

    void Run() {
        Check();
        Merge();
        uint64_t total = 0, lo = std::numeric_limits<uint64_t>::max(), hi = 0;
        for (const FileSpan &s : spans_) {
            if (s.bytes == 0) continue;
            total += s.bytes;
            lo = std::min(lo, s.offset), hi = std::max(hi, s.offset + s.bytes);
        }
        fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd_ < 0) throw FileError(path_, std::string("cannot open: ") + std::strerror(errno));
        struct Closer {
            int &fd, &dfd;
            ~Closer() {
                if (fd >= 0) ::close(fd);
                if (dfd >= 0) ::close(dfd);
            }
        } closer{fd_, directFd_};
        const bool parallel = total >= kParallelMin || route_ != SpanRoute::Auto;
        const bool cached = route_ == SpanRoute::Auto && parallel && MostlyCached(fd_, lo, hi);
        if ((route_ == SpanRoute::Map || (cached && mapCached.load(std::memory_order_relaxed))) &&
            Mappable())
            mapped_ = Map(lo, hi);
        if (!mapped_) {
            if (route_ == SpanRoute::Direct || (route_ == SpanRoute::Auto && parallel && !cached))
                directFd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC | O_DIRECT);
            if (directFd_ < 0) ::posix_fadvise(fd_, 0, 0, POSIX_FADV_SEQUENTIAL);
            direct_ = directFd_ >= 0;
        }
        MakeTasks();

        int threads = 1;
        if (parallel) threads = int(std::clamp(std::thread::hardware_concurrency(), 2u, 4u));
        threads = int(std::min<size_t>(size_t(threads), tasks_.size()));
        std::vector<Worker> workers(size_t(std::max(threads, 1)));
        std::vector<std::thread> pool;
        try {
            for (int t = 1; t < threads; ++t)
                pool.emplace_back([this, &workers, t] { Work(&workers[size_t(t)]); });
        } catch (const std::system_error &) {
            // No more threads: the ones running and this one share the tasks.
        }
        Work(&workers[0]);
        for (std::thread &t : pool) t.join();
        if (error_) std::rethrow_exception(error_);
        Finish(&workers);
    }

  private:
    // One span per volume, the whole volume, at an offset the mapping keeps aligned.
    // (Spans sorted by offset, Merge; volumes that share file bytes are read, so that
    // none sees another's writes.)
    bool Mappable() const {
        if (spans_.empty() || spans_.size() != dataset_->volumes.size()) return false;
        for (size_t i = 0; i < spans_.size(); ++i) {
            const FileSpan &s = spans_[i];
            if (s.at != 0 || s.offset % kMapAlign != 0) return false;
            if (i > 0 && spans_[i - 1].offset + spans_[i - 1].bytes > s.offset) return false;
        }
        return true;
    }

    // The volumes borrow a private mapping of file bytes [lo, hi); false (nothing changed)
    // where the system refuses it. A file shorter than the spans is an error, as for a read.
    bool Map(uint64_t lo, uint64_t hi) {
        struct stat st;
        if (::fstat(fd_, &st) != 0) return false;
        if (uint64_t(st.st_size) < hi) Truncated(hi);
        const uint64_t page = uint64_t(::sysconf(_SC_PAGESIZE));
        const uint64_t a = AlignDown(lo, page), len = hi - a;
        if (len > uint64_t(std::numeric_limits<size_t>::max() / 2)) return false;
        void *p = ::mmap(nullptr, size_t(len), PROT_READ | PROT_WRITE, MAP_PRIVATE, fd_, off_t(a));
        if (p == MAP_FAILED) return false;
        ::madvise(p, size_t(len), MADV_WILLNEED);
        const std::shared_ptr<const void> owner(
            p, [len](const void *q) { ::munmap(const_cast<void *>(q), size_t(len)); });
        for (const FileSpan &s : spans_)
            dataset_->volumes[s.volume].bytes = VoxelBuffer::Borrow(
                static_cast<uint8_t *>(p) + (s.offset - a), size_t(s.bytes), owner);
        return true;
    }

    void Check() {
        if (!SpansTile(spans_, *dataset_))
            throw FileError(path_, "internal: the data spans do not tile the volumes");
    }

    // Joins spans that continue each other both in the file and in the volume (the strips
    // of a TIFF page, usually), so that a chunk copies a few large pieces.
    void Merge() {
        std::sort(spans_.begin(), spans_.end(),
                  [](const FileSpan &a, const FileSpan &b) { return a.offset < b.offset; });
        size_t n = 0;
        for (const FileSpan &s : spans_) {
            if (s.bytes == 0) continue;
            FileSpan &last = spans_[n > 0 ? n - 1 : 0];
            if (n > 0 && last.offset + last.bytes == s.offset && last.volume == s.volume &&
                last.at + last.bytes == s.at)
                last.bytes += s.bytes;
            else
                spans_[n++] = s;
        }
        spans_.resize(n);
    }

    // One task per 4 MiB chunk of the file that any span touches, with the spans it holds.
    void MakeTasks() {
        std::vector<std::pair<uint64_t, uint32_t>> pairs;  // (chunk, span)
        for (size_t i = 0; i < spans_.size(); ++i) {
            const FileSpan &s = spans_[i];
            if (s.bytes == 0) continue;
            for (uint64_t c = s.offset / kChunk; c <= (s.offset + s.bytes - 1) / kChunk; ++c)
                pairs.emplace_back(c, uint32_t(i));
        }
        std::sort(pairs.begin(), pairs.end());
        spanOf_.resize(pairs.size());
        for (size_t i = 0; i < pairs.size(); ++i) {
            spanOf_[i] = pairs[i].second;
            if (i == 0 || pairs[i].first != pairs[i - 1].first)
                tasks_.push_back({pairs[i].first, i, i + 1});
            else
                tasks_.back().end = i + 1;
        }
    }

    void Work(Worker *w) {
        try {
            w->lo.assign(dataset_->volumes.size(), ~0u);
            w->hi.assign(dataset_->volumes.size(), 0u);
            size_t t;
            while (!failed_.load(std::memory_order_relaxed) &&
                   (t = next_.fetch_add(1, std::memory_order_relaxed)) < tasks_.size())
                DoTask(tasks_[t], w);
        } catch (...) {
            std::lock_guard<std::mutex> lock(mutex_);
            if (!error_) error_ = std::current_exception();
            failed_ = true;
        }
    }

    // pread until n bytes or the end of the file; the count read.
    size_t ReadFully(int fd, uint8_t *dst, size_t n, uint64_t offset, bool *invalid) {
        size_t got = 0;
        while (got < n) {
            ssize_t r = ::pread(fd, dst + got, n - got, off_t(offset + got));
            if (r < 0 && errno == EINTR) continue;
            if (r < 0 && errno == EINVAL && invalid) {
                *invalid = true;
                return got;
            }
            if (r < 0) throw FileError(path_, std::string("read failed: ") + std::strerror(errno));
            if (r == 0) break;
            got += size_t(r);
        }
        return got;
    }

    struct Task {
        uint64_t chunk;
        size_t begin, end;  // into spanOf_
    };

    void DoTask(const Task &task, Worker *w) {
        const uint64_t c0 = task.chunk * kChunk, c1 = c0 + kChunk;
        if (mapped_) {
            for (size_t i = task.begin; i < task.end; ++i) {
                const FileSpan &s = spans_[spanOf_[i]];
                const uint64_t a = std::max(s.offset, c0), b = std::min(s.offset + s.bytes, c1);
                Scan(dataset_->volumes[s.volume], s.volume, s.at + (a - s.offset), size_t(b - a),
                     w);
            }
            return;
        }
        uint64_t need0 = c1, need1 = c0;  // file bytes of this chunk the spans want
        for (size_t i = task.begin; i < task.end; ++i) {
            const FileSpan &s = spans_[spanOf_[i]];
            need0 = std::min(need0, std::max(s.offset, c0));
            need1 = std::max(need1, std::min(s.offset + s.bytes, c1));
        }
        const uint8_t *src = nullptr;  // bytes of file offset `base` on, when bounced
        uint64_t base = 0;
        if (direct_.load(std::memory_order_relaxed)) {
            if (!w->bounce) {
                void *p = nullptr;
                if (::posix_memalign(&p, kHugePage, kChunk) != 0) throw std::bad_alloc();
                ::madvise(p, kChunk, MADV_HUGEPAGE);
                w->bounce = static_cast<uint8_t *>(p);
            }
            base = AlignDown(need0, kAlign);
            const uint64_t len = AlignUp(need1, kAlign) - base;
            bool invalid = false;
            size_t got = ReadFully(directFd_, w->bounce, size_t(len), base, &invalid);
            if (invalid) {
                direct_ = false;  // this file system wants another alignment: go buffered
            } else {
                if (got < need1 - base) Truncated(need1);
                src = w->bounce;
            }
        }
        for (size_t i = task.begin; i < task.end; ++i) {
            const FileSpan &s = spans_[spanOf_[i]];
            const uint64_t a = std::max(s.offset, c0), b = std::min(s.offset + s.bytes, c1);
            Volume &v = dataset_->volumes[s.volume];
            const uint64_t at = s.at + (a - s.offset);
            uint8_t *dst = reinterpret_cast<uint8_t *>(v.bytes.data()) + at;
            const size_t n = size_t(b - a);
            if (src) {
                // Copy and scan in cache-sized blocks: the scan reads what the copy just
                // wrote.
                const size_t kBlock = size_t(64) << 10;
                const uint64_t sb = VoxelBytes(v.type);
                for (size_t o = 0, m; o < n; o += m) {
                    // Blocks end on sample boundaries, so that only the piece's own ends
                    // can cut a sample.
                    m = std::min(kBlock, n - o);
                    if (o + m < n) m -= size_t((at + o + m) % sb);
                    std::memcpy(dst + o, src + (a - base) + o, m);
                    Scan(v, s.volume, at + o, m, w);
                }
            } else {
                if (ReadFully(fd_, dst, n, a, nullptr) < n) Truncated(b);
                Scan(v, s.volume, at, n, w);
            }
        }
    }

    [[noreturn]] void Truncated(uint64_t end) {
        throw FileError(path_, "truncated while reading: data end at byte " + std::to_string(end) +
                                   ", past the end of the file");
    }

    // Folds the samples wholly inside bytes [at, at + n) of volume v; a sample cut by
    // either end is remembered and scanned at the end.
    void Scan(const Volume &v, size_t volume, uint64_t at, size_t n, Worker *w) {
        if (v.type == VoxelType::F32 || n == 0) return;
        const uint64_t sb = VoxelBytes(v.type);
        const uint64_t first = AlignUp(at, sb), last = AlignDown(at + n, sb);
        if (at % sb) w->cut.emplace_back(volume, at);
        if ((at + n) % sb) w->cut.emplace_back(volume, at + n);
        if (last <= first) return;
        if (v.type == VoxelType::U8)
            FoldRange(v.Data<uint8_t>() + first, size_t(last - first), &w->lo[volume],
                      &w->hi[volume]);
        else
            FoldRange(v.Data<uint16_t>() + first / 2, size_t((last - first) / 2), &w->lo[volume],
                      &w->hi[volume]);
    }

    void Finish(std::vector<Worker> *workers) {
        Worker &all = (*workers)[0];
        for (size_t k = 1; k < workers->size(); ++k) {
            Worker &w = (*workers)[k];
            for (size_t v = 0; v < all.lo.size(); ++v)
                all.lo[v] = std::min(all.lo[v], w.lo[v]), all.hi[v] = std::max(all.hi[v], w.hi[v]);
            all.cut.insert(all.cut.end(), w.cut.begin(), w.cut.end());
        }
        for (const auto &[volume, byte] : all.cut) {
            const Volume &v = dataset_->volumes[volume];
            const uint64_t s = byte / 2;  // only u16 samples can be cut
            if (v.type == VoxelType::U16 && s < v.VoxelCount())
                FoldRange(v.Data<uint16_t>() + s, 1, &all.lo[volume], &all.hi[volume]);
        }
        for (size_t i = 0; i < dataset_->volumes.size(); ++i) {
            Volume &v = dataset_->volumes[i];
            if (v.type == VoxelType::F32) continue;
            if (v.VoxelCount() == 0)
                v.dataMin = v.dataMax = 0.0f;
            else
                v.dataMin = float(all.lo[i]), v.dataMax = float(all.hi[i]);
        }
    }

    const std::string &path_;
    std::vector<FileSpan> spans_;
    Dataset *dataset_;
    SpanRoute route_;
    int fd_ = -1, directFd_ = -1;
    bool mapped_ = false;
    std::atomic<bool> direct_{false}, failed_{false};
    std::vector<uint32_t> spanOf_;
    std::vector<Task> tasks_;
    std::atomic<size_t> next_{0};
    std::mutex mutex_;
    std::exception_ptr error_;
};

}  // namespace

// Sorted by (volume, at), each span starts where the previous one of its volume ended
// and each volume ends full.
bool SpansTile(const std::vector<FileSpan> &spans, const Dataset &dataset) {
    std::vector<size_t> order(spans.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return spans[a].volume != spans[b].volume ? spans[a].volume < spans[b].volume
                                                  : spans[a].at < spans[b].at;
    });
    size_t k = 0;
    for (size_t v = 0; v < dataset.volumes.size(); ++v) {
        uint64_t filled = 0;
        for (; k < order.size() && spans[order[k]].volume == v; ++k) {
            const FileSpan &s = spans[order[k]];
            if (s.at != filled || s.offset > std::numeric_limits<uint64_t>::max() - s.bytes)
                return false;
            filled += s.bytes;
        }
        if (filled != dataset.volumes[v].bytes.size()) return false;
    }
    return k == order.size();
}

void MapCachedFiles(bool on) {
    mapCached.store(on);
}

void ReadSpans(const std::string &path, const std::vector<FileSpan> &spans, Dataset *dataset,
               SpanRoute route) {
    SpanReader(path, spans, dataset, route).Run();
}

}  // namespace fluoray
