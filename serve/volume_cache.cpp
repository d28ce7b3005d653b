#include "serve/volume_cache.h"

#include <chrono>

#include "api/level_of_detail.h"
#include "api/volume_ref.h"
#include "core/error.h"
#include "io/mesh_file.h"

namespace fluoray::serve {

LazyDataset &VolumeCache::Open(const std::string &file, int level) {
    auto it = open_.find({file, level});
    if (it != open_.end()) return *it->second;
    ReadOptions options;
    if (level > 0) {
        // A level the frame chose: the file is multiscale (level 0 was opened first).
        const LazyDataset &zero = Open(file, 0);
        if (level >= int(zero.Info().levels.size()))
            throw FileError(file, "has no level " + std::to_string(level));
        options.level = level;
    }
    std::unique_ptr<LazyDataset> ds = LazyDataset::Open(file, options);
    LazyDataset &ref = *ds;
    open_.emplace(std::make_pair(file, level), std::move(ds));
    return ref;
}

DatasetInfo VolumeCache::Info(const std::string &file) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = open_.find({file, 0});
        if (it != open_.end()) return it->second->Info();
    }
    std::lock_guard<std::mutex> read(readMutex_);
    std::lock_guard<std::mutex> lock(mutex_);
    return Open(file, 0).Info();
}

std::shared_ptr<const BrickSource> VolumeCache::Bricks(const VolumeRef &ref, int t, int level) {
    std::lock_guard<std::mutex> lock(bricksMutex_);
    std::unique_ptr<FileBricks> &fb = fileBricks_[level];
    if (!fb) {
        ReadOptions options;
        if (level > 0) options.level = level;
        fb = std::make_unique<FileBricks>(options, budget_);
    }
    return fb->Get(ref, t);
}

FramePtr VolumeCache::Frame(const std::string &file, int t, int level) {
    const Key key{file, level, t};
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
        ds = &Open(file, level);
        if (t < 0 || t >= ds->Frames())
            throw FileError(file, "time point " + std::to_string(t) + " does not exist (" +
                                      std::to_string(ds->Frames()) + " time points)");
        // Make room before the read, so the new frame fits beside what stays.
        stats_.bytes += ds->FrameBytes();
        Evict();
        stats_.bytes -= ds->FrameBytes();
    }
    if (ds->Frames() > 1 && !fixed_.count({file, level})) {
        // The spec's value normalisation fixed across time (io/lazy_dataset.h
        // FixRange) from the first time point, as `fluoray movie` does: scrubbing
        // through a time series shows bleaching as it is, not re-normalised per frame.
        ds->FixRange(ds->ReadFrame(0));
        fixed_.insert({file, level});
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

void VolumeCache::Pins::BeginFrame(const Scene &scene) {
    levels_ = FrameLevels(scene, *this, -1);
}

int VolumeCache::Pins::LevelOf(const std::string &address) const {
    auto it = levels_.find(address);
    return it == levels_.end() ? 0 : it->second;
}

RenderOptions VolumeCache::Pins::Options() const {
    RenderOptions o;
    o.memoryBudgetBytes = cache_.budget_;
    return o;
}

std::shared_ptr<const BrickSource> VolumeCache::Pins::Bricks(const VolumeRef &refIn, int frame) {
    const int t = refIn.frame >= 0 ? refIn.frame : frame;
    CheckSeries(refIn);
    const std::string address = DatasetAddress(refIn);
    const int level = LevelOf(address);
    VolumeRef ref = refIn;
    if (level > 0) {
        // Every level spans level 0's extent (api/level_of_detail.h), as Get gives it.
        DatasetInfo base = Info(address);
        if (ref.spacing != glm::dvec3(0.0)) base.spacing = ref.spacing;
        ref.spacing = LevelSpacing(base, level);
    }
    return cache_.Bricks(ref, t, level);
}

const Volume &VolumeCache::Pins::Get(const VolumeRef &refIn, int frame) {
    const int t = refIn.frame >= 0 ? refIn.frame : frame;
    CheckSeries(refIn);
    const std::string address = DatasetAddress(refIn);  // a channel's own series, if any
    const int level = LevelOf(address);
    VolumeRef ref = refIn;
    if (level > 0) {
        DatasetInfo base = Info(address);
        if (ref.spacing != glm::dvec3(0.0)) base.spacing = ref.spacing;
        ref.spacing = LevelSpacing(base, level);
    }
    const auto pinKey = std::make_tuple(address, level, t);
    FramePtr &pin = pins_[pinKey];
    if (!pin) {
        const auto start = std::chrono::steady_clock::now();
        try {
            pin = cache_.Frame(address, t, level);
        } catch (...) {
            pins_.erase(pinKey);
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
    auto key = std::make_tuple(address, level, ref.channel, t);
    auto it = respaced_.find(key);
    if (it == respaced_.end()) {
        // The pinned frame's voxels, borrowed: the pin outlives this view.
        Volume copy = SharedVoxels(v, pin);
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
