#include "serve/volume_cache.h"

#include <chrono>

#include "api/volume_ref.h"
#include "core/error.h"
#include "io/mesh_file.h"

namespace fluoray::serve {

LazyDataset &VolumeCache::Open(const std::string &file) {
    auto it = open_.find(file);
    if (it != open_.end()) return *it->second;
    std::unique_ptr<LazyDataset> ds = LazyDataset::Open(file);
    LazyDataset &ref = *ds;
    open_.emplace(file, std::move(ds));
    return ref;
}

DatasetInfo VolumeCache::Info(const std::string &file) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = open_.find(file);
        if (it != open_.end()) return it->second->Info();
    }
    std::lock_guard<std::mutex> read(readMutex_);
    std::lock_guard<std::mutex> lock(mutex_);
    return Open(file).Info();
}

FramePtr VolumeCache::Frame(const std::string &file, int t) {
    const Key key{file, t};
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = entries_.find(key);
        if (it != entries_.end()) {
            lru_.splice(lru_.begin(), lru_, it->second.lru);
            ++stats_.hits;
            return it->second.frame;
        }
    }
    std::lock_guard<std::mutex> read(readMutex_);
    LazyDataset *ds;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = entries_.find(key);  // read by another caller while this one waited
        if (it != entries_.end()) {
            lru_.splice(lru_.begin(), lru_, it->second.lru);
            ++stats_.hits;
            return it->second.frame;
        }
        ds = &Open(file);
        if (t < 0 || t >= ds->Frames())
            throw FileError(file, "time point " + std::to_string(t) + " does not exist (" +
                                      std::to_string(ds->Frames()) + " time points)");
        // Make room before the read, so the new frame fits beside what stays.
        stats_.bytes += ds->FrameBytes();
        Evict();
        stats_.bytes -= ds->FrameBytes();
    }
    if (ds->Frames() > 1 && !fixed_.count(file)) {
        // The spec's value normalisation fixed across time (io/lazy_dataset.h
        // FixRange) from the first time point, as `fluoray movie` does: scrubbing
        // through a time series shows bleaching as it is, not re-normalised per frame.
        ds->FixRange(ds->ReadFrame(0));
        fixed_.insert(file);
    }
    auto frame = std::make_shared<struct Frame>();
    frame->t = t;
    frame->volumes = ds->ReadFrame(t);  // outside mutex_: Stats and hits stay quick
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.misses;
    lru_.push_front(key);
    entries_[key] = Entry{frame, lru_.begin()};
    stats_.bytes += frame->Bytes();
    stats_.peakBytes = std::max(stats_.peakBytes, stats_.bytes);
    Evict();
    return frame;
}

void VolumeCache::Evict() {
    while (stats_.bytes > budget_ && !lru_.empty()) {
        Key victim = lru_.back();
        lru_.pop_back();
        auto it = entries_.find(victim);
        stats_.bytes -= it->second.frame->Bytes();
        entries_.erase(it);
        ++stats_.evictions;
    }
}

VolumeCacheStats VolumeCache::Stats() const {
    std::lock_guard<std::mutex> lock(mutex_);
    VolumeCacheStats s = stats_;
    s.budgetBytes = budget_;
    return s;
}

const Volume &VolumeCache::Pins::Get(const VolumeRef &ref, int frame) {
    const int t = ref.frame >= 0 ? ref.frame : frame;
    CheckSeries(ref);
    const std::string address = DatasetAddress(ref);  // a channel's own series, if any
    FramePtr &pin = pins_[{address, t}];
    if (!pin) {
        const auto start = std::chrono::steady_clock::now();
        try {
            pin = cache_.Frame(address, t);
        } catch (...) {
            pins_.erase({address, t});
            throw;
        }
        readMs_ +=
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
    }
    if (ref.channel < 0 || ref.channel >= int(pin->volumes.size()))
        throw FileError(ref.file, "channel " + std::to_string(ref.channel) + " does not exist (" +
                                      std::to_string(pin->volumes.size()) + " channels)");
    const Volume &v = pin->volumes[size_t(ref.channel)];
    if (!(ref.spacing.x > 0.0 && ref.spacing.y > 0.0 && ref.spacing.z > 0.0)) return v;
    auto key = std::make_tuple(address, ref.channel, t);
    auto it = respaced_.find(key);
    if (it == respaced_.end()) {
        Volume copy = v;
        copy.spacing = ref.spacing;
        it = respaced_.emplace(key, std::move(copy)).first;
    }
    return it->second;
}

const Mesh &VolumeCache::Pins::GetMesh(const std::string &file) {
    auto it = meshes_.find(file);
    if (it == meshes_.end()) it = meshes_.emplace(file, ReadMesh(file)).first;
    return it->second;
}

}  // namespace fluoray::serve
