#include "api/lazy_provider.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/mesh_file.h"

namespace fluoray {

void LazyProvider::Open(const std::vector<std::string> &files) {
    std::vector<std::string> fresh;
    for (const std::string &f : files)
        if (!open_.count(f) && std::find(fresh.begin(), fresh.end(), f) == fresh.end())
            fresh.push_back(f);
    if (fresh.empty()) return;
    const uint64_t share = budget_ / (files_.size() + fresh.size());
    for (const std::string &f : fresh) {
        Open_ o;
        o.dataset = LazyDataset::Open(f, options_);
        LazyDataset *ds = o.dataset.get();
        o.cache = std::make_unique<FrameCache>(
            ds->Frames(), [ds](int t) { return ds->ReadFrame(t); }, share, ds->FrameBytes(),
            readAhead_);
        open_.emplace(f, std::move(o));
        files_.push_back(f);
    }
}

LazyDataset &LazyProvider::Dataset(const std::string &file) {
    auto it = open_.find(file);
    if (it == open_.end()) throw FileError(file, "not opened for the movie");
    return *it->second.dataset;
}

FrameCache &LazyProvider::Cache(const std::string &file) {
    auto it = open_.find(file);
    if (it == open_.end()) throw FileError(file, "not opened for the movie");
    return *it->second.cache;
}

const Volume &LazyProvider::Get(const VolumeRef &ref, int frame) {
    const auto start = std::chrono::steady_clock::now();
    const LazyDataset &ds = Dataset(ref.file);
    const int t = ref.frame >= 0 ? ref.frame : frame;
    CheckVolumeRef(ref, t, ds.Channels(), ds.Frames());
    FramePtr &pin = pins_[{ref.file, t}];
    if (!pin) {
        try {
            pin = Cache(ref.file).Get(t);
        } catch (...) {
            pins_.erase({ref.file, t});
            getSeconds_ +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            throw;
        }
    }
    getSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // The view holds the pinned frame, so its voxels outlive an early ReleaseFrames().
    return respaced_.Get(pin->volumes[size_t(ref.channel)], ref, t, pin);
}

DatasetInfo LazyProvider::Info(const std::string &file) {
    Open({file});
    return Dataset(file).Info();
}

const Mesh &LazyProvider::GetMesh(const std::string &file) {
    auto it = meshes_.find(file);
    if (it == meshes_.end()) it = meshes_.emplace(file, ReadMesh(file)).first;
    return it->second;
}

void LazyProvider::SetSchedule(const std::vector<int> &timePoints) {
    for (auto &[file, o] : open_) o.cache->SetSchedule(timePoints);
}

FrameCacheStats LazyProvider::Stats() const {
    FrameCacheStats sum;
    for (const auto &[file, o] : open_) {
        FrameCacheStats s = o.cache->Stats();
        sum.hits += s.hits, sum.misses += s.misses, sum.readAheadLoads += s.readAheadLoads;
        sum.readAheadUsed += s.readAheadUsed, sum.evictions += s.evictions;
        sum.errors += s.errors, sum.liveBytes += s.liveBytes, sum.peakBytes += s.peakBytes;
        sum.budgetBytes += s.budgetBytes, sum.waitSeconds += s.waitSeconds;
        sum.readSeconds += s.readSeconds;
    }
    return sum;
}

uint64_t DefaultCacheBytes() {
    std::ifstream in("/proc/meminfo");
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream s(line);
        std::string key;
        uint64_t kb = 0;
        if (s >> key >> kb && key == "MemAvailable:" && kb > 0) return kb * 1024 / 4;
    }
    return uint64_t(1) << 30;
}

}  // namespace fluoray
