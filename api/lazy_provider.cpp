#include "api/lazy_provider.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>

#include "api/level_of_detail.h"
#include "core/error.h"
#include "io/mesh_file.h"
#include "io/multiscale.h"

namespace fluoray {

void LazyProvider::Open(const std::vector<std::string> &files) {
    std::vector<std::string> fresh;
    for (const std::string &f : files)
        if (!open_.count(f) && std::find(fresh.begin(), fresh.end(), f) == fresh.end())
            fresh.push_back(f);
    if (fresh.empty()) return;
    const uint64_t share = budget_ / (files_.size() + fresh.size());
    for (const std::string &f : fresh) {
        open_.emplace(f, OpenLevel(f, -1, share));
        files_.push_back(f);
    }
}

LazyProvider::Open_ LazyProvider::OpenLevel(const std::string &address, int level, uint64_t share) {
    Open_ o;
    ReadOptions options = options_;
    if (level >= 0) options.level = level;
    // Not forced: a multiresolution file opens at its coarsest level, so that what is read
    // before the first frame picks its level (the movie's range reference) costs little.
    if (level < 0 && options_.level < 0) {
        ReadOptions series = options_;
        const std::string path = ResolveDatasetAddress(address, &series);
        if (IsMultiscalePath(path)) options.level = OpenMultiscale(path, series)->Levels() - 1;
    }
    o.dataset = LazyDataset::Open(address, options);
    o.share = share;
    if (std::string(o.dataset->Kind()) == "multiscale") {
        o.level = o.dataset->Info().level;
        ReadOptions zero = options_;
        zero.level = 0;
        o.levelZero = level == 0 || (level < 0 && o.level == 0)
                          ? o.dataset->Info()
                          : LazyDataset::Open(address, zero)->Info();
    }
    LazyDataset *ds = o.dataset.get();
    // A file the out-of-core path reads brick by brick is not read ahead whole.
    o.cache = std::make_unique<FrameCache>(
        ds->Frames(), [ds](int t) { return ds->ReadFrame(t); }, share, ds->FrameBytes(),
        readAhead_ && !Bricked(address, o.level));
    return o;
}

bool LazyProvider::Bricked(const std::string &address, int level) {
    if (level < 0) {
        auto open = open_.find(address);
        if (open != open_.end()) level = open->second.level;
    }
    VolumeRef ref;
    SplitDatasetAddress(address, &ref.file, &ref.series);
    return bricks_.Get(ref, 0, level) != nullptr;
}

std::shared_ptr<const BrickSource> LazyProvider::Bricks(const VolumeRef &ref, int frame) {
    const std::string address = DatasetAddress(ref);
    auto open = open_.find(address);
    if (open == open_.end() || open->second.level < 0) return bricks_.Get(ref, frame);
    // A multiresolution file: the frame's level (else the one open), spanning level 0's
    // extent as Get gives it.
    auto fl = frameLevel_.find(address);
    const int level =
        fl != frameLevel_.end() && options_.level < 0 ? fl->second : open->second.level;
    VolumeRef r = ref;
    if (level > 0) {
        DatasetInfo base = open->second.levelZero;
        if (ref.spacing != glm::dvec3(0.0)) base.spacing = ref.spacing;
        r.spacing = LevelSpacing(base, level);
    }
    return bricks_.Get(r, frame, level);
}

void LazyProvider::BeginFrame(const Scene &scene) {
    if (options_.level >= 0) return;  // forced: every file opened at that level
    for (const auto &[address, level] : FrameLevels(scene, *this, -1)) frameLevel_[address] = level;
}

int LazyProvider::LevelOf(const std::string &file) const {
    auto it = open_.find(file);
    return it == open_.end() ? -1 : it->second.level;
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
    CheckSeries(ref);
    // A file and series: the key of every lookup below, so series and levels compose.
    const std::string address = DatasetAddress(ref);
    auto open = open_.find(address);
    if (open == open_.end()) throw FileError(ref.file, "not opened for the movie");
    auto fl = frameLevel_.find(address);
    if (open->second.level >= 0 && fl != frameLevel_.end() && fl->second != open->second.level) {
        // The view moved to another level: the dataset's cache now holds that level (the
        // frames pinned so far stay alive through their pins).
        Open_ next = OpenLevel(address, fl->second, open->second.share);
        open->second.cache.reset();  // its read-ahead thread reads the dataset: first
        open->second = std::move(next);
    }
    const LazyDataset &ds = *open->second.dataset;
    const int t = ref.frame >= 0 ? ref.frame : frame;
    CheckVolumeRef(ref, t, ds.Channels(), ds.Frames());
    FramePtr &pin = pins_[{address, t}];
    if (!pin) {
        try {
            pin = Cache(address).Get(t);
        } catch (...) {
            pins_.erase({address, t});
            getSeconds_ +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            throw;
        }
    }
    getSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // The view holds the pinned frame, so its voxels outlive an early ReleaseFrames().
    if (open->second.level > 0) {
        // Every level spans level 0's extent (api/level_of_detail.h).
        VolumeRef lref = ref;
        DatasetInfo base = open->second.levelZero;
        if (ref.spacing != glm::dvec3(0.0)) base.spacing = ref.spacing;
        lref.spacing = LevelSpacing(base, open->second.level);
        return respaced_.Get(pin->volumes[size_t(ref.channel)], lref, t, pin);
    }
    return respaced_.Get(pin->volumes[size_t(ref.channel)], ref, t, pin);
}

DatasetInfo LazyProvider::Info(const std::string &file) {
    Open({file});
    const Open_ &o = open_.at(file);
    // Multiresolution files: the header at level 0, whatever level is being read.
    return o.level >= 0 ? o.levelZero : o.dataset->Info();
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
