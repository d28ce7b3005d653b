// The volumes every session of a service renders from: time points of lazily opened
// datasets (io/lazy_dataset.h) kept in memory, least recently used first out, within one
// byte budget (--cache-mb) shared by all files and sessions.
//
// Memory, stated once: the voxel bytes of the time points in the cache stay within the
// budget, plus the time points renders hold at that moment (a render pins what it reads
// until it ends, so a frame larger than the budget can still be shown; it is then
// dropped). Stats().peakBytes records the maximum.
//
// Thread safe. A render gets its volumes through a Pins object (a VolumeProvider) that
// holds them for the length of the render.
#pragma once

#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/dataset.h"
#include "io/frame_cache.h"
#include "io/lazy_dataset.h"
#include "render/scene_renderer.h"

namespace fluoray::serve {

struct VolumeCacheStats {
    uint64_t hits = 0, misses = 0, evictions = 0;
    uint64_t bytes = 0, peakBytes = 0, budgetBytes = 0;
};

class VolumeCache {
  public:
    explicit VolumeCache(uint64_t budgetBytes) : budget_(budgetBytes) {}

    // The header of a file (opened once; headers stay open, voxels do not).
    DatasetInfo Info(const std::string &file);
    // Time point t of a file, read if it is not in memory. Throws fluoray::Error naming
    // the file (a read error, a time point that does not exist).
    FramePtr Frame(const std::string &file, int t);

    VolumeCacheStats Stats() const;

    // VolumeProvider for one render: holds every frame it hands out until destroyed.
    class Pins : public VolumeProvider {
      public:
        explicit Pins(VolumeCache &cache) : cache_(cache) {}
        const Volume &Get(const VolumeRef &ref, int frame) override;
        const Mesh &GetMesh(const std::string &file) override;
        DatasetInfo Info(const std::string &file) override { return cache_.Info(file); }
        // Time spent getting frames from the cache (reading files, waiting for reads).
        double ReadMs() const { return readMs_; }

      private:
        VolumeCache &cache_;
        double readMs_ = 0.0;
        std::map<std::pair<std::string, int>, FramePtr> pins_;
        std::map<std::tuple<std::string, int, int>, Volume> respaced_;
        std::map<std::string, Mesh> meshes_;
    };

  private:
    LazyDataset &Open(const std::string &file);  // under mutex_
    void Evict();                                // under mutex_

    const uint64_t budget_;
    mutable std::mutex mutex_;
    // Opening and reading happen under this lock: one read at a time, so two sessions
    // asking for the same time point read it once.
    std::mutex readMutex_;
    std::map<std::string, std::unique_ptr<LazyDataset>> open_;
    std::set<std::string> fixed_;  // files whose value range is fixed (under readMutex_)
    using Key = std::pair<std::string, int>;
    std::list<Key> lru_;  // front: most recent
    struct Entry {
        FramePtr frame;
        std::list<Key>::iterator lru;
    };
    std::map<Key, Entry> entries_;
    VolumeCacheStats stats_;
};

}  // namespace fluoray::serve
